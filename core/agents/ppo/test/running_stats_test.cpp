// The normalisers' running statistics against two-pass computations over the same data.
#include <onsac/agents/ppo/running_stats.hpp>
#include <onsac/common/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace onsac::agents::ppo {
namespace {

// Two-pass mean and population variance of dimension k of n samples (sample-major), with an
// optional prior of weight c0, mean 0 and variance 1 (its second moment about m is c0 (1 + m^2)).
struct TwoPass {
  double mean, var;
};
TwoPass two_pass(const std::vector<double>& x, std::size_t dim, std::size_t k, double c0 = 0.0) {
  const std::size_t n = x.size() / dim;
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += x[i * dim + k];
  const double total = c0 + static_cast<double>(n);
  const double m = s / total;
  double q = c0 * (1.0 + m * m);
  for (std::size_t i = 0; i < n; ++i) q += (x[i * dim + k] - m) * (x[i * dim + k] - m);
  return {m, q / total};
}

std::vector<double> data(std::size_t n, std::size_t dim, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(n * dim);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < dim; ++k)  // different scales and offsets per dimension
      x[i * dim + k] =
          3.0 * static_cast<double>(k) - 2.0 + (0.5 + static_cast<double>(k)) * rng.normal();
  return x;
}

void expect_close(double a, double b, double rel = 1e-12) {
  EXPECT_NEAR(a, b, rel * std::max(1.0, std::abs(b)));
}

TEST(RunningMeanStd, BatchesOfEverySizeMatchTwoPass) {
  const std::size_t dim = 3;
  const auto x = data(300, dim, 1);
  RunningMeanStd rms(dim, 0.0);
  // Batches of 1, 2, 7, 0, 50, 1, ... samples.
  const std::size_t sizes[] = {1, 2, 7, 0, 50, 1, 39, 100, 100};
  std::size_t off = 0;
  for (std::size_t b : sizes) {
    rms.update(std::span<const double>(x.data() + off * dim, b * dim), b);
    off += b;
  }
  ASSERT_EQ(off, 300u);
  EXPECT_EQ(rms.count(), 300.0);
  for (std::size_t k = 0; k < dim; ++k) {
    const TwoPass r = two_pass(x, dim, k);
    expect_close(rms.mean()[k], r.mean);
    expect_close(rms.var()[k], r.var);
  }
}

TEST(RunningMeanStd, GymnasiumPriorIsAWeightedPseudoSample) {
  const std::size_t dim = 2;
  const auto x = data(40, dim, 2);
  RunningMeanStd rms(dim);  // count 1e-4, mean 0, var 1
  EXPECT_EQ(rms.count(), 1e-4);
  for (std::size_t i = 0; i < 40; ++i)
    rms.update(std::span<const double>(x.data() + i * dim, dim), 1);
  for (std::size_t k = 0; k < dim; ++k) {
    const TwoPass r = two_pass(x, dim, k, 1e-4);
    expect_close(rms.mean()[k], r.mean);
    expect_close(rms.var()[k], r.var);
  }
  expect_close(rms.count(), 40.0 + 1e-4);
}

TEST(RunningMeanStd, MergingTwoAccumulatorsMatchesTheUnion) {
  const std::size_t dim = 4;
  const auto x = data(120, dim, 3);
  RunningMeanStd a(dim, 0.0), b(dim, 0.0);
  a.update(std::span<const double>(x.data(), 45 * dim), 45);
  for (std::size_t i = 45; i < 120; i += 25)
    b.update(std::span<const double>(x.data() + i * dim, 25 * dim), 25);
  a.merge(b.mean(), b.var(), b.count());
  for (std::size_t k = 0; k < dim; ++k) {
    const TwoPass r = two_pass(x, dim, k);
    expect_close(a.mean()[k], r.mean);
    expect_close(a.var()[k], r.var);
  }
  // Merging an empty batch changes nothing.
  const std::vector<double> m0(a.mean().begin(), a.mean().end());
  const std::vector<double> zero(dim, 0.0);
  a.merge(zero, zero, 0.0);
  for (std::size_t k = 0; k < dim; ++k) EXPECT_EQ(a.mean()[k], m0[k]);
}

TEST(RunningMeanStd, CheckpointRoundTripIsBitwise) {
  const auto x = data(10, 3, 4);
  RunningMeanStd a(3);
  a.update(x, 10);
  train::Checkpoint c;
  a.save(c, "s");
  RunningMeanStd b(3);
  b.load(c, "s");
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(a.mean()[k], b.mean()[k]);
    EXPECT_EQ(a.var()[k], b.var()[k]);
  }
  EXPECT_EQ(a.count(), b.count());
  RunningMeanStd wrong(2);
  EXPECT_THROW(wrong.load(c, "s"), train::CheckpointError);
}

