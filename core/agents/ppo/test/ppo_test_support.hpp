// Shared pieces of the PPO agent tests: MuJoCo environments (glue linked directly), the build
// tree's optimizer plugins, and agents built through make_ppo() from TOML text.
#pragma once

#include "mujoco_physics.hpp"

#include <onsac/agents/ppo/agent.hpp>
#include <onsac/agents/ppo/ppo.hpp>
#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/resources.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>

namespace onsac::agents::ppo_test {

// `task` with an optional time limit (0: the task's own).
inline std::unique_ptr<env::Env> make_env(const std::string& task, int max_episode_steps = 0) {
  env::TaskParams p = env::default_task_params(task);
  if (max_episode_steps > 0)
    std::visit([&](auto& q) { q.max_episode_steps = max_episode_steps; }, p);
  const std::string xml = env::model_path(p, ".").string();
  return std::make_unique<env::Env>(std::make_shared<mujoco::MujocoPhysics>(xml), env::make_task(p),
                                    0);
}

inline const host::PluginRegistry& registry() {
  static const host::PluginRegistry r(host::search_path());
  return r;
}

struct Sections {
  config::RawTable agent;
  std::map<std::string, config::PluginSection> optimizer;
  template <class V>
  void visit(V& v) {
    v("agent", agent, "");
    v("optimizer", optimizer, "");
  }
};

struct Made {
  std::unique_ptr<config::Document> doc;  // raw tables refer into it
  train::AlgorithmContext ctx;
  std::unique_ptr<PpoAgent> agent;
};

inline Made make_agent(const std::string& toml, const std::string& task, std::uint64_t seed,
                       std::uint64_t total_steps = 1'000'000, int max_episode_steps = 0) {
  Made m;
  m.doc = std::make_unique<config::Document>(config::Document::parse(toml, "test.toml"));
  Sections s = config::read<Sections>(*m.doc);
  m.ctx.agent = s.agent;
  m.ctx.optimizers = s.optimizer;
  m.ctx.plugins = const_cast<host::PluginRegistry*>(&registry());
  m.ctx.seed = seed;
  m.ctx.total_steps = total_steps;
  m.ctx.make_env = [task, max_episode_steps] { return make_env(task, max_episode_steps); };
  std::unique_ptr<train::Algorithm> a = make_ppo(m.ctx);
  auto* p = dynamic_cast<PpoAgent*>(a.get());
  if (!p) throw std::logic_error("make_ppo did not return a PpoAgent");
  a.release();
  m.agent.reset(p);
  return m;
}

// A small, quick configuration for unit tests.
inline std::string small_config(const std::string& extra = "", int num_steps = 64) {
  return "[agent]\n"
         "num_envs = 2\n"
         "num_steps = " +
         std::to_string(num_steps) +
         "\n"
         "update_epochs = 2\n"
         "num_minibatches = 4\n"
         "actor_hidden = [16, 16]\n"
         "critic_hidden = [16, 16]\n" +
         extra;
}

}  // namespace onsac::agents::ppo_test
