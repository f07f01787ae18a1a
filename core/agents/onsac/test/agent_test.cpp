// The agent as the training loop sees it: the iteration schedule (warm-up, when each phase runs,
// N_u, replay clearing, critic optimizer resets), the evaluation policy, metrics, determinism,
// checkpoints (bitwise continuation), the NaN guard and the factory's configuration handling.
#include "test_support.hpp"

#include <onsac/agents/common/serialize.hpp>
#include <onsac/config/diagnostics.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>

namespace onsac::agents::test {
namespace {

std::size_t column(const OnsacAgent& a, const std::string& name) {
  const auto n = a.metric_names();
  const auto it = std::find(n.begin(), n.end(), name);
  if (it == n.end()) throw std::out_of_range(name);
  return static_cast<std::size_t>(it - n.begin());
}

std::vector<double> run(OnsacAgent& a, int iterations) {
  std::vector<double> m(a.metric_names().size()), all;
  for (int i = 0; i < iterations; ++i) {
    a.iterate(m);
    // Wall-clock columns differ between runs by nature; everything else must not.
    for (const char* t : {"time_collect", "time_critic", "time_actor", "updates_per_s"})
      m[column(a, t)] = 0;
    all.insert(all.end(), m.begin(), m.end());
  }
  return all;
}

bool same_bits(const std::vector<double>& x, const std::vector<double>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
}
template <class T>
bool same_bits(std::span<const T> x, std::span<const T> y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0;
}

TEST(Agent, MetricNamesFollowTheIssue) {
  auto a = make_agent(small_config(), "Hopper-v5");
  const auto n = a->metric_names();
  for (const char* want : {"train_return", "train_length", "critic_loss_0", "critic_loss_1",
                           "critic_loss_2", "actor_loss", "alpha", "entropy", "actor_grad_norm",
                           "critic_grad_norm", "updates_per_s", "replay_size"})
    EXPECT_NE(std::find(n.begin(), n.end(), want), n.end()) << want;
  EXPECT_EQ(std::find(n.begin(), n.end(), "critic_loss_3"), n.end());
}

TEST(Agent, WarmupActionsAreTheUniformStreamAndNothingLearnsBeforeUpdateAfter) {
  auto a = make_agent(small_config("warmup_steps = 1000000\nupdate_after = 1000000\n"),
                      "InvertedPendulum-v5", 7);
  const std::vector<float> actor0(a->actor().params().begin(), a->actor().params().end());
  const std::vector<float> critic0(a->critics().params().begin(), a->critics().params().end());
  std::vector<double> m(a->metric_names().size());
  a->iterate(m);
  // The actions in B are the "onsac.warmup" stream's uniform draws in [-1, 1], in order.
  Rng r = Rng::derive(7, "onsac.warmup");
  const ReplayBuffer& rb = a->replay();
  ASSERT_EQ(rb.size(), a->env_steps());
  for (std::size_t i = 0; i < rb.size(); ++i)
    EXPECT_EQ(rb.action(rb.slot_of_age(i))[0], static_cast<float>(r.uniform(-1.0, 1.0)));
  EXPECT_TRUE(same_bits<float>(a->actor().params(), actor0));
  EXPECT_TRUE(same_bits<float>(a->critics().params(), critic0));
  EXPECT_TRUE(std::isnan(m[column(*a, "critic_loss_0")]));
  EXPECT_TRUE(std::isnan(m[column(*a, "actor_loss")]));
  EXPECT_EQ(m[column(*a, "critic_updates")], 0.0);
  EXPECT_EQ(m[column(*a, "train_episodes")], 2.0);
  EXPECT_EQ(m[column(*a, "replay_size")], static_cast<double>(rb.size()));
  EXPECT_DOUBLE_EQ(m[column(*a, "train_length")] * 2, static_cast<double>(a->env_steps()));
}

TEST(Agent, ActorCanSkipTheWarmupWait) {
  auto a = make_agent(small_config("warmup_steps = 1000000\nupdate_after = 1000000\n"
                                   "actor_waits_for_warmup = false\n"),
                      "Hopper-v5");
  const std::vector<float> actor0(a->actor().params().begin(), a->actor().params().end());
  const std::vector<float> critic0(a->critics().params().begin(), a->critics().params().end());
  std::vector<double> m(a->metric_names().size());
  a->iterate(m);
  EXPECT_FALSE(same_bits<float>(a->actor().params(), actor0));
  EXPECT_TRUE(same_bits<float>(a->critics().params(), critic0));
  EXPECT_TRUE(std::isfinite(m[column(*a, "actor_loss")]));
}

TEST(Agent, CriticOptimizerIsResetEveryPhase) {
  auto a = make_agent(small_config(), "Hopper-v5");
  std::vector<double> m(a->metric_names().size());
  for (int i = 0; i < 3; ++i) a->iterate(m);
  ASSERT_EQ(a->critic_updates_done(), 12u);  // 4 per iteration once past the warm-up
  EXPECT_EQ(a->optimizers().critic->step_count(), 4u);
  auto b = make_agent(small_config("reset_critic_optimizer = false\n"), "Hopper-v5");
  for (int i = 0; i < 3; ++i) b->iterate(m);
  EXPECT_EQ(b->optimizers().critic->step_count(), 12u);
  EXPECT_EQ(b->optimizers().actor->step_count(), 3u);
}

TEST(Agent, CriticUpdatesPerCollectedStep) {
  auto a = make_agent(small_config("critic_updates_per_step = 0.5\n"), "Hopper-v5");
  std::vector<double> m(a->metric_names().size());
  a->iterate(m);
  const double steps = static_cast<double>(a->env_steps());
  EXPECT_EQ(m[column(*a, "critic_updates")], std::round(0.5 * steps));
  EXPECT_EQ(a->critic_updates_for(101), 51);
}

TEST(Agent, OnPolicyCriticClearsTheReplayEveryIteration) {
  auto a = make_agent(small_config("clear_replay_each_iteration = true\n"), "Hopper-v5");
  std::vector<double> m(a->metric_names().size());
  a->iterate(m);
  const std::uint64_t first = a->env_steps();
  a->iterate(m);
  EXPECT_EQ(a->replay().size(), a->env_steps() - first);
  EXPECT_EQ(m[column(*a, "replay_size")], static_cast<double>(a->env_steps() - first));
}

TEST(Agent, EvaluationActionsAreRescaledToTheTaskBounds) {
  // InvertedPendulum's action box is [-3, 3]: the deterministic action is 3 tanh(mu(s)).
  auto a = make_agent(small_config(), "InvertedPendulum-v5");
  const RefMlp pi = ref_actor(*a);
  const std::vector<double> obs = {0.1, -0.2, 0.3, 0.05};
  double action = 0;
  Rng rng(1);
  a->policy().act(obs.data(), &action, true, rng);
  EXPECT_NEAR(action, 3.0 * std::tanh(pi.forward(obs)[0]), 1e-5);
  // Stochastic: 3 tanh(mu + sigma eps) with eps the caller's normal draw.
  Rng r1(5), r2(5);
  a->policy().act(obs.data(), &action, false, r1);
  const RefSample s = ref_sample(pi.forward(obs), {r2.normal()}, -10, 2);
  EXPECT_NEAR(action, 3.0 * s.action[0], 1e-5);

  auto b = make_agent(small_config("rescale_actions = false\n"), "InvertedPendulum-v5");
  b->policy().act(obs.data(), &action, true, rng);
  EXPECT_NEAR(action, std::tanh(ref_actor(*b).forward(obs)[0]), 1e-6);
}

TEST(Agent, SameSeedSameRunDifferentSeedDifferentRun) {
  auto a = make_agent(small_config(), "Hopper-v5", 3);
  auto b = make_agent(small_config(), "Hopper-v5", 3);
  auto c = make_agent(small_config(), "Hopper-v5", 4);
  const auto ma = run(*a, 4), mb = run(*b, 4), mc = run(*c, 4);
  EXPECT_TRUE(same_bits(ma, mb));
  EXPECT_TRUE(same_bits<float>(a->actor().params(), b->actor().params()));
  EXPECT_TRUE(same_bits<float>(a->critics().params(), b->critics().params()));
  EXPECT_FALSE(same_bits(ma, mc));
  EXPECT_FALSE(same_bits<float>(a->actor().params(), c->actor().params()));
}

// The critic step runs critic by critic on each thread (Critics::begin_members) whenever the
// targets allow it (self, or any target with target networks) and, on two threads, the minibatch
// is a whole number of column chunks (32 columns); otherwise all critics together. One thread
// against two, the same bits: self targets with the test's 8-column minibatch (two threads: all
// together), min targets (both: all together), target networks + mean, 40 columns (one and a
// quarter chunks), LayerNorm off, and on two threads critic by critic: 64 columns (3 critics x 2
// chunks shared 3 + 3: critic 1 split between the threads), 32 (critics 0, 1 | 2), 64 with target
// networks.
class ThreadCountTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ThreadCountTest, DoesNotChangeTheResult) {
  auto a = make_agent(small_config(GetParam()), "Hopper-v5", 3);
  auto b = make_agent(small_config("threads = 2\n" + GetParam()), "Hopper-v5", 3);
  EXPECT_TRUE(same_bits(run(*a, 3), run(*b, 3)));
  EXPECT_TRUE(same_bits<float>(a->critics().params(), b->critics().params()));
  EXPECT_TRUE(same_bits<float>(a->actor().params(), b->actor().params()));
}

const char* const kThreadCountNames[] = {
    "self",          "min",          "target_networks_mean", "batch_of_a_chunk_and_a_quarter",
    "no_layer_norm", "shared_split", "shared_whole_critics", "shared_target_networks"};

INSTANTIATE_TEST_SUITE_P(Agent, ThreadCountTest,
                         ::testing::Values("", "critic_target = \"min\"\n",
                                           "target_network = true\ncritic_target = \"mean\"\n",
                                           "batch_size = 40\n", "layer_norm = false\n",
                                           "batch_size = 64\n", "batch_size = 32\n",
                                           "batch_size = 64\ntarget_network = true\n"),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           return std::string(kThreadCountNames[i.index]);
                         });

