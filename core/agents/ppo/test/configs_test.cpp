// Every shipped PPO config (configs/ppo/, configs/ppo/no_reward_norm/) reads strictly, holds
// CleanRL's settings (reward normalisation off exactly in the no_reward_norm variants), and builds
// an agent with its optimizer on its task.
#include "ppo_test_support.hpp"

#include <onsac/env/env_config.hpp>
#include <onsac/train/trainer_config.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace onsac::agents::ppo_test {
namespace {
namespace fs = std::filesystem;

struct Root {
  std::string algorithm;
  train::TrainSection train;
  config::RawTable agent;
  std::map<std::string, config::PluginSection> optimizer;
  config::RawTable rest;
  template <class V>
  void visit(V& v) {
    v("algorithm", algorithm, "");
    v("train", train, "");
    v("agent", agent, "");
    v("optimizer", optimizer, "");
    v.rest(rest);
  }
};

TEST(PpoConfigs, EveryConfigReadsHasCleanRLSettingsAndBuildsAnAgent) {
  const char* src = std::getenv("ONSAC_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "ONSAC_SOURCE_DIR is not set";
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(src) / "configs" / "ppo"))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 13u);

  std::set<std::string> base, no_norm;
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const config::Document doc = config::Document::load(f);
    const Root root = config::read<Root>(doc);
    EXPECT_EQ(root.algorithm, "ppo");
    EXPECT_EQ(root.train.total_steps, 1'000'000u);
    const env::EnvConfig ec = env::read_env_config(doc);
    const std::string task(env::task_id(ec.task));
    const bool variant = f.parent_path().filename() == "no_reward_norm";
    (variant ? no_norm : base).insert(task);

    const PpoConfig cfg = config::bind<PpoConfig>(root.agent);
    PpoConfig expected;  // the defaults are CleanRL's
    expected.norm_reward = !variant;
    EXPECT_EQ(config::to_table(cfg), config::to_table(expected));

    ASSERT_EQ(root.optimizer.size(), 1u);
    const auto& opt = root.optimizer.at("agent");
    EXPECT_EQ(opt.plugin, "adam");

    train::AlgorithmContext ctx;
    ctx.agent = root.agent;
    ctx.optimizers = root.optimizer;
    ctx.plugins = const_cast<host::PluginRegistry*>(&registry());
    ctx.seed = 1;
    ctx.total_steps = root.train.total_steps;
    ctx.make_env = [task] { return make_env(task); };
    const auto agent = make_ppo(ctx);
    const auto* o = ctx.resolved["optimizer"]["agent"].as_table();
    ASSERT_NE(o, nullptr);
    EXPECT_EQ((*o)["learning_rate"].value<double>(), 3e-4);
    EXPECT_EQ((*o)["eps"].value<double>(), 1e-5);
    EXPECT_EQ((*o)["b1"].value<double>(), 0.9);
    EXPECT_EQ((*o)["b2"].value<double>(), 0.999);
    EXPECT_EQ(agent->env_steps(), 0u);
  }
  EXPECT_EQ(base,
            (std::set<std::string>{"InvertedPendulum-v5", "InvertedDoublePendulum-v5", "Hopper-v5",
                                   "Walker2d-v5", "HalfCheetah-v5", "Ant-v5", "Humanoid-v5"}));
  EXPECT_EQ(no_norm, (std::set<std::string>{"InvertedDoublePendulum-v5", "Hopper-v5", "Walker2d-v5",
                                            "HalfCheetah-v5", "Ant-v5", "Humanoid-v5"}));
}

}  // namespace
}  // namespace onsac::agents::ppo_test
