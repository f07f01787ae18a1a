#include "rmsprop.hpp"

#include "common/state_blob.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace onsac::optim {
namespace {

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("rmsprop: ") + what);
}

// Variant bits of the state blob: which arrays follow nu.
constexpr std::uint32_t kHasMu = 1u;
constexpr std::uint32_t kHasBuf = 2u;

StateKind state_kind(std::size_t count, bool centered, bool momentum) {
  const std::uint32_t variant = (centered ? kHasMu : 0u) | (momentum ? kHasBuf : 0u);
  const std::uint32_t arrays = 1u + (centered ? 1u : 0u) + (momentum ? 1u : 0u);
  return StateKind{Rmsprop::kName, Rmsprop::kFormatVersion, variant,
                   static_cast<std::uint64_t>(count), arrays};
}

enum class Momentum { kNone, kPlain, kNesterov };

struct Coefficients {
  double lr, decay, one_minus_decay, eps, momentum;
};

// One elementwise pass; the variant is a template parameter so that every loop is branch-free and
// vectorises. Arithmetic in double, storage in float (see rmsprop.hpp).
template <bool kCentered, bool kEpsInSqrt, Momentum kMomentum>
void rmsprop_kernel(std::size_t n, float* __restrict params, const float* __restrict grads,
                    float* __restrict nu, float* __restrict mu, float* __restrict buf,
                    const Coefficients c) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    const double g = grads[i];
    const double nui = c.decay * nu[i] + c.one_minus_decay * (g * g);
    nu[i] = static_cast<float>(nui);
    double s = nui;
    if constexpr (kCentered) {
      const double mui = c.decay * mu[i] + c.one_minus_decay * g;
      mu[i] = static_cast<float>(mui);
      s = std::max(nui - mui * mui, 0.0);
    }
    double h;
    if constexpr (kEpsInSqrt) {
      h = g / std::sqrt(s + c.eps);
    } else {
      h = g / (std::sqrt(s) + c.eps);
    }
    const double p = params[i];
    if constexpr (kMomentum == Momentum::kNone) {
      params[i] = static_cast<float>(p - c.lr * h);
    } else {
      const double b = c.momentum * buf[i] + h;
      buf[i] = static_cast<float>(b);
      if constexpr (kMomentum == Momentum::kNesterov) {
        params[i] = static_cast<float>(p - c.lr * (h + c.momentum * b));
      } else {
        params[i] = static_cast<float>(p - c.lr * b);
      }
    }
  }
}

using Kernel = void (*)(std::size_t, float*, const float*, float*, float*, float*,
                        Coefficients) noexcept;

template <bool kCentered, bool kEpsInSqrt>
Kernel pick(Momentum m) {
  switch (m) {
    case Momentum::kNone:
      return &rmsprop_kernel<kCentered, kEpsInSqrt, Momentum::kNone>;
    case Momentum::kPlain:
      return &rmsprop_kernel<kCentered, kEpsInSqrt, Momentum::kPlain>;
    case Momentum::kNesterov:
      return &rmsprop_kernel<kCentered, kEpsInSqrt, Momentum::kNesterov>;
  }
  return nullptr;
}

Kernel pick(bool centered, bool eps_in_sqrt, Momentum m) {
  if (centered) return eps_in_sqrt ? pick<true, true>(m) : pick<true, false>(m);
  return eps_in_sqrt ? pick<false, true>(m) : pick<false, false>(m);
}

}  // namespace

Rmsprop::Rmsprop(std::size_t count, const RmspropOptions& options)
    : count_(count), options_(options), lr_(options.learning_rate) {
  check(std::isfinite(options.learning_rate) && options.learning_rate > 0.0,
        "learning_rate must be > 0");
  check(options.decay >= 0.0 && options.decay < 1.0, "decay must be in [0, 1)");
  check(std::isfinite(options.eps) && options.eps > 0.0, "eps must be > 0");
  check(std::isfinite(options.initial_scale) && options.initial_scale >= 0.0,
        "initial_scale must be >= 0");
  check(options.momentum >= 0.0 && options.momentum < 1.0, "momentum must be in [0, 1)");
  check(!options.nesterov || options.momentum > 0.0, "nesterov needs momentum > 0");
  nu_.assign(count, static_cast<float>(options.initial_scale));
  if (options.centered) mu_.assign(count, 0.0f);
  if (options.momentum > 0.0) buf_.assign(count, 0.0f);
}

void Rmsprop::step(float* params, const float* grads) noexcept {
  const Momentum m = !has_momentum()     ? Momentum::kNone
                     : options_.nesterov ? Momentum::kNesterov
                                         : Momentum::kPlain;
  const Coefficients c{lr_, options_.decay, 1.0 - options_.decay, options_.eps, options_.momentum};
  pick(centered(), options_.eps_in_sqrt, m)(count_, params, grads, nu_.data(), mu_.data(),
                                            buf_.data(), c);
  ++steps_;
}

void Rmsprop::reset() noexcept {
  std::fill(nu_.begin(), nu_.end(), static_cast<float>(options_.initial_scale));
  std::fill(mu_.begin(), mu_.end(), 0.0f);
  std::fill(buf_.begin(), buf_.end(), 0.0f);
  steps_ = 0;
}

std::size_t Rmsprop::state_bytes() const noexcept {
  return state_blob_bytes(state_kind(count_, centered(), has_momentum()));
}

void Rmsprop::save_state(std::byte* out) const noexcept {
  const StateKind kind = state_kind(count_, centered(), has_momentum());
  const std::span<const float> nu(nu_), mu(mu_), buf(buf_);
  if (centered() && has_momentum()) {
    write_state_blob(out, kind, steps_, {nu, mu, buf});
  } else if (centered()) {
    write_state_blob(out, kind, steps_, {nu, mu});
  } else if (has_momentum()) {
    write_state_blob(out, kind, steps_, {nu, buf});
  } else {
    write_state_blob(out, kind, steps_, {nu});
  }
}

bool Rmsprop::load_state(const std::byte* in, std::size_t bytes) noexcept {
  const StateKind kind = state_kind(count_, centered(), has_momentum());
  const std::span<float> nu(nu_), mu(mu_), buf(buf_);
  std::uint64_t steps = 0;
  bool ok;
  if (centered() && has_momentum()) {
    ok = read_state_blob(in, bytes, kind, steps, {nu, mu, buf});
  } else if (centered()) {
    ok = read_state_blob(in, bytes, kind, steps, {nu, mu});
  } else if (has_momentum()) {
    ok = read_state_blob(in, bytes, kind, steps, {nu, buf});
  } else {
    ok = read_state_blob(in, bytes, kind, steps, {nu});
  }
  if (ok) steps_ = static_cast<std::size_t>(steps);
  return ok;
}

}  // namespace onsac::optim
