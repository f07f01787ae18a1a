// Benchmarks of the network kernels at ON-SAC's sizes (docs/performance.md has the results).
//
//   critic step: K = 5 critics 2x256 tanh + LayerNorm, batch 256: next-action sample from the
//   actor,
//                ONE ensemble forward on [(s, a) | (s', a')] (512 columns), self-bootstrapped
//                targets y_k = r + gamma m (Q_k(s', a') - alpha log pi(a'|s')), MSE gradient,
//                backward on the first 256 columns (full parameter gradient of all critics).
//   actor step:  5000 states x 10 samples: actor forward (once per state), reparameterised sample
//                and log-prob, ensemble forward on (s, a~) and backward to a~ (in chunks), pathwise
//                backward through the actor (full parameter gradient).
// Arguments: task (0 = Hopper 11+3, 1 = Humanoid 348+17), threads.
#include <onsac/nn/ensemble.hpp>
#include <onsac/nn/gemm.hpp>
#include <onsac/nn/layer_norm.hpp>
#include <onsac/nn/policy.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace nn = onsac::nn;

namespace {

struct Task {
  const char* name;
  nn::Index obs, act;
};
constexpr std::array<Task, 2> kTasks{{{"Hopper", 11, 3}, {"Humanoid", 348, 17}}};
constexpr nn::Index kHidden = 256;
constexpr nn::Index kMembers = 5;

nn::MlpSpec critic_spec(const Task& t) {
  nn::MlpSpec s;
  s.input_dim = t.obs + t.act;
  s.hidden = {kHidden, kHidden};
  s.output_dim = 1;
  s.layer_norm = true;
  return s;
}
nn::PolicySpec actor_spec(const Task& t) {
  nn::PolicySpec s;
  s.obs_dim = t.obs;
  s.action_dim = t.act;
  s.hidden = {kHidden, kHidden};
  s.layer_norm = true;
  return s;
}

// Optional column-chunk width (results do not depend on it; for tuning): ONSAC_NN_CHUNK=<cols>.
template <class Net>
void apply_chunk(Net& net) {
  if (const char* c = std::getenv("ONSAC_NN_CHUNK")) net.set_chunk_cols(std::atoi(c));
}

// Multiply-adds of one MLP forward per column.
double mlp_macs(nn::Index in, nn::Index out) {
  return double(in) * kHidden + double(kHidden) * kHidden + double(kHidden) * out;
}

template <class M>
void fill_normal(M& m, onsac::Rng& rng, double scale = 1.0) {
  for (nn::Index j = 0; j < m.cols(); ++j)
    for (nn::Index i = 0; i < m.rows(); ++i) m(i, j) = static_cast<float>(scale * rng.normal());
}

void BM_CriticStep(benchmark::State& state) {
  const Task& t = kTasks[static_cast<std::size_t>(state.range(0))];
  const int threads = static_cast<int>(state.range(1));
  const nn::Index B = 256, in = t.obs + t.act;
  const float gamma = 0.995f, alpha = 0.01f;
  nn::ThreadPool pool(threads);
  onsac::Rng rng(42);
  nn::Ensemble<float> critics(critic_spec(t), kMembers, &pool);
  nn::TanhGaussianPolicy<float> actor(actor_spec(t), &pool);
  critics.init(rng);
  actor.init(rng);
  apply_chunk(critics);
  apply_chunk(actor.network());
  critics.reserve(2 * B);
  actor.reserve(B, B);
  nn::Matrix<float> X(in, 2 * B), next_obs(t.obs, B), eps(t.act, B), r(1, B), m(1, B),
      dQ(kMembers, B);
  fill_normal(X, rng);
  fill_normal(next_obs, rng);
  fill_normal(r, rng);
  m.setOnes();
  X.block(0, B, t.obs, B) = next_obs;
  // As the agent does: critic by critic on each thread (begin_members; two threads: 2.5 critics
  // each), or all together when the chunk width (ONSAC_NN_CHUNK) leaves the batch no whole number
  // of chunks on two threads.
  const auto loss_grad = [&](nn::Index k, const auto& q, const auto& logp, nn::Index j0,
                             nn::Index j1) {
    for (nn::Index j = j0; j < j1; ++j) {
      const float y = r(0, j) + gamma * m(0, j) * (q(k, B + j) - alpha * logp(0, j));
      dQ(k, j) = 2.0f * (q(k, j) - y) / float(B);
    }
  };
  const bool by_members = critics.members_shareable(2 * B, B, threads);
  for (auto _ : state) {
    fill_normal(eps, rng);  // not timed separately: 256 x act normals
    actor.sample(next_obs, eps);
    X.block(t.obs, B, t.act, B) = actor.actions();
    const auto logp = actor.log_prob();
    if (by_members) {
      critics.begin_members(X, B, threads);
      const auto q = critics.output();
      nn::parallel_for(&pool, threads, [&](nn::Index task, int) {
        const int s = static_cast<int>(task);
        for (const auto& p : critics.member_parts(s)) {
          critics.forward_part(s, p);
          loss_grad(p.k, q, logp, p.j0, p.j1);
          critics.backward_part(s, p, dQ);
        }
      });
      critics.end_members(dQ);
    } else {
      const auto q = critics.forward(X, B);
      for (nn::Index k = 0; k < kMembers; ++k) loss_grad(k, q, logp, 0, B);
      critics.backward(dQ, nn::GradMode::overwrite);
    }
    benchmark::DoNotOptimize(critics.grads().data());
    benchmark::ClobberMemory();
  }
  // FLOPs: actor forward (B cols) + ensemble forward (2B cols) + ensemble backward (B cols: the
  // parameter gradients of all layers and the deltas of the hidden layers).
  const double fwd = 2.0 * kMembers * mlp_macs(in, 1);
  const double bwd = 2.0 * kMembers * (mlp_macs(in, 1) + double(kHidden) * kHidden + kHidden);
  const double flops = B * (2.0 * mlp_macs(t.obs, 2 * t.act) + 2.0 * fwd + bwd);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MFLOP"] = flops * 1e-6;  // per step (divide by the CPU time for a CPU rate)
  state.counters["threads"] = threads;
  state.SetLabel(std::string(t.name) + " K=5 B=256 2x256 LN");
}

void BM_ActorStep(benchmark::State& state) {
  const Task& t = kTasks[static_cast<std::size_t>(state.range(0))];
  const int threads = static_cast<int>(state.range(1));
  // Critic evaluations run in chunks of columns (the workspaces of a chunk should stay in cache).
  const char* env_chunk = std::getenv("ONSAC_NN_ACTOR_CHUNK");
  const nn::Index S = 5000, R = 10, N = S * R, in = t.obs + t.act;
  const nn::Index chunk = env_chunk ? std::atoi(env_chunk) : 256;
  const float alpha = 0.01f;
  nn::ThreadPool pool(threads);
  onsac::Rng rng(7);
  nn::Ensemble<float> critics(critic_spec(t), kMembers, &pool);
  nn::TanhGaussianPolicy<float> actor(actor_spec(t), &pool);
  critics.init(rng);
  actor.init(rng);
  apply_chunk(critics);
  apply_chunk(actor.network());
  critics.reserve(chunk);
  actor.reserve(S, N);
  nn::Matrix<float> obs(t.obs, S), eps(t.act, N), w(1, N), X(in, chunk), dQ(kMembers, chunk),
      dX(in, chunk), dA(t.act, N), dLogp(1, N);
  fill_normal(obs, rng);
  fill_normal(eps, rng);
  for (nn::Index j = 0; j < N; ++j) w(0, j) = static_cast<float>(rng.uniform());
  const float wsum = w.sum();
  for (auto _ : state) {
    actor.sample(obs, eps, R);
    const auto a = actor.actions();
    for (nn::Index c0 = 0; c0 < N; c0 += chunk) {
      const nn::Index nc = std::min(chunk, N - c0);
      for (nn::Index j = 0; j < nc; ++j) {
        X.col(j).head(t.obs) = obs.col((c0 + j) / R);
        X.col(j).tail(t.act) = a.col(c0 + j);
      }
      critics.forward(X.leftCols(nc), -1, nn::WorkSplit::columns);  // then dQ/da
      // L = sum_j w_j (alpha log pi_j - mean_k Q_kj) / sum w  =>  dL/dQ_kj = -w_j / (K sum w).
      for (nn::Index j = 0; j < nc; ++j)
        dQ.col(j).setConstant(-w(0, c0 + j) / (float(kMembers) * wsum));
      critics.backward(dQ.leftCols(nc), nn::GradMode::skip, dX.leftCols(nc));
      dA.middleCols(c0, nc) = dX.block(t.obs, 0, t.act, nc);
    }
    dLogp = alpha * w / wsum;
    actor.backward(dA, dLogp, nn::GradMode::overwrite);
    benchmark::DoNotOptimize(actor.grads().data());
    benchmark::ClobberMemory();
  }
  // FLOPs: actor forward + backward (params and hidden deltas) on S columns; ensemble forward and
  // backward to the input on N columns.
  const double actor_fwd = 2.0 * mlp_macs(t.obs, 2 * t.act);
  const double actor_bwd =
      actor_fwd + 2.0 * (double(kHidden) * kHidden + double(kHidden) * 2 * t.act);
  const double ens_fwd = 2.0 * kMembers * mlp_macs(in, 1);
  const double ens_bwd = ens_fwd;  // deltas of every layer and dX
  const double flops = S * (actor_fwd + actor_bwd) + N * (ens_fwd + ens_bwd);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MFLOP"] = flops * 1e-6;  // per step (divide by the CPU time for a CPU rate)
  state.counters["threads"] = threads;
  state.SetLabel(std::string(t.name) + " 5000x10 K=5 2x256 LN");
}

// The pieces of the critic step, for tuning.
void BM_EnsembleForward512(benchmark::State& state) {
  const Task& t = kTasks[static_cast<std::size_t>(state.range(0))];
  nn::ThreadPool pool(static_cast<int>(state.range(1)));
  onsac::Rng rng(1);
  nn::Ensemble<float> critics(critic_spec(t), kMembers, &pool);
  critics.init(rng);
  apply_chunk(critics);
  nn::Matrix<float> X(t.obs + t.act, 512);
  fill_normal(X, rng);
  critics.reserve(512);
  for (auto _ : state) benchmark::DoNotOptimize(critics.forward(X).data());
  const double flops = 512 * 2.0 * kMembers * mlp_macs(t.obs + t.act, 1);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MFLOP"] = flops * 1e-6;  // per step (divide by the CPU time for a CPU rate)
  state.counters["threads"] = static_cast<double>(state.range(1));
}

void BM_EnsembleBackward256(benchmark::State& state) {
  const Task& t = kTasks[static_cast<std::size_t>(state.range(0))];
  nn::ThreadPool pool(static_cast<int>(state.range(1)));
  onsac::Rng rng(1);
  nn::Ensemble<float> critics(critic_spec(t), kMembers, &pool);
  critics.init(rng);
  apply_chunk(critics);
  nn::Matrix<float> X(t.obs + t.act, 512), dQ(kMembers, 256);
  fill_normal(X, rng);
  fill_normal(dQ, rng);
  critics.reserve(512);
  critics.forward(X);
  for (auto _ : state) {
    critics.backward(dQ, nn::GradMode::overwrite);
    benchmark::DoNotOptimize(critics.grads().data());
  }
  const double flops =
      256 * 2.0 * kMembers * (mlp_macs(t.obs + t.act, 1) + double(kHidden) * kHidden + kHidden);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MFLOP"] = flops * 1e-6;  // per step (divide by the CPU time for a CPU rate)
  state.counters["threads"] = static_cast<double>(state.range(1));
}

// The products alone at the hidden layer's shapes: the library's kernel against Eigen 3.4's
// general product (C.noalias() = A * B, which allocates its packing workspace per call), the latter
// with Eigen's OpenMP threads when the benchmark is built with OpenMP.
// Arguments: n (columns), transposed B (0: C = A B as in forward, 1: C = A B^T as in dW), threads.
void BM_GemmLibrary(benchmark::State& state) {
  const nn::Index m = 256, k = 256, n = state.range(0);
  const bool bt = state.range(1) != 0;
  onsac::Rng rng(3);
  nn::Matrix<float> A(m, k), B(bt ? n : k, bt ? k : n), C(m, n);
  fill_normal(A, rng);
  fill_normal(B, rng);
  for (auto _ : state) {
    if (bt) {
      nn::gemm::nt<float>(m, n, k, A.data(), m, B.data(), n, C.data(), m, nn::gemm::Init::zero);
    } else {
      nn::gemm::nn<float>(m, n, k, A.data(), m, B.data(), k, C.data(), m, nn::gemm::Init::zero);
    }
    benchmark::DoNotOptimize(C.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * m * n * k * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_GemmEigen(benchmark::State& state) {
  const nn::Index m = 256, k = 256, n = state.range(0);
  const bool bt = state.range(1) != 0;
  Eigen::setNbThreads(static_cast<int>(state.range(2)));
  onsac::Rng rng(3);
  nn::Matrix<float> A(m, k), B(bt ? n : k, bt ? k : n), C(m, n);
  fill_normal(A, rng);
  fill_normal(B, rng);
  for (auto _ : state) {
    if (bt) {
      C.noalias() = A * B.transpose();
    } else {
      C.noalias() = A * B;
    }
    benchmark::DoNotOptimize(C.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * m * n * k * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = Eigen::nbThreads();
  Eigen::setNbThreads(1);
}

// The core's float FMA peak, the yardstick for the GEMM figures: 12 independent chains of fused
// multiply-adds on full vectors (AVX-512 when built for it; Eigen's packet otherwise), enough to
// cover the FMA latency on two pipes. Run it pinned (`taskset -c N`) to compare the cores.
void BM_PeakFma(benchmark::State& state) {
  using Packet = Eigen::internal::packet_traits<float>::type;
  constexpr int kChains = 12;
  constexpr int kLanes = Eigen::internal::packet_traits<float>::size;
  constexpr long kSteps = 1 << 20;
  Packet acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = Eigen::internal::pset1<Packet>(1.0f + 1e-3f * c);
  const Packet a = Eigen::internal::pset1<Packet>(0.999999f);
  const Packet b = Eigen::internal::pset1<Packet>(1e-7f);
  for (auto _ : state) {
    for (long i = 0; i < kSteps; ++i)
      for (int c = 0; c < kChains; ++c) acc[c] = Eigen::internal::pmadd(acc[c], a, b);
    for (int c = 0; c < kChains; ++c) benchmark::DoNotOptimize(acc[c]);
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * kChains * kLanes * kSteps * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}

// The fused LayerNorm + tanh passes on one column chunk of one member (256 x 32, in the cache):
// the compute floor of the passes that the critic step runs on 5 x 512 (forward) and 5 x 256
// (backward) such columns per hidden layer. Counter s/vector: seconds per 16-float vector.
void BM_LayerNormTanh(benchmark::State& state) {
  const bool backward = state.range(0) != 0;
  const nn::Index n = kHidden, cols = 32;
  onsac::Rng rng(5);
  nn::Matrix<float> Z(n, cols), Z0(n, cols), H(n, cols), D(n, cols), D0(n, cols), dZ(n, cols);
  std::vector<float> gain(n), bias(n), rstd(cols), psum(n), pdot(n);
  fill_normal(Z0, rng);
  fill_normal(D0, rng);
  for (nn::Index i = 0; i < n; ++i) {
    gain[static_cast<std::size_t>(i)] = 1.0f + 0.01f * static_cast<float>(i % 7);
    bias[static_cast<std::size_t>(i)] = 0.01f * static_cast<float>(i % 5);
  }
  const auto view = [](nn::Matrix<float>& m) {
    return nn::View<float>{m.data(), m.rows(), m.cols(), m.rows()};
  };
  Z = Z0;
  nn::layer_norm_tanh_forward<float>(view(Z), gain.data(), bias.data(), 1e-5f, rstd.data(),
                                     view(H));
  for (auto _ : state) {
    if (backward) {
      D = D0;  // (a 32 KB copy, included)
      const nn::View<float> h = view(H), x = view(Z);
      nn::layer_norm_tanh_backward<float>(view(D), {h.data, n, cols, n}, {x.data, n, cols, n},
                                          rstd.data(), gain.data(), view(dZ), psum.data(),
                                          pdot.data());
    } else {
      nn::layer_norm_tanh_forward<float>(view(Z), gain.data(), bias.data(), 1e-5f, rstd.data(),
                                         view(H));
    }
    benchmark::DoNotOptimize(H.data());
    benchmark::DoNotOptimize(dZ.data());
    benchmark::ClobberMemory();
  }
  state.counters["s/vector"] = benchmark::Counter(
      static_cast<double>(n * cols / 16),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"task", "threads"});
  for (int task = 0; task < 2; ++task)
    for (int threads = 1; threads <= 2; ++threads) b->Args({task, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
  // With --benchmark_repetitions=N: also the fastest repetition (robust on a shared machine).
  b->ComputeStatistics(
      "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

}  // namespace

BENCHMARK(BM_CriticStep)->Apply(args);
BENCHMARK(BM_ActorStep)->Apply(args)->Iterations(5);
BENCHMARK(BM_EnsembleForward512)->Apply(args);
BENCHMARK(BM_EnsembleBackward256)->Apply(args);

BENCHMARK(BM_PeakFma)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LayerNormTanh)->ArgName("backward")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GemmLibrary)
    ->ArgNames({"n", "bt"})
    ->Args({256, 0})
    ->Args({512, 0})
    ->Args({32, 0})
    ->Args({256, 1})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_GemmEigen)
    ->ArgNames({"n", "bt", "threads"})
    ->Args({256, 0, 1})
    ->Args({512, 0, 1})
    ->Args({32, 0, 1})
    ->Args({256, 1, 1})
    ->Args({256, 0, 2})
    ->Args({512, 0, 2})
    ->Args({256, 1, 2})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

BENCHMARK_MAIN();
