// The actor and temperature steps of the agent against an independent double-precision
// computation (spec §2): the weights of D (gamma^t restarting every episode, or 1), the terminal
// masking (reference quirk and the alternatives), the actor loss over R reparameterised samples
// per state with Q = the mean of the critics, its pathwise gradient (finite differences of the
// independent loss), the entropy estimate, and one temperature step of each parameterisation.
#include "test_support.hpp"

#include <algorithm>

namespace onsac::agents::test {
namespace {

struct Case {
  std::string name;
  std::string extra;
};
class ActorStepTest : public ::testing::TestWithParam<Case> {};

TEST_P(ActorStepTest, LossWeightsAndGradientMatchIndependentComputation) {
  auto a = make_agent(
      small_config("temperature = \"fixed\"\nalpha_init = 0.2\ngamma = 0.9\n" + GetParam().extra),
      "Hopper-v5");
  a->collect();
  const OnsacConfig& cfg = a->config();
  const auto& ab = a->actor_batch();
  ASSERT_GT(ab.size, 4u);

  // D's weights: gamma^t, t restarting at 0 at every episode start; m = 0 exactly at the step that
  // terminated its episode (random Hopper episodes all terminate within the time limit).
  int episodes = 0;
  std::int64_t t = 0;
  for (std::size_t n = 0; n < ab.size; ++n) {
    if (n == 0 || ab.mask[n - 1] == 0.0f) t = 0;
    const double w = cfg.discounted_actor ? std::pow(cfg.gamma, static_cast<double>(t)) : 1.0;
    EXPECT_FLOAT_EQ(ab.weight[n], static_cast<float>(w)) << n;
    if (ab.mask[n] == 0.0f) ++episodes;
    ++t;
  }
  EXPECT_EQ(episodes, cfg.episodes_per_iteration);
  EXPECT_EQ(ab.mask[ab.size - 1], 0.0f);

  std::vector<RefMlp> q;
  for (int k = 0; k < cfg.critics; ++k) q.push_back(ref_critic(*a, a->critics(), k));
  RefMlp pi = ref_actor(*a);
  const double alpha = a->alpha();
  a->actor_update();

  const IndependentActorLoss ind = independent_actor_loss(*a, pi, q, alpha);
  for (std::size_t s = 0; s < ab.size; ++s) EXPECT_NEAR(ab.coef[s], ind.coef[s], 1e-12) << s;
  EXPECT_NEAR(ab.loss, ind.loss, 1e-4 * (1e-3 + std::abs(ind.loss)));
  EXPECT_NEAR(ab.entropy, ind.entropy, 1e-4 * (1e-3 + std::abs(ind.entropy)));

  // Gradient: central differences of the independent loss (same noise) w.r.t. actor parameters.
  const auto grads = a->actor().grads();
  const std::size_t P = pi.p.size();
  Rng pick(11);
  std::vector<std::size_t> idx = {0, P - 1, P - 2, P / 2};
  for (int n = 0; n < 25; ++n) idx.push_back(static_cast<std::size_t>(pick.below(P)));
  std::vector<double> fd(idx.size());
  double scale = 0;
  for (std::size_t n = 0; n < idx.size(); ++n) {
    const double h = 1e-5, p0 = pi.p[idx[n]];
    pi.p[idx[n]] = p0 + h;
    const double lp = independent_actor_loss(*a, pi, q, alpha).loss;
    pi.p[idx[n]] = p0 - h;
    const double lm = independent_actor_loss(*a, pi, q, alpha).loss;
    pi.p[idx[n]] = p0;
    fd[n] = (lp - lm) / (2 * h);
    scale = std::max(scale, std::abs(fd[n]));
  }
  ASSERT_GT(scale, 0.0);
  for (std::size_t n = 0; n < idx.size(); ++n)
    EXPECT_NEAR(grads[idx[n]], fd[n], 3e-3 * (std::abs(fd[n]) + 0.01 * scale))
        << "parameter " << idx[n];
}

INSTANTIATE_TEST_SUITE_P(
    Weights, ActorStepTest,
    ::testing::Values(Case{"discounted_reference_mask", ""},
                      Case{"discounted_mask_both", "terminal_mask = \"both\"\n"},
                      Case{"discounted_mask_none", "terminal_mask = \"none\"\n"},
                      Case{"undiscounted", "discounted_actor = false\n"},
                      Case{"undiscounted_mask_both",
                           "discounted_actor = false\nterminal_mask = \"both\"\n"},
                      Case{"separate_critics", "independent_minibatches = true\n"}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// One RMSProp step (optax: decay 0.9, eps 1e-8 inside the root, lr 3e-4) from a zero accumulator,
// then the clip; computed here from the reported entropy.
float rmsprop_first_step(float x, float g) {
  const double nu = 0.1 * static_cast<double>(g) * g;
  return static_cast<float>(x - 3e-4 * g / std::sqrt(nu + 1e-8));
}

TEST(TemperatureStep, AbsGrowsAlphaWhenEntropyIsBelowTarget) {
  auto a = make_agent(small_config("target_entropy = 10.0\n"), "Hopper-v5");
  a->collect();
  const float x0 = a->temperature_param();
  EXPECT_FLOAT_EQ(x0, 1e-6f);
  a->actor_update();
  const double H = a->actor_batch().entropy;
  ASSERT_LT(H, 10.0);
  const float g = static_cast<float>(H - 10.0);  // sign(x) (H - H_target), x > 0
  const float want = std::clamp(rmsprop_first_step(x0, g), 1e-6f, 1.0f);
  EXPECT_FLOAT_EQ(a->temperature_param(), want);
  EXPECT_GT(a->alpha(), 1e-6);
  EXPECT_NEAR(a->actor_batch().alpha_loss, 1e-6 * (H - 10.0), 1e-12);
}

TEST(TemperatureStep, AbsIsClippedAtItsFloor) {
  // Default target -dim(A): a fresh policy's entropy is above it, so the step lowers x; from 1e-4
  // the RMSProp step (about 1e-3) overshoots the floor, and the clip holds x at 1e-6.
  auto a = make_agent(small_config("alpha_init = 1e-4\n"), "Hopper-v5");
  a->collect();
  const float x0 = a->temperature_param();
  ASSERT_EQ(x0, 1e-4f);
  a->actor_update();
  const double H = a->actor_batch().entropy;
  EXPECT_DOUBLE_EQ(a->target_entropy(), -3.0);
  ASSERT_GT(H, a->target_entropy());
  const float unclipped = rmsprop_first_step(x0, static_cast<float>(H - a->target_entropy()));
  ASSERT_LT(unclipped, 1e-6f);               // the step did leave the range ...
  EXPECT_EQ(a->temperature_param(), 1e-6f);  // ... and was clipped back
}

TEST(TemperatureStep, AbsIsClippedAtItsCeiling) {
  // Entropy below a target of 10: the step raises x past 1 from just under it.
  auto a = make_agent(small_config("alpha_init = 0.9999\ntarget_entropy = 10.0\n"), "Hopper-v5");
  a->collect();
  const float x0 = a->temperature_param();
  ASSERT_EQ(x0, 0.9999f);
  a->actor_update();
  const double H = a->actor_batch().entropy;
  ASSERT_LT(H, 10.0);
  const float unclipped = rmsprop_first_step(x0, static_cast<float>(H - 10.0));
  ASSERT_GT(unclipped, 1.0f);
  EXPECT_EQ(a->temperature_param(), 1.0f);
}

TEST(TemperatureStep, LogParameterisation) {
  auto a = make_agent(small_config("temperature = \"log\"\nalpha_init = 0.1\n"), "Hopper-v5");
  a->collect();
  const float x0 = a->temperature_param();
  EXPECT_FLOAT_EQ(x0, static_cast<float>(std::log(0.1)));
  a->actor_update();
  const double H = a->actor_batch().entropy;
  const float g = static_cast<float>(std::exp(static_cast<double>(x0)) * (H + 3.0));
  const float want =
      std::clamp(rmsprop_first_step(x0, g), static_cast<float>(std::log(1e-6)), 0.0f);
  EXPECT_FLOAT_EQ(a->temperature_param(), want);
  EXPECT_NEAR(a->alpha(), std::exp(static_cast<double>(want)), 1e-9);
}

TEST(TemperatureStep, OwnOptimizerSectionIsUsed) {
  // SGD with lr 0.01 on the temperature: x1 = x0 - 0.01 (H - H_target), then the clip.
  auto a =
      make_agent(small_config("target_entropy = 10.0\n"
                              "[optimizer.temperature]\nplugin = \"sgd\"\nlearning_rate = 0.01\n"),
                 "Hopper-v5");
  a->collect();
  a->actor_update();
  const double H = a->actor_batch().entropy;
  const float g = static_cast<float>(H - 10.0);
  EXPECT_FLOAT_EQ(a->temperature_param(), std::clamp(1e-6f - 0.01f * g, 1e-6f, 1.0f));
}

}  // namespace
}  // namespace onsac::agents::test
