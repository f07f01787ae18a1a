// The PPO agent on real tasks: the factory and its resolved config, the wiring of the rollout
// (truncation bootstrap from the final observation, termination without, unclipped stored
// actions), learning-rate annealing, the frozen-statistics policy, and bitwise checkpoint/resume
// with environments stopped mid-episode.
#include "ppo_test_support.hpp"

#include <onsac/config/diagnostics.hpp>
#include <onsac/train/checkpoint.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace onsac::agents::ppo_test {
namespace {

std::string table_text(const toml::table& t) {
  std::ostringstream os;
  os << t;
  return os.str();
}

TEST(PpoFactory, ResolvedConfigHoldsCleanRLDefaultsAndTheAdamSection) {
  Made m = make_agent("", "InvertedPendulum-v5", 1);
  const toml::table& r = m.ctx.resolved;
  const auto* agent = r["agent"].as_table();
  ASSERT_NE(agent, nullptr);
  EXPECT_EQ((*agent)["num_steps"].value<std::int64_t>(), 2048);
  EXPECT_EQ((*agent)["num_minibatches"].value<std::int64_t>(), 32);
  EXPECT_EQ((*agent)["update_epochs"].value<std::int64_t>(), 10);
  EXPECT_EQ((*agent)["gae_lambda"].value<double>(), 0.95);
  EXPECT_EQ((*agent)["max_grad_norm"].value<double>(), 0.5);
  const auto* opt = r["optimizer"]["agent"].as_table();
  ASSERT_NE(opt, nullptr) << table_text(r);
  EXPECT_EQ((*opt)["plugin"].value<std::string>(), "adam") << table_text(*opt);
  EXPECT_EQ((*opt)["eps"].value<double>(), 1e-5) << table_text(*opt);
  EXPECT_EQ((*opt)["learning_rate"].value<double>(), 3e-4);
  // 4 -> 64 -> 64 -> 1 mean, 1 log-std, 4 -> 64 -> 64 -> 1 value.
  const std::size_t mlp = 4 * 64 + 64 + 64 * 64 + 64 + 64 * 1 + 1;
  EXPECT_EQ(m.agent->model().params().size(), mlp + 1 + mlp);
}

TEST(PpoFactory, RejectsUnknownRolesAndANonDividingMinibatchCount) {
  EXPECT_THROW(make_agent("[optimizer.actor]\nplugin = \"adam\"\n", "InvertedPendulum-v5", 1),
               config::ConfigError);
  try {
    make_agent("[agent]\nnum_steps = 100\nnum_minibatches = 32\n", "InvertedPendulum-v5", 1);
    ADD_FAILURE() << "expected a configuration error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("num_minibatches"), std::string::npos) << e.what();
  }
}

TEST(PpoRollout, TruncationBootstrapsFromTheFinalObservationTerminationDoesNot) {
  // HalfCheetah never terminates; a 50-step time limit truncates every env at t = 49, 99.
  Made m = make_agent(small_config("", 128), "HalfCheetah-v5", 3, 1'000'000, 50);
  PpoAgent& a = *m.agent;
  a.collect_rollout();
  const auto& ro = a.rollout();
  const std::size_t E = 2, T = 128;
  int truncations = 0;
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t e = 0; e < E; ++e) {
      const std::size_t i = t * E + e;
      const bool end = (t + 1) % 50 == 0;
      ASSERT_EQ(ro.ended[i] != 0, end) << "t " << t;
      EXPECT_EQ(ro.terminated[i], 0);
      if (end) {
        ++truncations;
        const auto col = static_cast<nn::Index>(i);
        const float v_final = a.model().value(ro.final_obs.middleCols(col, 1))(0, 0);
        EXPECT_EQ(ro.next_values[i], v_final);
        // The final observation is not the reset observation the next step starts from.
        EXPECT_GT((ro.final_obs.col(col) - ro.obs.col(col + 2)).cwiseAbs().maxCoeff(), 1e-3f);
        EXPECT_NE(ro.next_values[i], ro.values[i + E]);
      } else if (t + 1 < T) {
        EXPECT_EQ(ro.next_values[i], ro.values[i + E]);
      }
    }
  EXPECT_EQ(truncations, 4);

