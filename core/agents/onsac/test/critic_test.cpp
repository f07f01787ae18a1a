// One critic step of the agent against an independent double-precision computation of the same
// step (spec §2): the minibatch, the next action a' ~ pi(.|s'), the TD target of every target
// mode, the loss of every critic and its gradient (by central finite differences of the
// independently computed loss). In the default mode each critic must bootstrap from itself.
#include "test_support.hpp"

#include <algorithm>

namespace onsac::agents::test {
namespace {

struct Case {
  std::string name;
  std::string extra;    // [agent] keys
  bool target = false;  // target networks (perturbed before the step so that they differ)
};

class CriticStepTest : public ::testing::TestWithParam<Case> {};

TEST_P(CriticStepTest, MatchesIndependentComputation) {
  const Case& tc = GetParam();
  // A fixed, non-negligible alpha so that the entropy term of the target is exercised.
  auto a = make_agent(small_config("temperature = \"fixed\"\nalpha_init = 0.3\n" + tc.extra),
                      "Hopper-v5");
  a->collect();
  a->collect();
  ASSERT_GT(a->replay().size(), 8u);
  const OnsacConfig& cfg = a->config();
  const int K = cfg.critics, B = cfg.batch_size;
  const int G = cfg.independent_minibatches ? K : 1;
  const auto O = static_cast<nn::Index>(a->env().observation_size());
  const auto A = static_cast<nn::Index>(a->env().action_size());

  if (tc.target) {
    Rng r(99);
    for (float& p : a->target_critics()->params()) p += static_cast<float>(0.05 * r.normal());
  }
  std::vector<RefMlp> q, qt;
  for (int k = 0; k < K; ++k) q.push_back(ref_critic(*a, a->critics(), k));
  if (tc.target)
    for (int k = 0; k < K; ++k) qt.push_back(ref_critic(*a, *a->target_critics(), k));
  std::vector<float> target_before;
  if (tc.target)
    target_before.assign(a->target_critics()->params().begin(),
                         a->target_critics()->params().end());
  const RefMlp pi = ref_actor(*a);
  const double alpha = a->alpha(), gamma = cfg.gamma;

  a->critic_update();
  const auto& cs = a->last_critic_step();
  const ReplayBuffer& rb = a->replay();

  // Per group: the minibatch columns, the independent a' and log pi(a'|s').
  std::vector<std::vector<std::vector<double>>> sa(static_cast<std::size_t>(G)),
      next_sa(static_cast<std::size_t>(G));
  std::vector<std::vector<double>> logp(static_cast<std::size_t>(G));
  for (int g = 0; g < G; ++g) {
    for (int j = 0; j < B; ++j) {
      const std::uint32_t slot = cs.slots[static_cast<std::size_t>(g * B + j)];
      const nn::Index col = 2 * B * g + j;
      std::vector<double> x(static_cast<std::size_t>(O + A)), xn(static_cast<std::size_t>(O + A));
      for (nn::Index i = 0; i < O; ++i) {
        ASSERT_EQ(cs.input(i, col), rb.obs(slot)[i]);
        ASSERT_EQ(cs.input(i, col + B), rb.next_obs(slot)[i]);
        x[static_cast<std::size_t>(i)] = rb.obs(slot)[i];
        xn[static_cast<std::size_t>(i)] = rb.next_obs(slot)[i];
      }
      for (nn::Index i = 0; i < A; ++i) {
        ASSERT_EQ(cs.input(O + i, col), rb.action(slot)[i]);
        x[static_cast<std::size_t>(O + i)] = rb.action(slot)[i];
      }
      std::vector<double> eps(static_cast<std::size_t>(A));
      for (nn::Index i = 0; i < A; ++i)
        eps[static_cast<std::size_t>(i)] = cs.next_eps(i, g * B + j);
      std::vector<double> sn(xn.begin(), xn.begin() + O);
      const RefSample next = ref_sample(pi.forward(sn), eps, cfg.log_std_min, cfg.log_std_max);
      for (nn::Index i = 0; i < A; ++i) {
        EXPECT_NEAR(cs.input(O + i, col + B), next.action[static_cast<std::size_t>(i)], 1e-5);
        xn[static_cast<std::size_t>(O + i)] = next.action[static_cast<std::size_t>(i)];
      }
      EXPECT_NEAR(cs.next_log_prob[static_cast<std::size_t>(g * B + j)], next.log_prob,
                  1e-4 * (1 + std::abs(next.log_prob)));
      sa[static_cast<std::size_t>(g)].push_back(x);
      next_sa[static_cast<std::size_t>(g)].push_back(xn);
      logp[static_cast<std::size_t>(g)].push_back(next.log_prob);
    }
  }

  // Targets: y_i = r + gamma m (next_i - alpha log pi).
  std::vector<std::vector<double>> y(static_cast<std::size_t>(K),
                                     std::vector<double>(static_cast<std::size_t>(B)));
  for (int j = 0; j < B; ++j) {
    std::vector<double> nv(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      const int g = G == 1 ? 0 : k;
      const RefMlp& net =
          tc.target ? qt[static_cast<std::size_t>(k)] : q[static_cast<std::size_t>(k)];
      nv[static_cast<std::size_t>(k)] =
          net.forward(next_sa[static_cast<std::size_t>(g)][static_cast<std::size_t>(j)])[0];
    }
    const double mn = *std::min_element(nv.begin(), nv.end());
    double mean = 0;
    for (double v : nv) mean += v;
    mean /= K;
    for (int k = 0; k < K; ++k) {
      const int g = G == 1 ? 0 : k;
      const std::uint32_t slot = cs.slots[static_cast<std::size_t>(g * B + j)];
      const double next = cfg.critic_target == "min"    ? mn
                          : cfg.critic_target == "mean" ? mean
                                                        : nv[static_cast<std::size_t>(k)];
      y[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] =
          rb.reward(slot) +
          gamma * rb.mask(slot) *
              (next - alpha * logp[static_cast<std::size_t>(g)][static_cast<std::size_t>(j)]);
      EXPECT_NEAR(
          cs.target(k, j), y[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)],
          2e-4 * (1 + std::abs(y[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)])))
          << "critic " << k << " sample " << j;
    }
  }
  if (cfg.critic_target == "self" && !tc.target) {
    // Distinct critics give distinct self-bootstrapped targets on a non-terminal sample.
    bool differ = false;
    for (int j = 0; j < B; ++j)
      differ |=
          std::abs(y[0][static_cast<std::size_t>(j)] - y[1][static_cast<std::size_t>(j)]) > 1e-6;
    EXPECT_TRUE(differ);
  }

