// Every shipped ON-SAC config (configs/onsac/, configs/ablations/) reads strictly, and the base
// configs build an agent: [env] (task id and training parameters), [train], [agent] and the
// optimizer sections against the plugins. The paper's settings are checked where the spec fixes
// them (§4, §5, §7).
#include "test_support.hpp"

#include <onsac/env/env_config.hpp>
#include <onsac/train/plugins.hpp>
#include <onsac/train/trainer_config.hpp>

#include <cstdlib>
#include <filesystem>
#include <set>

namespace onsac::agents::test {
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

std::vector<fs::path> configs(const std::string& sub) {
  const char* src = std::getenv("ONSAC_SOURCE_DIR");
  if (src == nullptr) return {};
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(src) / "configs" / sub))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

double healthy_reward(const env::TaskParams& p) {
  return std::visit(
      [](const auto& t) {
        if constexpr (requires { t.healthy_reward; }) {
          return t.healthy_reward;
        } else {
          return -1.0;
        }
      },
      p);
}

TEST(Configs, EveryOnsacConfigReadsAndBuildsAnAgent) {
  auto files = configs("onsac");
  const auto ablations = configs("ablations");
  ASSERT_EQ(files.size(), 7u) << "is ONSAC_SOURCE_DIR set?";
  ASSERT_EQ(ablations.size(), 35u);
  files.insert(files.end(), ablations.begin(), ablations.end());
  const std::map<std::string, std::uint64_t> budget = {
      {"InvertedPendulum-v5", 100'000}, {"InvertedDoublePendulum-v5", 200'000},
      {"Hopper-v5", 1'000'000},         {"Walker2d-v5", 1'000'000},
      {"HalfCheetah-v5", 1'000'000},    {"Ant-v5", 1'000'000},
      {"Humanoid-v5", 5'000'000}};
  const std::set<std::string> halved = {"Hopper-v5", "Walker2d-v5", "Ant-v5", "Humanoid-v5"};
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const config::Document doc = config::Document::load(f);
    const Root root = config::read<Root>(doc);
    EXPECT_EQ(root.algorithm, "onsac");
    const env::EnvConfig ec = env::read_env_config(doc);
    const std::string task(env::task_id(ec.task));
    EXPECT_EQ(root.train.total_steps, budget.at(task));
    EXPECT_EQ(root.train.eval_interval, 10'000u);
    EXPECT_EQ(root.train.eval_episodes, 10);
    EXPECT_EQ(healthy_reward(ec.task) == 0.5, halved.count(task) == 1) << task;

    train::AlgorithmContext ctx;
    ctx.agent = root.agent;
    ctx.optimizers = root.optimizer;
    ctx.plugins = const_cast<host::PluginRegistry*>(&registry());
    ctx.make_env = [&] {
      return std::make_unique<env::Env>(std::make_shared<mujoco::MujocoPhysics>(ec.model.string()),
                                        env::make_task(ec.task), 0);
    };
    const OnsacConfig cfg = config::bind<OnsacConfig>(root.agent);
    const bool ablation = f.parent_path().parent_path().filename() == "ablations";
    const std::string which = ablation ? f.parent_path().filename().string() : "";
    EXPECT_EQ(cfg.gamma, which == "gamma_0.99" ? 0.99 : 0.995);
    EXPECT_EQ(cfg.discounted_actor, which != "undiscounted_pg");
    EXPECT_EQ(cfg.clear_replay_each_iteration, which == "on_policy_critic");
    EXPECT_EQ(cfg.critic_updates, 5000);
    EXPECT_EQ(cfg.critics, 5);
    if (!ablation) {
      auto algo = make_onsac(ctx);  // the whole factory path (agent construction is not free)
    } else {
      // The ablations differ from their base file in [agent] values or optimizer sections only:
      // resolve those as the factory does.
      toml::table opts;
      for (const auto& [role, section] : root.optimizer) {
        toml::table t;
        train::make_optimizer(registry(), section, 1, &t);
        opts.insert_or_assign(role, std::move(t));
      }
      ctx.resolved.insert_or_assign("optimizer", std::move(opts));
    }
    const auto& actor = *ctx.resolved["optimizer"]["actor"].as_table();
    if (which.starts_with("actor_adam")) {
      EXPECT_EQ(actor["plugin"].value<std::string>(), "adam");
      EXPECT_EQ(actor["b1"].value<double>(), which == "actor_adam_b1_0.99" ? 0.99 : 0.9);
    } else {
      EXPECT_EQ(actor["plugin"].value<std::string>(), "rmsprop");
      EXPECT_EQ(actor["eps_in_sqrt"].value<bool>(), true);
    }
    EXPECT_EQ(actor["learning_rate"].value<double>(), 3e-4);
  }
}

}  // namespace
}  // namespace onsac::agents::test
