// GAE against a hand-computed example (a termination and a truncation in one batch) and against
// the forward-sum definition A_t = sum_k (gamma lambda)^k delta_{t+k} within an episode.
#include <onsac/agents/ppo/gae.hpp>
#include <onsac/common/random.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace onsac::agents::ppo {
namespace {

TEST(Gae, HandComputedExampleWithTerminationAndTruncation) {
  // Two envs, four steps, gamma = lambda = 0.5 (gamma lambda = 0.25); sample i = 2 t + e.
  // env 0: terminates at t = 1 (its next value 100 must be ignored), bootstrap V(s_4) = 4.
  //   delta = [1 + .5*1 - .5, 2 - 1, 3 + .5*2 - 1.5, 4 + .5*4 - 2] = [1, 1, 2.5, 4]
  //   A = [1 + .25*1, 1, 2.5 + .25*4, 4] = [1.25, 1, 3.5, 4];  R = A + V = [1.75, 2, 5, 6]
  // env 1: truncated at t = 1 with V(final observation) = 6, bootstrap V(s_4) = -2.
  //   delta = [0 + .5*2 - 1, 1 + .5*6 - 2, 0 + .5*1 - 0, -1 + .5*(-2) - 1] = [0, 2, .5, -3]
  //   A = [0 + .25*2, 2, .5 + .25*(-3), -3] = [.5, 2, -.25, -3];  R = [1.5, 4, -.25, -2]
  const std::vector<float> rewards = {1, 0, 2, 1, 3, 0, 4, -1};
  const std::vector<float> values = {0.5f, 1, 1, 2, 1.5f, 0, 2, 1};
  const std::vector<float> next_values = {1, 2, 100, 6, 2, 1, 4, -2};
  const std::vector<std::uint8_t> terminated = {0, 0, 1, 0, 0, 0, 0, 0};
  const std::vector<std::uint8_t> ended = {0, 0, 1, 1, 0, 0, 0, 0};
  std::vector<float> adv(8), ret(8);
  compute_gae({rewards, values, next_values, terminated, ended, 4, 2}, 0.5, 0.5, adv, ret);
  const std::vector<float> expected_adv = {1.25f, 0.5f, 1, 2, 3.5f, -0.25f, 4, -3};
  const std::vector<float> expected_ret = {1.75f, 1.5f, 2, 4, 5, -0.25f, 6, -2};
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_FLOAT_EQ(adv[i], expected_adv[i]) << i;
    EXPECT_FLOAT_EQ(ret[i], expected_ret[i]) << i;
  }

  // The truncation treated as a termination (CleanRL): env 1's step 1 loses its bootstrap:
  // delta_1 = 1 - 2 = -1, A_1 = -1, A_0 = 0 + .25 * (-1) = -0.25.
  const std::vector<std::uint8_t> as_termination = {0, 0, 1, 1, 0, 0, 0, 0};
  compute_gae({rewards, values, next_values, as_termination, ended, 4, 2}, 0.5, 0.5, adv, ret);
  EXPECT_FLOAT_EQ(adv[3], -1.0f);
  EXPECT_FLOAT_EQ(adv[1], -0.25f);
  EXPECT_FLOAT_EQ(adv[0], 1.25f);  // env 0 unchanged
}

TEST(Gae, MatchesTheForwardSumDefinition) {
  const std::size_t T = 64, E = 3;
  const double gamma = 0.99, lambda = 0.95;
  Rng rng(9);
  std::vector<float> r(T * E), v(T * E), nv(T * E);
  std::vector<std::uint8_t> term(T * E, 0), end(T * E, 0);
  for (std::size_t i = 0; i < T * E; ++i) {
    r[i] = static_cast<float>(rng.normal());
    v[i] = static_cast<float>(rng.normal());
    nv[i] = static_cast<float>(rng.normal());
    const double u = rng.uniform();
    if (u < 0.05) {
      term[i] = end[i] = 1;
    } else if (u < 0.1) {
      end[i] = 1;  // truncation
    }
  }
  std::vector<float> adv(T * E), ret(T * E);
  compute_gae({r, v, nv, term, end, T, E}, gamma, lambda, adv, ret);
  for (std::size_t e = 0; e < E; ++e)
    for (std::size_t t = 0; t < T; ++t) {
      double a = 0, w = 1;
      for (std::size_t k = t; k < T; ++k) {
        const std::size_t i = k * E + e;
        const double delta = r[i] + (term[i] ? 0.0 : gamma * nv[i]) - v[i];
        a += w * delta;
        if (end[i]) break;
        w *= gamma * lambda;
      }
      const std::size_t i = t * E + e;
      EXPECT_NEAR(adv[i], a, 1e-5 * std::max(1.0, std::abs(a))) << "t " << t << " env " << e;
      EXPECT_NEAR(ret[i], a + v[i], 1e-5 * std::max(1.0, std::abs(a + v[i])));
    }
}

TEST(Gae, RejectsMismatchedSizes) {
  std::vector<float> a(4), b(3);
  std::vector<std::uint8_t> m(4);
  EXPECT_THROW(compute_gae({a, a, b, m, m, 2, 2}, 0.9, 0.9, a, a), std::invalid_argument);
}

}  // namespace
}  // namespace onsac::agents::ppo