  // Loss and gradient of every critic.
  const std::size_t P = static_cast<std::size_t>(nn::Mlp<float>::num_params(a->critics().spec()));
  std::vector<float> grad(P);
  for (int k = 0; k < K; ++k) {
    const int g = G == 1 ? 0 : k;
    const auto& yk = y[static_cast<std::size_t>(k)];
    auto loss = [&](const RefMlp& net) {
      double l = 0;
      for (int j = 0; j < B; ++j) {
        const double d =
            yk[static_cast<std::size_t>(j)] -
            net.forward(sa[static_cast<std::size_t>(g)][static_cast<std::size_t>(j)])[0];
        l += d * d;
      }
      return l / B;
    };
    RefMlp net = q[static_cast<std::size_t>(k)];
    const double l0 = loss(net);
    EXPECT_NEAR(cs.loss[static_cast<std::size_t>(k)], l0, 1e-4 * (1e-3 + l0)) << "critic " << k;
    a->critics().get_member_grads(k, grad);
    Rng pick(static_cast<std::uint64_t>(k) + 5);
    std::vector<std::size_t> idx = {0, P - 1, P - 2};  // first weight, output bias, last weight
    for (int n = 0; n < 30; ++n) idx.push_back(static_cast<std::size_t>(pick.below(P)));
    double scale = 0;
    std::vector<double> fd(idx.size());
    for (std::size_t n = 0; n < idx.size(); ++n) {
      const double h = 1e-5, p0 = net.p[idx[n]];
      net.p[idx[n]] = p0 + h;
      const double lp = loss(net);
      net.p[idx[n]] = p0 - h;
      const double lm = loss(net);
      net.p[idx[n]] = p0;
      fd[n] = (lp - lm) / (2 * h);
      scale = std::max(scale, std::abs(fd[n]));
    }
    for (std::size_t n = 0; n < idx.size(); ++n)
      EXPECT_NEAR(grad[idx[n]], fd[n], 2e-3 * (std::abs(fd[n]) + 0.01 * scale))
          << "critic " << k << " parameter " << idx[n];
  }