  // The stored actions are the unclipped samples (std 1 around ~0 exceeds the bounds of +-1).
  EXPECT_GT(ro.actions.cwiseAbs().maxCoeff(), 1.0f);
  for (std::size_t i = 0; i < ro.advantages.size(); ++i)
    EXPECT_NEAR(ro.returns[i], ro.advantages[i] + ro.values[i],
                1e-6 * std::max(1.0f, std::abs(ro.values[i])));

  // CleanRL's treatment: the truncation is a termination.
  Made c = make_agent(small_config("bootstrap_truncation = false\n", 128), "HalfCheetah-v5", 3,
                      1'000'000, 50);
  c.agent->collect_rollout();
  for (std::size_t i = 0; i < T * E; ++i)
    EXPECT_EQ(c.agent->rollout().terminated[i], c.agent->rollout().ended[i]);
}

TEST(PpoRollout, TerminationsCarryNoBootstrap) {
  Made m = make_agent(small_config(), "Hopper-v5", 4);  // a random Hopper falls within 64 steps
  m.agent->collect_rollout();
  const auto& ro = m.agent->rollout();
  int terminations = 0;
  for (std::size_t i = 0; i < ro.ended.size(); ++i)
    if (ro.terminated[i]) {
      ++terminations;
      EXPECT_TRUE(ro.ended[i]);
      EXPECT_EQ(ro.next_values[i], 0.0f);
      // Its advantage is the one-step TD error r - V.
      EXPECT_FLOAT_EQ(ro.advantages[i], ro.rewards[i] - ro.values[i]);
    }
  EXPECT_GT(terminations, 0);
}

TEST(PpoAgent, LearningRateAnnealsLinearlyToZeroOverTheRun) {
  // batch 128, total 1000 steps: K = ceil(1000 / 128) = 8 iterations.
  Made m = make_agent(small_config(), "InvertedPendulum-v5", 5, 1000);
  std::vector<double> row(m.agent->metric_names().size());
  const auto names = m.agent->metric_names();
  const auto col = static_cast<std::size_t>(std::find(names.begin(), names.end(), "learning_rate") -
                                            names.begin());
  ASSERT_LT(col, names.size());
  for (int k = 0; k < 8; ++k) {
    m.agent->iterate(row);
    EXPECT_DOUBLE_EQ(row[col], 3e-4 * (1.0 - k / 8.0)) << k;
  }
  EXPECT_EQ(m.agent->env_steps(), 8u * 128u);

  Made fixed = make_agent(small_config("anneal_lr = false\n"), "InvertedPendulum-v5", 5, 1000);
  fixed.agent->iterate(row);
  fixed.agent->iterate(row);
  EXPECT_DOUBLE_EQ(row[col], 3e-4);
}

TEST(PpoAgent, MetricsAreFiniteAndTheUpdateCountIsEpochsTimesMinibatches) {
  Made m = make_agent(small_config(), "Hopper-v5", 6);
  const auto names = m.agent->metric_names();
  std::vector<double> row(names.size());
  m.agent->iterate(row);
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_TRUE(std::isfinite(row[k])) << names[k];
  const auto at = [&](const char* n) {
    return row[static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin())];
  };
  EXPECT_EQ(at("updates"), 2.0 * 4.0);
  EXPECT_GT(at("train_episodes"), 0.0);
  EXPECT_GE(at("clipfrac"), 0.0);
  EXPECT_LE(at("clipfrac"), 1.0);
  // Entropy of N(., I) in 3 dimensions at the initial log-std 0 (then moved slightly).
  EXPECT_NEAR(at("entropy"), 1.5 * (1 + std::log(2 * M_PI)), 0.05);
}