void expect_same_checkpoints(const train::Checkpoint& x, const train::Checkpoint& y) {
  ASSERT_EQ(x.names(), y.names());
  for (const auto& n : x.names()) {
    const auto bx = x.get(n), by = y.get(n);
    EXPECT_TRUE(bx.size() == by.size() && std::memcmp(bx.data(), by.data(), bx.size()) == 0)
        << "section " << n;
  }
}

class CheckpointTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CheckpointTest, ResumedAgentContinuesBitwise) {
  const std::string cfg = small_config(GetParam());
  auto a = make_agent(cfg, "Hopper-v5", 21);
  run(*a, 3);
  train::Checkpoint saved;
  a->save(saved);
  // Through the file format too.
  const auto file = std::filesystem::temp_directory_path() /
                    ("onsac_agent_ckpt_" + std::to_string(getpid()) + ".bin");
  saved.write(file);
  const train::Checkpoint read = train::Checkpoint::read(file);
  std::filesystem::remove(file);

  auto b = make_agent(cfg, "Hopper-v5", 21);  // fresh: same seed, nothing run
  b->load(read);
  EXPECT_EQ(b->env_steps(), a->env_steps());
  EXPECT_EQ(b->progress_text(), a->progress_text());
  EXPECT_TRUE(same_bits(run(*a, 3), run(*b, 3)));
  train::Checkpoint ca, cb;
  a->save(ca);
  b->save(cb);
  expect_same_checkpoints(ca, cb);
}