  if (tc.target) {
    // Polyak: T <- (1 - tau) T + tau theta_new.
    const auto T = a->target_critics()->params();
    const auto th = a->critics().params();
    const double tau = cfg.target_tau;
    for (std::size_t i = 0; i < T.size(); i += 7)
      EXPECT_NEAR(T[i], (1 - tau) * target_before[i] + tau * th[i], 1e-6 * (1 + std::abs(T[i])));
  }
}

// a' and log pi(a'|s') of every critic step are the bits of a fresh actor forward on the
// minibatch's s' (actor_->sample()), although the agent memoizes the actor's head per replay slot:
// within a phase (slots drawn again), after an actor step, after a change of the actor's
// parameters through actor(), after a collect() that overwrites slots, with shared and with
// independent minibatches, on 1 and 2 threads.
class NextActionMemoTest : public ::testing::TestWithParam<std::string> {};

TEST_P(NextActionMemoTest, SameBitsAsAFreshActorForward) {
  // A buffer of 3 short episodes' worth of slots and batch 16: slots repeat within a few updates;
  // a 20-slot replay buffer wraps around within every collect().
  auto a =
      make_agent(small_config("batch_size = 16\nreplay_size = 20\n" + GetParam()), "Hopper-v5");
  const auto& ca = *a;
  nn::TanhGaussianPolicy<float> fresh(ca.actor().spec());
  const auto O = static_cast<nn::Index>(a->env().observation_size());
  const auto A = static_cast<nn::Index>(a->env().action_size());
  const int B = ca.config().batch_size;
  const int G = ca.config().independent_minibatches ? ca.config().critics : 1;
  auto check_updates = [&](int n, const char* when) {
    fresh.set_params(ca.actor().params());
    for (int u = 0; u < n; ++u) {
      a->critic_update();
      const auto& cs = a->last_critic_step();
      for (int g = 0; g < G; ++g) {
        const auto next_obs = cs.input.block(0, 2 * B * g + B, O, B);
        fresh.sample(next_obs, cs.next_eps.middleCols(B * g, B), 1);
        for (int j = 0; j < B; ++j) {
          for (nn::Index i = 0; i < A; ++i)
            ASSERT_EQ(cs.input(O + i, 2 * B * g + B + j), fresh.actions()(i, j))
                << when << ", update " << u << ", group " << g << ", column " << j;
          ASSERT_EQ(cs.next_log_prob[static_cast<std::size_t>(g * B + j)], fresh.log_prob()(0, j))
              << when << ", update " << u << ", group " << g << ", column " << j;
        }
      }
    }
  };
  a->collect();
  a->collect();
  a->start_critic_phase();
  const std::uint64_t f0 = ca.next_head_forwards();
  check_updates(30, "first phase");
  // 30 updates of G x 16 draws from 20 slots: each slot went through the actor once.
  EXPECT_LE(ca.next_head_forwards() - f0, ca.replay().size());
  EXPECT_GT(ca.next_head_forwards() - f0, 0u);
  a->actor_update();
  check_updates(5, "after an actor step");
  a->actor().params()[3] += 0.25f;
  check_updates(5, "after a change through actor()");
  a->collect();
  check_updates(5, "after a collect()");
}

INSTANTIATE_TEST_SUITE_P(Minibatches, NextActionMemoTest,
                         ::testing::Values("", "independent_minibatches = true\n", "threads = 2\n"),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           return i.index == 0   ? "shared"
                                  : i.index == 1 ? "independent"
                                                 : "two_threads";
                         });

INSTANTIATE_TEST_SUITE_P(
    Modes, CriticStepTest,
    ::testing::Values(
        Case{"self", ""}, Case{"min", "critic_target = \"min\"\n"},
        Case{"mean", "critic_target = \"mean\"\n"},
        Case{"self_target_network", "target_network = true\ntarget_tau = 0.25\n", true},
        Case{"mean_target_network",
             "critic_target = \"mean\"\ntarget_network = true\ntarget_tau = 0.25\n", true},
        Case{"independent", "independent_minibatches = true\n"},
        Case{"independent_target_network",
             "independent_minibatches = true\ntarget_network = true\n", true},
        Case{"no_layer_norm", "layer_norm = false\n"}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace onsac::agents::test
