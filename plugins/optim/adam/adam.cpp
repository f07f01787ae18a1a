#include "adam.hpp"

#include "common/state_blob.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace onsac::optim {
namespace {

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("adam: ") + what);
}

StateKind state_kind(std::size_t count) {
  return StateKind{Adam::kName, Adam::kFormatVersion, 0u, static_cast<std::uint64_t>(count), 2u};
}

}  // namespace

Adam::Adam(std::size_t count, const AdamOptions& options)
    : count_(count),
      options_(options),
      lr_(options.learning_rate),
      m_(count, 0.0f),
      v_(count, 0.0f) {
  check(std::isfinite(options.learning_rate) && options.learning_rate > 0.0,
        "learning_rate must be > 0");
  check(options.b1 >= 0.0 && options.b1 < 1.0, "b1 must be in [0, 1)");
  check(options.b2 >= 0.0 && options.b2 < 1.0, "b2 must be in [0, 1)");
  check(std::isfinite(options.eps) && options.eps > 0.0, "eps must be > 0");
  check(std::isfinite(options.eps_root) && options.eps_root >= 0.0, "eps_root must be >= 0");
  check(std::isfinite(options.weight_decay) && options.weight_decay >= 0.0,
        "weight_decay must be >= 0");
}

void Adam::step(float* __restrict params, const float* __restrict grads) noexcept {
  ++steps_;
  const std::size_t n = count_;
  const double b1 = options_.b1;
  const double b2 = options_.b2;
  const double one_minus_b1 = 1.0 - b1;
  const double one_minus_b2 = 1.0 - b2;
  double c1 = 1.0;
  double c2 = 1.0;
  if (options_.bias_correction) {
    const double t = static_cast<double>(steps_);
    c1 = 1.0 / (1.0 - std::pow(b1, t));
    c2 = 1.0 / (1.0 - std::pow(b2, t));
  }
  const double eps = options_.eps;
  const double eps_root = options_.eps_root;
  const double wd = options_.weight_decay;
  const double lr = lr_;
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double g = grads[i];
    const double mi = b1 * m[i] + one_minus_b1 * g;
    const double vi = b2 * v[i] + one_minus_b2 * (g * g);
    m[i] = static_cast<float>(mi);
    v[i] = static_cast<float>(vi);
    const double u = (mi * c1) / (std::sqrt(vi * c2 + eps_root) + eps);
    const double p = params[i];
    params[i] = static_cast<float>(p - lr * (u + wd * p));
  }
}

void Adam::reset() noexcept {
  std::fill(m_.begin(), m_.end(), 0.0f);
  std::fill(v_.begin(), v_.end(), 0.0f);
  steps_ = 0;
}

std::size_t Adam::state_bytes() const noexcept { return state_blob_bytes(state_kind(count_)); }

void Adam::save_state(std::byte* out) const noexcept {
  write_state_blob(out, state_kind(count_), steps_,
                   {std::span<const float>(m_), std::span<const float>(v_)});
}

bool Adam::load_state(const std::byte* in, std::size_t bytes) noexcept {
  std::uint64_t steps = 0;
  if (!read_state_blob(in, bytes, state_kind(count_), steps,
                       {std::span<float>(m_), std::span<float>(v_)})) {
    return false;
  }
  steps_ = static_cast<std::size_t>(steps);
  return true;
}

}  // namespace onsac::optim
