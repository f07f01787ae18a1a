#include <onsac/agents/onsac/update_rules.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace onsac::agents {

CriticTarget parse_critic_target(std::string_view n) {
  if (n == "self") return CriticTarget::self;
  if (n == "min") return CriticTarget::min;
  if (n == "mean") return CriticTarget::mean;
  throw std::invalid_argument("unknown critic target '" + std::string(n) + "'");
}

TerminalMask parse_terminal_mask(std::string_view n) {
  if (n == "numerator") return TerminalMask::numerator;
  if (n == "both") return TerminalMask::both;
  if (n == "none") return TerminalMask::none;
  throw std::invalid_argument("unknown terminal mask '" + std::string(n) + "'");
}

Temperature parse_temperature(std::string_view n) {
  if (n == "abs") return Temperature::abs;
  if (n == "log") return Temperature::log;
  if (n == "fixed") return Temperature::fixed;
  throw std::invalid_argument("unknown temperature parameterisation '" + std::string(n) + "'");
}

void td_targets(const float* q_next, std::ptrdiff_t ld, int K, int B, const float* reward,
                const float* mask, const float* log_prob, std::ptrdiff_t group_stride, double alpha,
                double gamma, CriticTarget mode, float* y, int first, int last, int j0,
                int j1) noexcept {
  if (last < 0) last = K;
  if (j1 < 0) j1 = B;
  for (int j = j0; j < j1; ++j) {
    const float* q = q_next + j * ld;
    double shared = 0;  // min or mean over the critics (one minibatch)
    if (mode == CriticTarget::min) {
      shared = q[0];
      for (int i = 1; i < K; ++i) shared = std::min(shared, static_cast<double>(q[i]));
    } else if (mode == CriticTarget::mean) {
      for (int i = 0; i < K; ++i) shared += q[i];
      shared /= K;
    }
    for (int i = first; i < last; ++i) {
      const std::ptrdiff_t s = i * group_stride + j;
      const double next = mode == CriticTarget::self ? static_cast<double>(q[i]) : shared;
      y[static_cast<std::ptrdiff_t>(j) * K + i] =
          static_cast<float>(reward[s] + gamma * mask[s] * (next - alpha * log_prob[s]));
    }
  }
}

double actor_coefficients(std::span<const float> weight, std::span<const float> mask,
                          TerminalMask mode, int repeats, std::span<double> c) noexcept {
  const std::size_t n = weight.size();
  double all = 0, kept = 0;
  for (std::size_t s = 0; s < n; ++s) {
    all += weight[s];
    kept += static_cast<double>(weight[s]) * mask[s];
  }
  const double denominator = (mode == TerminalMask::both ? kept : all) * repeats;
  for (std::size_t s = 0; s < n; ++s) {
    const double m = mode == TerminalMask::none ? 1.0 : static_cast<double>(mask[s]);
    c[s] = denominator > 0 ? weight[s] * m / denominator : 0.0;
  }
  return all;
}

double state_weight(std::int64_t t, double gamma, bool discounted) noexcept {
  return discounted ? std::pow(gamma, static_cast<double>(t)) : 1.0;
}

float temperature_param(Temperature mode, double alpha) noexcept {
  return static_cast<float>(mode == Temperature::log ? std::log(alpha) : alpha);
}

double temperature_alpha(Temperature mode, float x) noexcept {
  return mode == Temperature::log ? std::exp(static_cast<double>(x))
                                  : std::abs(static_cast<double>(x));
}

float temperature_grad(Temperature mode, float x, double entropy, double target) noexcept {
  const double diff = entropy - target;
  switch (mode) {
    case Temperature::abs:
      return static_cast<float>((x > 0 ? 1.0 : x < 0 ? -1.0 : 0.0) * diff);
    case Temperature::log:
      return static_cast<float>(std::exp(static_cast<double>(x)) * diff);
    case Temperature::fixed:
      break;
  }
  return 0.0f;
}

float clip_temperature(Temperature mode, float x, double alpha_min, double alpha_max) noexcept {
  switch (mode) {
    case Temperature::abs:
      return std::clamp(x, static_cast<float>(alpha_min), static_cast<float>(alpha_max));
    case Temperature::log:
      return std::clamp(x, static_cast<float>(std::log(alpha_min)),
                        static_cast<float>(std::log(alpha_max)));
    case Temperature::fixed:
      break;
  }
  return x;
}

}  // namespace onsac::agents
