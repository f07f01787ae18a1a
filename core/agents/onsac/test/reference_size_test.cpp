// The critic and actor steps at the reference sizes (spec §2-§4: K = 5 critics and an actor of
// 2 x 256 tanh with LayerNorm, minibatch 256, 10 samples per state, gamma 0.995, Hopper's 11 + 3
// dims) on 1 and 2 threads, against the independent double-precision networks of
// test_support.hpp. At these sizes the agent takes paths that the small configurations of
// critic_test.cpp and actor_test.cpp do not reach: full 32-column chunks, the two threads'
// critic-by-critic shares of (critic, chunk) pairs, the 256-wide kernels' full tiles. The
// gradients are checked along random directions over every parameter (central differences of
// the independent loss), and the optimizer updates as exactly one step of their published rules
// from a fresh state: Adam on the critics, RMSProp (optax) on the actor and the temperature.
// The collection test checks what one iteration stores: s' is the step's own next observation
// (not the next episode's first after a time limit), m = 0 only at a termination, w = gamma^t.
#include "test_support.hpp"

#include <algorithm>
#include <cmath>

namespace onsac::agents::test {
namespace {

// The reference [agent] section (configs/onsac/hopper.toml) with a short warm-up, so that a test
// reaches the update after a few random episodes.
std::string reference_agent(int threads, const std::string& temperature) {
  return "[agent]\n" + temperature +
         "episodes_per_iteration = 5\nwarmup_steps = 20\nupdate_after = 20\n"
         "critics = 5\nreplay_size = 100000\ncritic_updates = 5000\nbatch_size = 256\n"
         "independent_minibatches = false\ncritic_target = \"self\"\ntarget_network = false\n"
         "reset_critic_optimizer = true\ngamma = 0.995\nactor_samples = 10\n"
         "discounted_actor = true\nterminal_mask = \"numerator\"\n"
         "actor_hidden = [256, 256]\ncritic_hidden = [256, 256]\nlayer_norm = true\n"
         "log_std_min = -10.0\nlog_std_max = 2.0\nthreads = " +
         std::to_string(threads) +
         "\n"
         "[optimizer.actor]\nplugin = \"rmsprop\"\nlearning_rate = 3e-4\ndecay = 0.9\n"
         "eps = 1e-8\neps_in_sqrt = true\n"
         "[optimizer.critic]\nplugin = \"adam\"\nlearning_rate = 3e-4\n"
         "[optimizer.temperature]\nplugin = \"rmsprop\"\nlearning_rate = 3e-4\ndecay = 0.9\n"
         "eps = 1e-8\neps_in_sqrt = true\n";
}

// Freshly initialised networks are nearly linear at their outputs (policy head gain 0.01):
// perturbed parameters move the policy's mean and log-std away from zero.
void perturb(std::span<float> p, double scale, std::uint64_t seed) {
  Rng r(seed);
  for (float& v : p) v += static_cast<float>(scale * r.normal());
}

// <grad, v> against the central difference of `loss` along v, for two random directions v
// covering every parameter and one covering only the last 512 (the output layer and the end of
// the last hidden layer's parameters, whose share of a full direction is small).
template <class Loss>
void expect_directional_derivatives(const RefMlp& net, std::span<const float> grad, Loss loss,
                                    std::uint64_t seed, const std::string& what) {
  const std::size_t P = net.p.size();
  ASSERT_EQ(grad.size(), P);
  for (int d = 0; d < 3; ++d) {
    Rng r(seed + static_cast<std::uint64_t>(d));
    std::vector<double> v(P, 0.0);
    double gv = 0;
    for (std::size_t i = d < 2 ? 0 : P - std::min<std::size_t>(P, 512); i < P; ++i) {
      v[i] = r.normal();
      gv += v[i] * grad[i];
    }
    const double h = 1e-5;
    RefMlp plus = net, minus = net;
    for (std::size_t i = 0; i < P; ++i) {
      plus.p[i] += h * v[i];
      minus.p[i] -= h * v[i];
    }
    const double fd = (loss(plus) - loss(minus)) / (2 * h);
    ASSERT_GT(std::abs(fd), 0.0) << what;
    EXPECT_NEAR(gv, fd, 2e-3 * std::abs(fd)) << what << ", direction " << d;
  }
}

class ReferenceSizeTest : public ::testing::TestWithParam<int> {};

TEST_P(ReferenceSizeTest, CriticStepMatchesIndependentComputation) {
  const double alpha = 0.3;  // fixed, so that the entropy term of the target counts
  auto a = make_agent(reference_agent(GetParam(), "temperature = \"fixed\"\nalpha_init = 0.3\n"),
                      "Hopper-v5", 4);
  for (int i = 0; i < 4; ++i) a->collect();
  ASSERT_GT(a->replay().size(), 256u);
  perturb(a->actor().params(), 0.05, 1);
  perturb(a->critics().params(), 0.02, 2);
  const int K = 5, B = 256;
  const auto O = static_cast<std::size_t>(a->env().observation_size());
  const auto A = static_cast<std::size_t>(a->env().action_size());
  ASSERT_EQ(a->config().critics, K);
  ASSERT_EQ(a->config().batch_size, B);
  std::vector<RefMlp> q;
  for (int k = 0; k < K; ++k) q.push_back(ref_critic(*a, a->critics(), k));
  const RefMlp pi = ref_actor(*a);
  const std::vector<float> before(a->critics().params().begin(), a->critics().params().end());

  a->start_critic_phase();
  a->critic_update();
  const auto& cs = a->last_critic_step();
  const ReplayBuffer& rb = a->replay();

  std::vector<std::vector<double>> sa(B);
  std::vector<std::vector<double>> y(K, std::vector<double>(B));
  bool differ = false;
  for (int j = 0; j < B; ++j) {
    const std::uint32_t slot = cs.slots[static_cast<std::size_t>(j)];
    std::vector<double> s(rb.obs(slot), rb.obs(slot) + O);
    const std::vector<double> sn(rb.next_obs(slot), rb.next_obs(slot) + O);
    sa[j] = s;
    sa[j].insert(sa[j].end(), rb.action(slot), rb.action(slot) + A);
    std::vector<double> eps(A);
    for (std::size_t d = 0; d < A; ++d)
      eps[d] = cs.next_eps(static_cast<nn::Index>(d), static_cast<nn::Index>(j));
    const RefSample next = ref_sample(pi.forward(sn), eps, -10.0, 2.0);
    std::vector<double> next_sa = sn;
    next_sa.insert(next_sa.end(), next.action.begin(), next.action.end());
    for (int k = 0; k < K; ++k) {
      // Each critic bootstraps from itself (spec §2, [ref]).
      y[k][j] = rb.reward(slot) +
                0.995 * rb.mask(slot) * (q[k].forward(next_sa)[0] - alpha * next.log_prob);
      EXPECT_NEAR(cs.target(k, j), y[k][j], 2e-4 * (1 + std::abs(y[k][j])))
          << "critic " << k << ", sample " << j;
    }
    differ |= std::abs(y[0][j] - y[1][j]) > 1e-6;
  }
  EXPECT_TRUE(differ) << "the critics' self-bootstrapped targets should differ";

  for (int k = 0; k < K; ++k) {
    auto loss = [&](const RefMlp& net) {
      double l = 0;
      for (int j = 0; j < B; ++j) {
        const double d = y[k][j] - net.forward(sa[j])[0];
        l += d * d;
      }
      return l / B;
    };
    const double l0 = loss(q[k]);
    EXPECT_NEAR(cs.loss[static_cast<std::size_t>(k)], l0, 1e-4 * (1e-3 + l0)) << "critic " << k;
    std::vector<float> g(q[k].p.size());
    a->critics().get_member_grads(k, g);
    expect_directional_derivatives(q[k], g, loss, 100 + 10 * static_cast<std::uint64_t>(k),
                                   "critic " + std::to_string(k));
  }

  // One Adam step from a reset state (t = 1, bias-corrected): p - lr g / (|g| + eps).
  const auto after = a->critics().params();
  const auto grads = a->critics().grads();
  ASSERT_EQ(after.size(), before.size());
  double worst = 0;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const double g = grads[i];
    const double want = before[i] - 3e-4 * g / (std::abs(g) + 1e-8);
    worst = std::max(worst, std::abs(want - after[i]));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST_P(ReferenceSizeTest, ActorAndTemperatureStepsMatchIndependentComputation) {
  auto a = make_agent(reference_agent(GetParam(), "temperature = \"abs\"\nalpha_init = 0.05\n"),
                      "Hopper-v5", 5);
  a->collect();
  perturb(a->actor().params(), 0.05, 3);
  perturb(a->critics().params(), 0.05, 4);
  const auto& ab = a->actor_batch();
  const std::size_t S = ab.size;
  ASSERT_GT(S, 40u);
  const auto A = static_cast<std::size_t>(a->env().action_size());
  const int K = 5;
  ASSERT_EQ(a->config().actor_samples, 10);
  std::vector<RefMlp> q;
  for (int k = 0; k < K; ++k) q.push_back(ref_critic(*a, a->critics(), k));
  const RefMlp pi = ref_actor(*a);
  const std::vector<float> critics(a->critics().params().begin(), a->critics().params().end());
  const std::vector<float> theta(a->actor().params().begin(), a->actor().params().end());
  const double alpha = a->alpha();
  const float x0 = a->temperature_param();
  ASSERT_FLOAT_EQ(x0, 0.05f);

  a->actor_update();

  // L = sum_j w m (alpha log pi - mean_k Q_k) / sum_j w over R samples per state (spec §2, the
  // reference's terminal masking); H = -sum_j w m log pi / sum_j w.
  const IndependentActorLoss ind = independent_actor_loss(*a, pi, q, alpha);
  const double H = ind.entropy;
  for (std::size_t s = 0; s < S; ++s) EXPECT_NEAR(ab.coef[s], ind.coef[s], 1e-12) << s;
  EXPECT_NEAR(ab.loss, ind.loss, 1e-4 * (1e-3 + std::abs(ind.loss)));
  EXPECT_NEAR(ab.entropy, H, 1e-4 * (1e-3 + std::abs(H)));

  std::vector<float> g(a->actor().grads().begin(), a->actor().grads().end());
  expect_directional_derivatives(
      pi, g, [&](const RefMlp& p) { return independent_actor_loss(*a, p, q, alpha).loss; }, 700,
      "actor");

  // One RMSProp step (optax: decay 0.9, eps inside the root) from a zero accumulator.
  const auto after = a->actor().params();
  double worst = 0;
  for (std::size_t i = 0; i < theta.size(); ++i) {
    const double gi = g[i];
    const double want = theta[i] - 3e-4 * gi / std::sqrt(0.1 * gi * gi + 1e-8);
    worst = std::max(worst, std::abs(want - after[i]));
  }
  EXPECT_LT(worst, 1e-6);
  // The critics are inputs of the actor loss, not its parameters.
  EXPECT_TRUE(std::equal(critics.begin(), critics.end(), a->critics().params().begin()));
  // alpha = |x|: dL_alpha/dx = sign(x) (H - H_target), H_target = -dim(A), one RMSProp step from
  // the pre-update samples' entropy, then the clip to [1e-6, 1]. (A first RMSProp step is
  // -lr g / sqrt(0.1 g^2 + eps): this checks its direction and size; the entropy it used is
  // checked above, and actor_test.cpp's TemperatureStep tests the step's formula.)
  const double gt = H + static_cast<double>(A);
  const double x1 = std::clamp(x0 - 3e-4 * gt / std::sqrt(0.1 * gt * gt + 1e-8), 1e-6, 1.0);
  EXPECT_NEAR(a->temperature_param(), x1, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Threads, ReferenceSizeTest, ::testing::Values(1, 2),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::to_string(i.param) + "_threads";
                         });

// One iteration's collection with a time limit of 25 steps, so that random Hopper episodes end
// both ways: by termination (m = 0) and by truncation (m = 1, bootstrapped).
TEST(Collection, StoresEachStepsOwnNextObservationAndMasksOnlyTerminations) {
  constexpr int kLimit = 25;
  train::AlgorithmContext ctx = context(reference_agent(1, ""), "Hopper-v5", 6);
  env::TaskParams params = env::default_task_params("Hopper-v5");
  std::get<env::HopperParams>(params).max_episode_steps = kLimit;
  ctx.make_env = [params] { return make_env(params); };
  std::unique_ptr<train::Algorithm> alg = make_onsac(ctx);
  auto* a = dynamic_cast<OnsacAgent*>(alg.get());
  ASSERT_NE(a, nullptr);
  a->collect();
  const auto& ab = a->actor_batch();
  const ReplayBuffer& rb = a->replay();
  const auto O = static_cast<std::size_t>(a->env().observation_size());
  ASSERT_EQ(rb.size(), ab.size);  // the first collect fills slots 0, 1, ... in order
  int t = 0, episodes = 0, terminated = 0, truncated = 0;
  for (std::size_t n = 0; n < ab.size; ++n) {
    EXPECT_FLOAT_EQ(ab.weight[n], static_cast<float>(std::pow(0.995, t))) << n;
    EXPECT_EQ(ab.mask[n], rb.mask(n)) << n;
    for (std::size_t i = 0; i < O; ++i)
      ASSERT_EQ(ab.obs(static_cast<nn::Index>(i), static_cast<nn::Index>(n)), rb.obs(n)[i]) << n;
    const float* next = rb.next_obs(n);
    // Hopper's observation starts with the torso height and angle (x excluded).
    const bool upright = next[0] > 0.7f && std::abs(next[1]) < 0.2f;
    const bool ends = rb.mask(n) == 0.0f || t + 1 == kLimit;
    if (rb.mask(n) == 0.0f) {
      ++terminated;
      // Unhealthy: fallen, tilted, or (not visible in the clipped velocities) a state out of range.
      bool saturated = false;
      for (std::size_t i = 5; i < O; ++i) saturated |= std::abs(next[i]) == 10.0f;
      EXPECT_TRUE(!upright || saturated) << "a termination at step " << n << " while healthy";
    } else if (ends) {
      ++truncated;
      EXPECT_TRUE(upright) << n;
    }
    if (n + 1 < ab.size) {
      bool same = true;
      for (std::size_t i = 0; i < O; ++i) same &= next[i] == rb.obs(n + 1)[i];
      // Inside an episode s' is the next state; after its end, the next episode starts elsewhere.
      EXPECT_EQ(same, !ends) << "step " << n << (ends ? " (the last of its episode)" : "");
    }
    ++t;
    if (ends) {
      t = 0;
      ++episodes;
    }
  }
  EXPECT_EQ(t, 0) << "the iteration ends with a complete episode";
  EXPECT_EQ(episodes, 5);
  EXPECT_GT(terminated, 0);
  EXPECT_GT(truncated, 0);
}

}  // namespace
}  // namespace onsac::agents::test
