// The clipped surrogate and value losses against independent formulas (CleanRL's min-form of
// the surrogate, PyTorch's std for the advantage normalisation) and their gradients against
// central finite differences.
#include <onsac/agents/ppo/losses.hpp>
#include <onsac/common/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace onsac::agents::ppo {
namespace {

// -mean min(A r, A clip(r)): the textbook form, equal to mean max(-A r, -A clip(r)).
double surrogate_ref(const std::vector<double>& lp, const std::vector<double>& old,
                     const std::vector<double>& adv, double c) {
  double s = 0;
  for (std::size_t i = 0; i < lp.size(); ++i) {
    const double r = std::exp(lp[i] - old[i]);
    s += std::min(adv[i] * r, adv[i] * std::min(std::max(r, 1 - c), 1 + c));
  }
  return -s / static_cast<double>(lp.size());
}

double value_ref(const std::vector<double>& v, const std::vector<double>& old,
                 const std::vector<double>& ret, bool clipped, double c) {
  double s = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double u = (v[i] - ret[i]) * (v[i] - ret[i]);
    double vc = v[i];
    if (v[i] - old[i] > c) vc = old[i] + c;
    if (v[i] - old[i] < -c) vc = old[i] - c;
    const double cl = (vc - ret[i]) * (vc - ret[i]);
    s += clipped ? std::max(u, cl) : u;
  }
  return 0.5 * s / static_cast<double>(v.size());
}

// Log-ratios spread over (-0.6, 0.6) but at least 1e-3 away from the kinks at log(1 +- c).
std::vector<double> log_ratios(std::size_t n, double c, Rng& rng) {
  std::vector<double> lr(n);
  for (auto& x : lr) {
    do {
      x = rng.uniform(-0.6, 0.6);
    } while (std::abs(x - std::log(1 + c)) < 1e-3 || std::abs(x - std::log(1 - c)) < 1e-3 ||
             std::abs(x) < 1e-3);
  }
  return lr;
}

TEST(ClippedSurrogate, LossDiagnosticsAndGradientMatchReferenceAndFiniteDifferences) {
  const std::size_t m = 64;
  const double c = 0.2;
  Rng rng(11);
  const auto lr = log_ratios(m, c, rng);
  std::vector<double> old(m), lp(m), adv(m);
  int inside = 0, clipped_pos = 0, clipped_neg = 0, below_pos = 0;
  for (std::size_t i = 0; i < m; ++i) {
    old[i] = rng.normal() - 2.0;
    lp[i] = old[i] + lr[i];
    adv[i] = rng.normal();
    const double r = std::exp(lr[i]);
    if (std::abs(r - 1) <= c)
      ++inside;
    else if (adv[i] > 0 && r > 1 + c)
      ++clipped_pos;
    else if (adv[i] < 0 && r < 1 - c)
      ++clipped_neg;
    else
      ++below_pos;  // outside the range but the unclipped term is the larger
  }
  // Every branch is exercised.
  ASSERT_GT(inside, 0);
  ASSERT_GT(clipped_pos, 0);
  ASSERT_GT(clipped_neg, 0);
  ASSERT_GT(below_pos, 0);

  std::vector<double> grad(m);
  const PolicyLossStats s = clipped_surrogate<double>(lp, old, adv, c, grad);
  EXPECT_NEAR(s.loss, surrogate_ref(lp, old, adv, c), 1e-14);
  double kl = 0, okl = 0, frac = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double r = std::exp(lp[i] - old[i]);
    kl += (r - 1) - std::log(r);
    okl += -(lp[i] - old[i]);
    frac += std::abs(r - 1) > c ? 1 : 0;
  }
  EXPECT_NEAR(s.approx_kl, kl / m, 1e-14);
  EXPECT_NEAR(s.old_approx_kl, okl / m, 1e-14);
  EXPECT_DOUBLE_EQ(s.clipfrac, frac / m);
  EXPECT_DOUBLE_EQ(s.clipfrac, static_cast<double>(m - static_cast<std::size_t>(inside)) / m);

  const double h = 1e-6;
  for (std::size_t i = 0; i < m; ++i) {
    auto plus = lp, minus = lp;
    plus[i] += h;
    minus[i] -= h;
    const double fd =
        (surrogate_ref(plus, old, adv, c) - surrogate_ref(minus, old, adv, c)) / (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-8) << i;
  }

  // float instantiation agrees with double.
  std::vector<float> lpf(lp.begin(), lp.end()), oldf(old.begin(), old.end()),
      advf(adv.begin(), adv.end()), gf(m);
  const PolicyLossStats sf = clipped_surrogate<float>(lpf, oldf, advf, c, gf);
  EXPECT_NEAR(sf.loss, s.loss, 1e-5);
}

