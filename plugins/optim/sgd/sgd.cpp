#include "sgd.hpp"

#include "common/state_blob.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace onsac::optim {
namespace {

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("sgd: ") + what);
}

StateKind state_kind(std::size_t count, bool has_momentum) {
  return StateKind{Sgd::kName, Sgd::kFormatVersion, has_momentum ? 1u : 0u,
                   static_cast<std::uint64_t>(count), has_momentum ? 1u : 0u};
}

// One elementwise pass with momentum; the variant is a template parameter so that the loop is
// branch-free and vectorises. Arithmetic in double, storage in float (see sgd.hpp).
template <bool kFirst, bool kNesterov>
void momentum_kernel(std::size_t n, float* __restrict params, const float* __restrict grads,
                     float* __restrict buf, double lr, double m, double keep) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    const double g = grads[i];
    const double b = kFirst ? g : m * buf[i] + keep * g;
    buf[i] = static_cast<float>(b);
    const double d = kNesterov ? g + m * b : b;
    params[i] = static_cast<float>(params[i] - lr * d);
  }
}

}  // namespace

Sgd::Sgd(std::size_t count, const SgdOptions& options)
    : count_(count), options_(options), lr_(options.learning_rate) {
  check(std::isfinite(options.learning_rate) && options.learning_rate > 0.0,
        "learning_rate must be > 0");
  check(options.momentum >= 0.0 && options.momentum < 1.0, "momentum must be in [0, 1)");
  check(options.dampening >= 0.0 && options.dampening <= 1.0, "dampening must be in [0, 1]");
  check(!options.nesterov || (options.momentum > 0.0 && options.dampening == 0.0),
        "nesterov needs momentum > 0 and dampening = 0");
  if (options.momentum > 0.0) buf_.assign(count, 0.0f);
}

void Sgd::step(float* __restrict params, const float* __restrict grads) noexcept {
  const std::size_t n = count_;
  const double lr = lr_;
  if (!has_momentum()) {
    for (std::size_t i = 0; i < n; ++i) params[i] = static_cast<float>(params[i] - lr * grads[i]);
  } else {
    const double m = options_.momentum;
    const double keep = 1.0 - options_.dampening;
    const bool first = steps_ == 0;
    if (options_.nesterov) {
      first ? momentum_kernel<true, true>(n, params, grads, buf_.data(), lr, m, keep)
            : momentum_kernel<false, true>(n, params, grads, buf_.data(), lr, m, keep);
    } else {
      first ? momentum_kernel<true, false>(n, params, grads, buf_.data(), lr, m, keep)
            : momentum_kernel<false, false>(n, params, grads, buf_.data(), lr, m, keep);
    }
  }
  ++steps_;
}

void Sgd::reset() noexcept {
  std::fill(buf_.begin(), buf_.end(), 0.0f);
  steps_ = 0;
}

std::size_t Sgd::state_bytes() const noexcept {
  return state_blob_bytes(state_kind(count_, has_momentum()));
}

void Sgd::save_state(std::byte* out) const noexcept {
  const StateKind kind = state_kind(count_, has_momentum());
  if (!has_momentum()) {
    write_state_blob(out, kind, steps_, {});
  } else {
    write_state_blob(out, kind, steps_, {std::span<const float>(buf_)});
  }
}

bool Sgd::load_state(const std::byte* in, std::size_t bytes) noexcept {
  const StateKind kind = state_kind(count_, has_momentum());
  std::uint64_t steps = 0;
  const bool ok = !has_momentum()
                      ? read_state_blob(in, bytes, kind, steps, {})
                      : read_state_blob(in, bytes, kind, steps, {std::span<float>(buf_)});
  if (ok) steps_ = static_cast<std::size_t>(steps);
  return ok;
}

}  // namespace onsac::optim