// One update (1 epoch, 1 minibatch, plain SGD) from the same seed with and without global-norm
// clipping: torch's clip_grad_norm_ rule, g <- g * max_norm / (||g|| + 1e-6) when that factor is
// below 1, seen through the parameter step lr * g.
std::vector<double> one_sgd_step(const std::string& clip) {
  const std::string cfg =
      "[agent]\nnum_envs = 1\nnum_steps = 64\nupdate_epochs = 1\nnum_minibatches = 1\n"
      "actor_hidden = [16, 16]\ncritic_hidden = [16, 16]\nanneal_lr = false\n" +
      clip + "[optimizer.agent]\nplugin = \"sgd\"\nlearning_rate = 0.01\n";
  Made m = make_agent(cfg, "Hopper-v5", 3);
  const auto p = m.agent->model().params();
  const std::vector<float> before(p.begin(), p.end());
  m.agent->collect_rollout();
  m.agent->update_from_rollout();
  std::vector<double> step(before.size());
  for (std::size_t i = 0; i < step.size(); ++i)
    step[i] = static_cast<double>(p[i]) - static_cast<double>(before[i]);
  return step;
}

double norm_of(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x * x;
  return std::sqrt(s);
}

TEST(PpoAgent, GlobalGradientNormClippingFollowsTorchsRule) {
  const auto free = one_sgd_step("clip_grad_norm = false\n");
  const double g = norm_of(free) / 0.01;  // ||g|| of the minibatch
  ASSERT_GT(g, 0.0);
  // A bound above ||g||: no scaling at all, the same bits.
  EXPECT_EQ(one_sgd_step("clip_grad_norm = true\nmax_grad_norm = " + std::to_string(2 * g) + "\n"),
            free);
  // A bound of half of ||g||: the step is scaled by max_norm / (||g|| + 1e-6), direction kept.
  const double bound = 0.5 * g;
  const auto clipped =
      one_sgd_step("clip_grad_norm = true\nmax_grad_norm = " + std::to_string(bound) + "\n");
  const double want = 0.01 * std::stod(std::to_string(bound)) * g / (g + 1e-6);
  EXPECT_NEAR(norm_of(clipped), want, 2e-3 * want);
  double dot = 0;
  for (std::size_t i = 0; i < free.size(); ++i) dot += free[i] * clipped[i];
  EXPECT_NEAR(dot / (norm_of(free) * norm_of(clipped)), 1.0, 1e-5);
}

TEST(PpoPolicy, ActsWithTheFrozenStatisticsAndClipsToTheBounds) {
  Made m = make_agent(small_config(), "Hopper-v5", 7);
  PpoAgent& a = *m.agent;
  std::vector<double> row(a.metric_names().size());
  a.iterate(row);
  const auto& st = a.obs_normalizer().stats();
  const std::vector<double> mean(st.mean().begin(), st.mean().end()),
      var(st.var().begin(), st.var().end());
  const double count = st.count();

  std::vector<double> obs(11);
  for (std::size_t k = 0; k < 11; ++k) obs[k] = 0.1 * static_cast<double>(k) - 0.4;
  std::vector<float> x(11);
  for (std::size_t k = 0; k < 11; ++k)
    x[k] =
        static_cast<float>(std::clamp((obs[k] - mean[k]) / std::sqrt(var[k] + 1e-8), -10.0, 10.0));
  const Eigen::Map<const nn::Matrix<float>> X(x.data(), 11, 1);
  const nn::Matrix<float> mu = a.model().mean(X);
  std::vector<float> log_std(a.model().log_std().begin(), a.model().log_std().end());

  std::vector<double> act(3);
  Rng rng(1), copy(1);
  a.policy().act(obs.data(), act.data(), true, rng);
  for (std::size_t d = 0; d < 3; ++d)
    EXPECT_EQ(act[d], std::clamp(static_cast<double>(mu(static_cast<nn::Index>(d), 0)), -1.0, 1.0));
  EXPECT_TRUE(rng == copy) << "a deterministic action draws nothing";
  bool clipped = false;
  for (int rep = 0; rep < 20; ++rep) {
    a.policy().act(obs.data(), act.data(), false, rng);
    for (std::size_t d = 0; d < 3; ++d) {
      const double expected = mu(static_cast<nn::Index>(d), 0) +
                              std::exp(static_cast<double>(log_std[d])) * copy.normal();
      EXPECT_EQ(act[d], std::clamp(expected, -1.0, 1.0));
      clipped = clipped || std::abs(expected) > 1.0;
    }
  }
  EXPECT_TRUE(clipped);
  EXPECT_EQ(st.count(), count) << "evaluation must not update the statistics";
  for (std::size_t k = 0; k < 11; ++k) EXPECT_EQ(st.mean()[k], mean[k]);
}