TEST(ValueLoss, ClippedAndUnclippedMatchReferenceAndFiniteDifferences) {
  const std::size_t m = 64;
  const double c = 0.2;
  Rng rng(12);
  std::vector<double> v(m), old(m), ret(m);
  int inside = 0, clipped_wins = 0, unclipped_wins_outside = 0;
  for (std::size_t i = 0; i < m; ++i) {
    old[i] = rng.normal();
    double d;
    do {
      d = rng.uniform(-0.6, 0.6);
    } while (std::abs(std::abs(d) - c) < 1e-3);
    v[i] = old[i] + d;
    ret[i] = old[i] + rng.normal(0.0, 0.5);
    const double vc = old[i] + std::clamp(d, -c, c);
    const double u = (v[i] - ret[i]) * (v[i] - ret[i]), cl = (vc - ret[i]) * (vc - ret[i]);
    if (std::abs(d) < c)
      ++inside;
    else if (cl > u)
      ++clipped_wins;
    else
      ++unclipped_wins_outside;
    ASSERT_GT(std::abs(u - cl) + (std::abs(d) < c ? 1.0 : 0.0), 1e-4) << "too close to a kink";
  }
  ASSERT_GT(inside, 0);
  ASSERT_GT(clipped_wins, 0);
  ASSERT_GT(unclipped_wins_outside, 0);

  for (const bool clipped : {true, false}) {
    std::vector<double> grad(m);
    const double loss = value_loss<double>(v, old, ret, clipped, c, grad);
    EXPECT_NEAR(loss, value_ref(v, old, ret, clipped, c), 1e-14);
    const double h = 1e-6;
    for (std::size_t i = 0; i < m; ++i) {
      auto plus = v, minus = v;
      plus[i] += h;
      minus[i] -= h;
      const double fd =
          (value_ref(plus, old, ret, clipped, c) - value_ref(minus, old, ret, clipped, c)) /
          (2 * h);
      EXPECT_NEAR(grad[i], fd, 1e-8) << i << (clipped ? " clipped" : " unclipped");
    }
  }
}

TEST(NormalizeAdvantages, ZeroMeanUnitUnbiasedStd) {
  Rng rng(13);
  std::vector<double> a(64), out(64);
  for (auto& x : a) x = 5.0 + 3.0 * rng.normal();
  normalize_advantages<double>(a, out);
  double mean = 0;
  for (double x : a) mean += x;
  mean /= 64;
  double q = 0;
  for (double x : a) q += (x - mean) * (x - mean);
  const double sd = std::sqrt(q / 63);
  for (std::size_t i = 0; i < 64; ++i) EXPECT_NEAR(out[i], (a[i] - mean) / (sd + 1e-8), 1e-12);
  // Constant advantages become zeros (the 1e-8 guard), a single one too.
  std::vector<double> same(8, 2.5), z(8);
  normalize_advantages<double>(same, z);
  for (double x : z) EXPECT_EQ(x, 0.0);
}

}  // namespace
}  // namespace onsac::agents::ppo
