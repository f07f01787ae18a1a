#include <onsac/agents/ppo/running_stats.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace onsac::agents::ppo {

RunningMeanStd::RunningMeanStd(std::size_t dim, double initial_count)
    : mean_(dim, 0.0),
      var_(dim, 1.0),
      count_(initial_count),
      batch_mean_(dim, 0.0),
      batch_var_(dim, 0.0) {
  if (!(initial_count >= 0.0))
    throw std::invalid_argument("RunningMeanStd: the initial count must be >= 0");
}

void RunningMeanStd::update(std::span<const double> samples, std::size_t n) {
  const std::size_t d = dim();
  if (samples.size() != n * d)
    throw std::invalid_argument("RunningMeanStd::update: expected n * dim values");
  if (n == 0) return;
  for (std::size_t k = 0; k < d; ++k) {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += samples[i * d + k];
    const double m = s / static_cast<double>(n);
    double q = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = samples[i * d + k] - m;
      q += x * x;
    }
    batch_mean_[k] = m;
    batch_var_[k] = q / static_cast<double>(n);
  }
  merge(batch_mean_, batch_var_, static_cast<double>(n));
}

void RunningMeanStd::merge(std::span<const double> batch_mean, std::span<const double> batch_var,
                           double batch_count) {
  const std::size_t d = dim();
  if (batch_mean.size() != d || batch_var.size() != d)
    throw std::invalid_argument("RunningMeanStd::merge: dimension mismatch");
  const double total = count_ + batch_count;
  if (!(total > 0.0)) return;
  for (std::size_t k = 0; k < d; ++k) {
    const double delta = batch_mean[k] - mean_[k];
    const double m2 = var_[k] * count_ + batch_var[k] * batch_count +
                      delta * delta * count_ * batch_count / total;
    mean_[k] += delta * batch_count / total;
    var_[k] = m2 / total;
  }
  count_ = total;
}

void RunningMeanStd::save(train::Checkpoint& c, const std::string& prefix) const {
  c.put_array<double>(prefix + "/mean", mean_);
  c.put_array<double>(prefix + "/var", var_);
  c.put_value<double>(prefix + "/count", count_);
}

void RunningMeanStd::load(const train::Checkpoint& c, const std::string& prefix) {
  c.get_array<double>(prefix + "/mean", mean_);
  c.get_array<double>(prefix + "/var", var_);
  count_ = c.get_value<double>(prefix + "/count");
}

ObservationNormalizer::ObservationNormalizer(std::size_t dim, bool enabled, double clip)
    : enabled_(enabled), clip_(clip), stats_(dim) {}

void ObservationNormalizer::update_and_normalize(std::span<const double> raw,
                                                 std::span<float> out) {
  if (enabled_) stats_.update(raw, 1);
  normalize(raw, out);
}

void ObservationNormalizer::normalize(std::span<const double> raw, std::span<float> out) const {
  const std::size_t d = stats_.dim();
  if (raw.size() != d || out.size() != d)
    throw std::invalid_argument("ObservationNormalizer: dimension mismatch");
  if (!enabled_) {
    for (std::size_t k = 0; k < d; ++k) out[k] = static_cast<float>(raw[k]);
    return;
  }
  const auto mean = stats_.mean(), var = stats_.var();
  for (std::size_t k = 0; k < d; ++k) {
    const double z = (raw[k] - mean[k]) / std::sqrt(var[k] + kNormEpsilon);
    out[k] = static_cast<float>(std::clamp(z, -clip_, clip_));
  }
}

RewardScaler::RewardScaler(std::size_t num_envs, double gamma, bool enabled, double clip)
    : enabled_(enabled), gamma_(gamma), clip_(clip), stats_(1), returns_(num_envs, 0.0) {}

double RewardScaler::scale(std::size_t e, double reward, bool terminated) {
  if (!enabled_) return reward;
  double& g = returns_.at(e);
  g = g * gamma_ * (terminated ? 0.0 : 1.0) + reward;
  stats_.update(std::span<const double>(&g, 1), 1);
  return std::clamp(reward / std::sqrt(stats_.var()[0] + kNormEpsilon), -clip_, clip_);
}

void RewardScaler::save(train::Checkpoint& c, const std::string& prefix) const {
  stats_.save(c, prefix);
  c.put_array<double>(prefix + "/discounted_returns", returns_);
}

void RewardScaler::load(const train::Checkpoint& c, const std::string& prefix) {
  stats_.load(c, prefix);
  c.get_array<double>(prefix + "/discounted_returns", returns_);
}

}  // namespace onsac::agents::ppo