INSTANTIATE_TEST_SUITE_P(Variants, CheckpointTest,
                         ::testing::Values("", "target_network = true\n",
                                           "independent_minibatches = true\n",
                                           "temperature = \"log\"\nalpha_init = 0.05\n"
                                           "replay_size = 50\n"),
                         [](const auto& i) { return "variant" + std::to_string(i.index); });

TEST(Checkpoint, MismatchedConfigurationIsRejected) {
  auto a = make_agent(small_config(), "Hopper-v5");
  train::Checkpoint c;
  a->save(c);
  auto b = make_agent(small_config("layer_norm = false\n"), "Hopper-v5");
  EXPECT_THROW(b->load(c), train::CheckpointError);
}

TEST(NanGuard, NamesTheCriticWhoseLossIsNan) {
  auto a = make_agent(small_config(), "Hopper-v5");
  std::vector<double> m(a->metric_names().size());
  a->collect();
  // Layer 0 of the fused ensemble: parameter 0 belongs to critic 0's first weight row.
  a->critics().params()[0] = std::numeric_limits<float>::quiet_NaN();
  try {
    a->critic_update();
    FAIL() << "no NumericalError";
  } catch (const train::NumericalError& e) {
    EXPECT_STREQ(e.what(), "critic 0 loss is nan");
  }
}

