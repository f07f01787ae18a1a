// Time of one optimizer step at the parameter counts of ON-SAC's networks (a benchmark, not a
// test). The sizes: the Hopper critic ensemble (K = 5 MLPs 14 -> 256 -> 256 -> 1 with two
// LayerNorms: 5 x 70913 = 354565 floats), the Humanoid one (382 -> ...: 5 x 160769 = 803845) and
// the Hopper actor (11 -> 256 -> 256 -> 2 x 3 with two LayerNorms: 71686).
//
// BM_AdamFloat32Arithmetic runs the same Adam loop with float32 arithmetic (as PyTorch and optax
// do) to show what the double arithmetic of the plugins costs; it is not used anywhere else.
#include "adam.hpp"
#include "rmsprop.hpp"
#include "sgd.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace {

struct Data {
  std::vector<float> params, grads;
  explicit Data(std::size_t n) : params(n), grads(n) {
    for (std::size_t i = 0; i < n; ++i) {
      params[i] = 0.01f * static_cast<float>(i % 97) - 0.5f;
      grads[i] = std::sin(0.37f * static_cast<float>(i)) * (1.0f + static_cast<float>(i % 7));
    }
  }
};

template <class Opt, class Options>
void run(benchmark::State& state, const Options& options) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Data d(n);
  Opt opt(n, options);
  for (auto _ : state) {
    opt.step(d.params.data(), d.grads.data());
    benchmark::DoNotOptimize(d.params.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(n));
}

void BM_Adam(benchmark::State& state) {
  run<onsac::optim::Adam>(state, onsac::optim::AdamOptions{});
}
void BM_Rmsprop(benchmark::State& state) {
  run<onsac::optim::Rmsprop>(state, onsac::optim::RmspropOptions{});
}
void BM_SgdMomentum(benchmark::State& state) {
  onsac::optim::SgdOptions o;
  o.momentum = 0.9;
  run<onsac::optim::Sgd>(state, o);
}

void BM_AdamFloat32Arithmetic(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Data d(n);
  std::vector<float> m(n, 0.0f), v(n, 0.0f);
  std::size_t t = 0;
  for (auto _ : state) {
    ++t;
    const float b1 = 0.9f, b2 = 0.999f, omb1 = 0.1f, omb2 = 0.001f, eps = 1e-8f, lr = 1e-3f;
    const float c1 = static_cast<float>(1.0 / (1.0 - std::pow(0.9, static_cast<double>(t))));
    const float c2 = static_cast<float>(1.0 / (1.0 - std::pow(0.999, static_cast<double>(t))));
    float* __restrict p = d.params.data();
    const float* __restrict g = d.grads.data();
    float* __restrict mm = m.data();
    float* __restrict vv = v.data();
    for (std::size_t i = 0; i < n; ++i) {
      const float gi = g[i];
      const float mi = b1 * mm[i] + omb1 * gi;
      const float vi = b2 * vv[i] + omb2 * (gi * gi);
      mm[i] = mi;
      vv[i] = vi;
      p[i] -= lr * ((mi * c1) / (std::sqrt(vi * c2) + eps));
    }
    benchmark::DoNotOptimize(d.params.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(n));
}

}  // namespace

BENCHMARK(BM_Adam)->Arg(71686)->Arg(354565)->Arg(803845);
BENCHMARK(BM_AdamFloat32Arithmetic)->Arg(71686)->Arg(354565)->Arg(803845);
BENCHMARK(BM_Rmsprop)->Arg(71686)->Arg(354565);
BENCHMARK(BM_SgdMomentum)->Arg(71686)->Arg(354565);

BENCHMARK_MAIN();
