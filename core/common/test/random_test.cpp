#include <onsac/common/random.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace onsac {
namespace {

// xoshiro256** reference output for the state {1, 2, 3, 4}, computed from the published reference
// implementation's algorithm (prng.di.unimi.it) by hand-unrolled steps below.
TEST(Rng, XoshiroStepMatchesReferenceAlgorithm) {
  Rng r(0);
  Rng::State st = r.state();
  st.s = {1, 2, 3, 4};
  r.set_state(st);
  // Independent transcription of xoshiro256** next().
  std::uint64_t s[4] = {1, 2, 3, 4};
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t expected = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    ASSERT_EQ(r.next(), expected) << "at draw " << i;
  }
  // The first output for {1,2,3,4} is 11520 (= rotl(2*5,7)*9), the published first value.
  Rng q(0);
  q.set_state(Rng::State{{1, 2, 3, 4}, 0.0, 0});
  EXPECT_EQ(q.next(), 11520u);
}

TEST(Rng, SameSeedSameStreamDifferentNamesDiffer) {
  Rng a = Rng::derive(7, "reset"), b = Rng::derive(7, "reset"), c = Rng::derive(7, "explore");
  Rng d = Rng::derive(8, "reset");
  for (int i = 0; i < 10; ++i) {
    const auto x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
    EXPECT_NE(x, d.next());
  }
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(42);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 0.002);
}

TEST(Rng, NormalMoments) {
  Rng r(3);
  const int n = 200000;
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    m1 += z;
    m2 += z * z;
    m3 += z * z * z;
    m4 += z * z * z * z;
  }
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  EXPECT_NEAR(m1, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / n));
}

TEST(Rng, BelowIsUnbiasedAndInRange) {
  Rng r(11);
  const std::uint64_t n = 7;
  std::vector<int> counts(n, 0);
  const int draws = 70000;
  for (int i = 0; i < draws; ++i) {
    const auto k = r.below(n);
    ASSERT_LT(k, n);
    ++counts[k];
  }
  // Chi-square with 6 dof: 99.9 % quantile is 22.46.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - draws / 7.0) * (c - draws / 7.0) / (draws / 7.0);
  EXPECT_LT(chi2, 22.46);
}

TEST(Rng, StateRoundTripIncludesCachedNormal) {
  Rng r(5);
  (void)r.normal();  // leaves a cached spare
  const Rng::State st = r.state();
  const double next1 = r.normal(), next2 = r.normal();
  Rng q(999);
  q.set_state(st);
  EXPECT_EQ(q.normal(), next1);
  EXPECT_EQ(q.normal(), next2);
}

}  // namespace
}  // namespace onsac