TEST(ObservationNormalizer, NormalisesWithTheStatisticsIncludingTheObservationAndClips) {
  const std::size_t dim = 3;
  auto x = data(30, dim, 5);
  // An outlier. Among n samples that include it, |z| <= sqrt(n - 1) (it inflates the variance),
  // so a clip of 3 is what the 21st sample can reach.
  x[20 * dim + 1] = 1e4;
  const double clip = 3.0;
  ObservationNormalizer norm(dim, true, clip);
  std::vector<float> out(dim);
  bool clipped = false;
  for (std::size_t i = 0; i < 30; ++i) {
    norm.update_and_normalize(std::span<const double>(x.data() + i * dim, dim), out);
    const std::vector<double> seen(x.begin(), x.begin() + static_cast<long>((i + 1) * dim));
    for (std::size_t k = 0; k < dim; ++k) {
      const TwoPass r = two_pass(seen, dim, k, 1e-4);
      const double z = (x[i * dim + k] - r.mean) / std::sqrt(r.var + 1e-8);
      const double expected = std::clamp(z, -clip, clip);
      clipped = clipped || expected == clip;
      EXPECT_NEAR(out[k], expected, 1e-5 * std::max(1.0, std::abs(expected))) << i << " " << k;
    }
  }
  EXPECT_TRUE(clipped);
  // Evaluation: the frozen statistics are used and left unchanged.
  const double count = norm.stats().count();
  const std::vector<double> mean(norm.stats().mean().begin(), norm.stats().mean().end());
  const std::vector<double> probe = {0.5, -1.0, 2.0};
  norm.normalize(probe, out);
  for (std::size_t k = 0; k < dim; ++k)
    EXPECT_NEAR(
        out[k],
        std::clamp((probe[k] - mean[k]) / std::sqrt(norm.stats().var()[k] + 1e-8), -clip, clip),
        1e-5);
  EXPECT_EQ(norm.stats().count(), count);
  // Disabled: the raw observation, statistics untouched.
  ObservationNormalizer off(dim, false, 10.0);
  off.update_and_normalize(probe, out);
  for (std::size_t k = 0; k < dim; ++k) EXPECT_EQ(out[k], static_cast<float>(probe[k]));
  EXPECT_EQ(off.stats().count(), 1e-4);
}

TEST(RewardScaler, DividesByTheStdOfTheDiscountedReturnLikeGymnasium) {
  const double gamma = 0.9;
  // Env 0 terminates at step 3, env 1 is truncated at step 2 (its return carries on).
  const std::vector<double> r0 = {1.0, 2.0, -1.0, 3.0, 0.5, 40.0};
  const std::vector<double> r1 = {-2.0, 0.0, 1.5, 1.0, -0.5, 2.0};
  const std::vector<bool> term0 = {false, false, false, true, false, false};
  RewardScaler scaler(2, gamma, true, 10.0);
  std::vector<double> returns;  // every discounted return the statistics saw, in order
  double g0 = 0, g1 = 0;
  for (std::size_t t = 0; t < r0.size(); ++t) {
    for (int e = 0; e < 2; ++e) {
      const double r = e == 0 ? r0[t] : r1[t];
      double& g = e == 0 ? g0 : g1;
      const bool term = e == 0 && term0[t];
      g = term ? r : gamma * g + r;
      returns.push_back(g);
      const TwoPass s = two_pass(returns, 1, 0, 1e-4);
      const double expected = std::clamp(r / std::sqrt(s.var + 1e-8), -10.0, 10.0);
      EXPECT_NEAR(scaler.scale(static_cast<std::size_t>(e), r, term), expected,
                  1e-12 * std::max(1.0, std::abs(expected)))
          << "t " << t << " env " << e;
    }
  }
  EXPECT_NEAR(scaler.discounted_returns()[0], g0, 1e-12);
  EXPECT_NEAR(scaler.discounted_returns()[1], g1, 1e-12);

  // Save/load continues identically.
  train::Checkpoint c;
  scaler.save(c, "r");
  RewardScaler other(2, gamma, true, 10.0);
  other.load(c, "r");
  EXPECT_EQ(other.scale(1, 0.7, false), scaler.scale(1, 0.7, false));

  RewardScaler off(1, gamma, false, 10.0);
  EXPECT_EQ(off.scale(0, 123.0, false), 123.0);
}

}  // namespace
}  // namespace onsac::agents::ppo