TEST(NanGuard, NamesANonFiniteActorParameter) {
  // With actor and critics waiting for an unreachable warm-up, a poisoned actor parameter never
  // reaches a loss or an action: the end-of-iteration parameter scan must catch it.
  auto a =
      make_agent(small_config("warmup_steps = 1000000\nupdate_after = 1000000\n"), "Hopper-v5");
  a->actor().params()[123] = std::numeric_limits<float>::infinity();
  std::vector<double> m(a->metric_names().size());
  try {
    a->iterate(m);
    FAIL() << "no NumericalError";
  } catch (const train::NumericalError& e) {
    EXPECT_STREQ(e.what(), "actor parameter 123 is inf");
  }
}

// ---- the factory ----

TEST(Factory, ResolvesDefaultsAndTheReferenceOptimizers) {
  train::AlgorithmContext ctx = context("[agent]\ncritics = 2\nthreads = 1\n", "Hopper-v5", 1);
  auto algo = make_onsac(ctx);
  const toml::table& r = ctx.resolved;
  EXPECT_EQ(r["agent"]["critics"].value<std::int64_t>(), 2);
  EXPECT_EQ(r["agent"]["gamma"].value<double>(), 0.995);
  EXPECT_EQ(r["agent"]["critic_updates"].value<std::int64_t>(), 5000);
  EXPECT_EQ(r["optimizer"]["actor"]["plugin"].value<std::string>(), "rmsprop");
  EXPECT_EQ(r["optimizer"]["actor"]["learning_rate"].value<double>(), 3e-4);
  EXPECT_EQ(r["optimizer"]["actor"]["decay"].value<double>(), 0.9);
  EXPECT_EQ(r["optimizer"]["actor"]["eps_in_sqrt"].value<bool>(), true);
  EXPECT_EQ(r["optimizer"]["critic"]["plugin"].value<std::string>(), "adam");
  EXPECT_EQ(r["optimizer"]["critic"]["learning_rate"].value<double>(), 3e-4);
  EXPECT_EQ(r["optimizer"]["temperature"]["plugin"].value<std::string>(), "rmsprop");
}

TEST(Factory, TemperatureTakesTheActorsSection) {
  train::AlgorithmContext ctx = context(
      "[agent]\nthreads = 1\n[optimizer.actor]\nplugin = \"adam\"\nlearning_rate = 1e-4\n"
      "b1 = 0.99\n",
      "Hopper-v5", 1);
  auto algo = make_onsac(ctx);
  EXPECT_EQ(ctx.resolved["optimizer"]["temperature"]["plugin"].value<std::string>(), "adam");
  EXPECT_EQ(ctx.resolved["optimizer"]["temperature"]["b1"].value<double>(), 0.99);
  EXPECT_EQ(ctx.resolved["optimizer"]["temperature"]["learning_rate"].value<double>(), 1e-4);
}

std::string config_error(const std::string& toml) {
  train::AlgorithmContext ctx = context(toml, "Hopper-v5", 1);
  try {
    make_onsac(ctx);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Factory, ReportsConfigurationErrorsWithTheirPlace) {
  const std::string typo = config_error("[agent]\ncritcs = 3\n");
  EXPECT_NE(typo.find("test.toml:2"), std::string::npos) << typo;
  EXPECT_NE(typo.find("critics"), std::string::npos) << typo;
  const std::string range = config_error("[agent]\ngamma = 1.5\n");
  EXPECT_NE(range.find("agent.gamma"), std::string::npos) << range;
  const std::string choice = config_error("[agent]\ncritic_target = \"max\"\n");
  EXPECT_NE(choice.find("critic_target"), std::string::npos) << choice;
  const std::string cross =
      config_error("[agent]\nindependent_minibatches = true\ncritic_target = \"min\"\n");
  EXPECT_NE(cross.find("one minibatch"), std::string::npos) << cross;
  const std::string role = config_error("[optimizer.value]\nplugin = \"adam\"\n");
  EXPECT_NE(role.find("no optimizer role 'value'"), std::string::npos) << role;
  const std::string plugin = config_error("[optimizer.critic]\nplugin = \"adamw\"\n");
  EXPECT_NE(plugin.find("optimizer.critic.plugin"), std::string::npos) << plugin;
  const std::string key = config_error("[optimizer.actor]\nplugin = \"rmsprop\"\nbeta = 0.9\n");
  EXPECT_NE(key.find("optimizer.actor.beta"), std::string::npos) << key;
}

}  // namespace
}  // namespace onsac::agents::test
