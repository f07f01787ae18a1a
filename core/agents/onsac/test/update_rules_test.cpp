// The update rules of spec §2 against numbers worked out by hand.
#include <onsac/agents/onsac/update_rules.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace onsac::agents {
namespace {

// Three critics, two transitions. q_next(i, j) column-major with ld 3.
const std::vector<float> kQNext = {1.0f, 4.0f,  -2.0f,  // j = 0: critics 0, 1, 2
                                   0.5f, 0.25f, 3.0f};  // j = 1
const std::vector<float> kReward = {1.0f, -1.0f};
const std::vector<float> kMask = {1.0f, 0.0f};  // the second transition is terminal
const std::vector<float> kLogProb = {-2.0f, 5.0f};

TEST(TdTargets, SelfBootstrapUsesEachCriticsOwnValue) {
  std::vector<float> y(6);
  td_targets(kQNext.data(), 3, 3, 2, kReward.data(), kMask.data(), kLogProb.data(), 0, 0.5, 0.9,
             CriticTarget::self, y.data());
  // j = 0: y_i = 1 + 0.9 * (q_i - 0.5 * -2) = 1 + 0.9 * (q_i + 1)
  EXPECT_FLOAT_EQ(y[0], 1 + 0.9 * 2.0);
  EXPECT_FLOAT_EQ(y[1], 1 + 0.9 * 5.0);
  EXPECT_FLOAT_EQ(y[2], 1 + 0.9 * -1.0);
  // j = 1 is terminal: y = r for every critic, whatever its value.
  EXPECT_FLOAT_EQ(y[3], -1.0f);
  EXPECT_FLOAT_EQ(y[4], -1.0f);
  EXPECT_FLOAT_EQ(y[5], -1.0f);
}

TEST(TdTargets, MinAndMeanShareOneValueAcrossCritics) {
  std::vector<float> y(6);
  td_targets(kQNext.data(), 3, 3, 2, kReward.data(), kMask.data(), kLogProb.data(), 0, 0.5, 0.9,
             CriticTarget::min, y.data());
  for (int i = 0; i < 3; ++i)
    EXPECT_FLOAT_EQ(y[static_cast<std::size_t>(i)], 1 + 0.9 * (-2.0 + 1.0));
  td_targets(kQNext.data(), 3, 3, 2, kReward.data(), kMask.data(), kLogProb.data(), 0, 0.5, 0.9,
             CriticTarget::mean, y.data());
  for (int i = 0; i < 3; ++i)
    EXPECT_FLOAT_EQ(y[static_cast<std::size_t>(i)], 1 + 0.9 * (1.0 + 1.0));
  EXPECT_FLOAT_EQ(y[4], -1.0f);
}

TEST(TdTargets, IndependentMinibatchesReadEachCriticsOwnTransitions) {
  // Two critics with one transition each (group stride 1): critic 1 sees reward 3, mask 1.
  const std::vector<float> q = {2.0f, 7.0f};  // K x B = 2 x 1
  const std::vector<float> r = {1.0f, 3.0f}, m = {0.0f, 1.0f}, lp = {9.0f, 1.0f};
  std::vector<float> y(2);
  td_targets(q.data(), 2, 2, 1, r.data(), m.data(), lp.data(), 1, 2.0, 0.5, CriticTarget::self,
             y.data());
  EXPECT_FLOAT_EQ(y[0], 1.0f);                         // terminal
  EXPECT_FLOAT_EQ(y[1], 3.0f + 0.5f * (7.0f - 2.0f));  // 3 + 0.5 (7 - 2 * 1)
}

// D: episode 1 terminates after 3 steps, episode 2 is truncated after 2; gamma = 0.5, R = 2.
const std::vector<float> kW = {1.0f, 0.5f, 0.25f, 1.0f, 0.5f};
const std::vector<float> kM = {1.0f, 1.0f, 0.0f, 1.0f, 1.0f};

TEST(ActorCoefficients, ReferenceMasksTheTerminalStepInTheNumeratorOnly) {
  std::vector<double> c(5);
  const double sum = actor_coefficients(kW, kM, TerminalMask::numerator, 2, c);
  EXPECT_DOUBLE_EQ(sum, 3.25);
  // c = w m / (R sum w) = w m / 6.5
  const std::vector<double> want = {1 / 6.5, 0.5 / 6.5, 0.0, 1 / 6.5, 0.5 / 6.5};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(c[i], want[i]) << i;
}

TEST(ActorCoefficients, BothDropsTheTerminalStep) {
  std::vector<double> c(5);
  actor_coefficients(kW, kM, TerminalMask::both, 2, c);
  const std::vector<double> want = {1 / 6.0, 0.5 / 6.0, 0.0, 1 / 6.0, 0.5 / 6.0};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(c[i], want[i]) << i;
}

TEST(ActorCoefficients, NoneKeepsEveryVisitedState) {
  std::vector<double> c(5);
  actor_coefficients(kW, kM, TerminalMask::none, 2, c);
  const std::vector<double> want = {1 / 6.5, 0.5 / 6.5, 0.25 / 6.5, 1 / 6.5, 0.5 / 6.5};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(c[i], want[i]) << i;
}

TEST(ActorCoefficients, UndiscountedWeightsAverageUniformly) {
  const std::vector<float> w(5, 1.0f);
  std::vector<double> c(5);
  actor_coefficients(w, kM, TerminalMask::numerator, 2, c);
  const std::vector<double> want = {0.1, 0.1, 0.0, 0.1, 0.1};  // 1 / (2 * 5)
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(c[i], want[i]) << i;
  actor_coefficients(w, kM, TerminalMask::both, 2, c);  // sum m / sum m: 1 / (2 * 4)
  EXPECT_DOUBLE_EQ(c[0], 0.125);
  EXPECT_DOUBLE_EQ(c[2], 0.0);
}

TEST(ActorCoefficients, AllMaskedGivesZeroNotNan) {
  const std::vector<float> w = {1.0f}, m = {0.0f};
  std::vector<double> c(1, 7.0);
  actor_coefficients(w, m, TerminalMask::both, 10, c);
  EXPECT_EQ(c[0], 0.0);
}

TEST(StateWeight, IsGammaToTheStepIndexOrOne) {
  EXPECT_DOUBLE_EQ(state_weight(0, 0.995, true), 1.0);
  EXPECT_DOUBLE_EQ(state_weight(3, 0.5, true), 0.125);
  EXPECT_NEAR(state_weight(999, 0.995, true), std::exp(999 * std::log(0.995)), 1e-15);
  EXPECT_DOUBLE_EQ(state_weight(999, 0.995, false), 1.0);
}

TEST(Temperature, AbsParameterisation) {
  const float x = temperature_param(Temperature::abs, 1e-6);
  EXPECT_FLOAT_EQ(x, 1e-6f);
  EXPECT_DOUBLE_EQ(temperature_alpha(Temperature::abs, -0.25f), 0.25);
  // L = |x| (H - Ht): dL/dx = sign(x) (H - Ht).
  EXPECT_FLOAT_EQ(temperature_grad(Temperature::abs, 0.3f, 0.5, -1.0), 1.5f);
  EXPECT_FLOAT_EQ(temperature_grad(Temperature::abs, -0.3f, 0.5, -1.0), -1.5f);
  EXPECT_FLOAT_EQ(clip_temperature(Temperature::abs, -0.001f, 1e-6, 1.0), 1e-6f);
  EXPECT_FLOAT_EQ(clip_temperature(Temperature::abs, 3.0f, 1e-6, 1.0), 1.0f);
  EXPECT_FLOAT_EQ(clip_temperature(Temperature::abs, 0.2f, 1e-6, 1.0), 0.2f);
}

TEST(Temperature, LogParameterisation) {
  const float x = temperature_param(Temperature::log, 0.1);
  EXPECT_FLOAT_EQ(x, static_cast<float>(std::log(0.1)));
  EXPECT_NEAR(temperature_alpha(Temperature::log, x), 0.1, 1e-7);
  // L = exp(x) (H - Ht): dL/dx = exp(x) (H - Ht).
  EXPECT_FLOAT_EQ(temperature_grad(Temperature::log, x, -3.0, -1.0),
                  static_cast<float>(std::exp(x) * -2.0));
  EXPECT_FLOAT_EQ(clip_temperature(Temperature::log, -20.0f, 1e-6, 1.0),
                  static_cast<float>(std::log(1e-6)));
  EXPECT_FLOAT_EQ(clip_temperature(Temperature::log, 0.5f, 1e-6, 1.0), 0.0f);
}

// dL/dx against central differences of L(x) = temperature_alpha(x) (H - H_target), in double
// around float points (away from abs's kink at 0).
TEST(Temperature, GradientMatchesFiniteDifferencesOfTheLoss) {
  const double H = 0.7, Ht = -3.0;
  for (const Temperature mode : {Temperature::abs, Temperature::log}) {
    for (const float x : {-0.8f, -0.05f, 0.003f, 0.4f, 1.5f}) {
      // alpha(x) read at float points x +- h, h a float step of x (so the points are exact).
      const float up = std::nextafter(x, 10.0f), down = std::nextafter(x, -10.0f);
      const float hi = x + 64 * (up - x), lo = x - 64 * (x - down);
      const double fd = (temperature_alpha(mode, hi) - temperature_alpha(mode, lo)) * (H - Ht) /
                        (static_cast<double>(hi) - static_cast<double>(lo));
      EXPECT_NEAR(temperature_grad(mode, x, H, Ht), fd, 1e-5 * (1.0 + std::abs(fd)))
          << (mode == Temperature::abs ? "abs" : "log") << " x = " << x;
    }
  }
}

TEST(Temperature, FixedNeverMoves) {
  EXPECT_EQ(temperature_grad(Temperature::fixed, 0.2f, 5.0, -1.0), 0.0f);
  EXPECT_EQ(clip_temperature(Temperature::fixed, 0.2f, 0.5, 1.0), 0.2f);
}

TEST(Parse, NamesAndErrors) {
  EXPECT_EQ(parse_critic_target("mean"), CriticTarget::mean);
  EXPECT_EQ(parse_terminal_mask("both"), TerminalMask::both);
  EXPECT_EQ(parse_temperature("log"), Temperature::log);
  EXPECT_THROW(parse_critic_target("max"), std::invalid_argument);
}

}  // namespace
}  // namespace onsac::agents
