// The running statistics of PPO's normalisers, with Gymnasium's semantics (wrappers/utils.py
// RunningMeanStd, NormalizeObservation, NormalizeReward), in double precision.
//
// RunningMeanStd keeps per-dimension mean, population variance and a (real-valued) count. It
// starts as a prior of `initial_count` pseudo-samples with mean 0 and variance 1 (Gymnasium:
// 1e-4); a batch of n samples is merged with Chan et al.'s parallel formula:
//   delta = mean_b - mean,  N = count + n,  mean' = mean + delta n / N,
//   var' = (var count + var_b n + delta^2 count n / N) / N,  count' = N
// where mean_b and var_b are the batch's own mean and population variance (two-pass).
//
// ObservationNormalizer: obs' = clip((obs - mean) / sqrt(var + 1e-8), -clip, clip); during
// training every observation updates the statistics first (a batch of one sample), as the
// Gymnasium wrapper does; evaluation normalises with the frozen statistics.
//
// RewardScaler (Gymnasium NormalizeReward, per environment e): the discounted return
//   G_e <- G_e * gamma * (1 - terminated) + r
// updates a scalar RunningMeanStd, and the reward becomes clip(r / sqrt(var + 1e-8), -clip,
// clip). As in Gymnasium, G_e is not reset at a truncation (nor at reset).
#pragma once

#include <onsac/train/checkpoint.hpp>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace onsac::agents::ppo {

inline constexpr double kNormEpsilon = 1e-8;

class RunningMeanStd {
 public:
  explicit RunningMeanStd(std::size_t dim = 0, double initial_count = 1e-4);

  std::size_t dim() const noexcept { return mean_.size(); }
  std::span<const double> mean() const noexcept { return mean_; }
  std::span<const double> var() const noexcept { return var_; }
  double count() const noexcept { return count_; }

  // Merges n samples, stored one after the other (n * dim() values).
  void update(std::span<const double> samples, std::size_t n);
  // Merges a batch summarised by its mean, population variance and count.
  void merge(std::span<const double> batch_mean, std::span<const double> batch_var,
             double batch_count);

  // Sections "<prefix>/mean", "<prefix>/var", "<prefix>/count".
  void save(train::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const train::Checkpoint& checkpoint, const std::string& prefix);

 private:
  std::vector<double> mean_, var_;
  double count_;
  std::vector<double> batch_mean_, batch_var_;  // workspaces of update()
};

class ObservationNormalizer {
 public:
  ObservationNormalizer(std::size_t dim, bool enabled, double clip);

  bool enabled() const noexcept { return enabled_; }
  const RunningMeanStd& stats() const noexcept { return stats_; }
  RunningMeanStd& stats() noexcept { return stats_; }

  // Training: updates the statistics with `raw` (one observation), then writes the normalised
  // observation (or `raw` as float when disabled).
  void update_and_normalize(std::span<const double> raw, std::span<float> out);
  // Evaluation: the frozen statistics.
  void normalize(std::span<const double> raw, std::span<float> out) const;

 private:
  bool enabled_;
  double clip_;
  RunningMeanStd stats_;
};

class RewardScaler {
 public:
  RewardScaler(std::size_t num_envs, double gamma, bool enabled, double clip);

  bool enabled() const noexcept { return enabled_; }
  const RunningMeanStd& stats() const noexcept { return stats_; }
  std::span<const double> discounted_returns() const noexcept { return returns_; }

  // The training reward of env `e` for a raw reward (updates G_e and the statistics first).
  double scale(std::size_t e, double reward, bool terminated);

  void save(train::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const train::Checkpoint& checkpoint, const std::string& prefix);

 private:
  bool enabled_;
  double gamma_, clip_;
  RunningMeanStd stats_;
  std::vector<double> returns_;
};

}  // namespace onsac::agents::ppo