void expect_same(const train::Checkpoint& x, const train::Checkpoint& y) {
  ASSERT_EQ(x.names(), y.names());
  for (const auto& n : x.names()) {
    const auto a = x.get(n), b = y.get(n);
    ASSERT_EQ(a.size(), b.size()) << n;
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "section " << n << " differs";
  }
}

std::vector<double> without_time(std::vector<double> row, const std::vector<std::string>& names) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == "updates_per_s") row[k] = 0;
  return row;
}

TEST(PpoCheckpoint, ResumingMidEpisodeContinuesBitIdentically) {
  const std::string cfg = small_config("", 48);
  Made a = make_agent(cfg, "Hopper-v5", 8, 100'000);
  const auto names = a.agent->metric_names();
  std::vector<double> row(names.size());
  for (int k = 0; k < 3; ++k) a.agent->iterate(row);
  train::Checkpoint saved;
  a.agent->save(saved);
  // Mid-episode: at least one env has taken steps in its current episode.
  EXPECT_GT(saved.get("ppo/env/0/actions").size() + saved.get("ppo/env/1/actions").size(), 0u);

  // Through the file format, into an agent built with another seed.
  const auto file = std::filesystem::temp_directory_path() /
                    ("onsac_ppo_ckpt_" +
                     std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".bin");
  saved.write(file);
  Made b = make_agent(cfg, "Hopper-v5", 99, 100'000);
  b.agent->load(train::Checkpoint::read(file));
  std::filesystem::remove(file);
  train::Checkpoint reloaded;
  b.agent->save(reloaded);
  expect_same(saved, reloaded);

  std::vector<double> ra(names.size()), rb(names.size());
  for (int k = 0; k < 3; ++k) {
    a.agent->iterate(ra);
    b.agent->iterate(rb);
    const auto xa = without_time(ra, names), xb = without_time(rb, names);
    for (std::size_t j = 0; j < names.size(); ++j)
      EXPECT_TRUE(std::memcmp(&xa[j], &xb[j], sizeof(double)) == 0) << names[j] << " at " << k;
  }
  train::Checkpoint ca, cb;
  a.agent->save(ca);
  b.agent->save(cb);
  expect_same(ca, cb);

  // A checkpoint whose episode does not replay to its observation is refused.
  train::Checkpoint bad = saved;
  std::vector<double> obs(11);
  bad.get_array<double>("ppo/env/0/raw_obs", obs);
  obs[3] += 1e-9;
  bad.put_array<double>("ppo/env/0/raw_obs", obs);
  Made c = make_agent(cfg, "Hopper-v5", 8, 100'000);
  EXPECT_THROW(c.agent->load(bad), train::CheckpointError);
}

TEST(PpoCheckpoint, SameSeedSameRunOtherSeedOtherRun) {
  Made a = make_agent(small_config(), "InvertedPendulum-v5", 10);
  Made b = make_agent(small_config(), "InvertedPendulum-v5", 10);
  Made c = make_agent(small_config(), "InvertedPendulum-v5", 11);
  std::vector<double> r(a.agent->metric_names().size());
  for (int k = 0; k < 2; ++k) {
    a.agent->iterate(r);
    b.agent->iterate(r);
    c.agent->iterate(r);
  }
  train::Checkpoint ca, cb, cc;
  a.agent->save(ca);
  b.agent->save(cb);
  c.agent->save(cc);
  expect_same(ca, cb);
  const auto pa = ca.get("ppo/params"), pc = cc.get("ppo/params");
  EXPECT_FALSE(std::equal(pa.begin(), pa.end(), pc.begin()));
}

}  // namespace
}  // namespace onsac::agents::ppo_test
