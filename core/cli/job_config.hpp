// The top-level layout of a config file, shared by the subcommands that read one (train, rollout,
// bench, robustness, sweep).
// Each section is bound by the component that owns it; here it is only routed:
//
//   algorithm = "onsac"          -> cli/algorithms.cpp picks the factory
//   [run]                        -> config::RunSection (seed, name, out)
//   [plugins]                    -> config::PluginsSection (extra plugin directories)
//   [env]                        -> env::read_env_config (plugin, task, [env.task], [env.engine])
//   [train]                      -> train::TrainSection (budget, evaluation, checkpoints)
//   [agent]                      -> the algorithm's own struct (e.g. agents/onsac)
//   [optimizer.<role>]           -> optimizer plugins, resolved against their parameter lists
#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/config/run_config.hpp>

#include <map>
#include <string>

namespace onsac::cli {

struct JobConfig {
  config::Located<std::string> algorithm{"onsac", {}, "algorithm"};
  config::RunSection run;
  config::PluginsSection plugins;
  config::RawTable env;
  config::RawTable train;
  config::RawTable agent;
  std::map<std::string, config::PluginSection> optimizer;

  template <class V>
  void visit(V& v) {
    v("algorithm", algorithm, "training algorithm: onsac or ppo");
    v("run", run, "what the run is called, where it writes, how it is seeded");
    v("plugins", plugins, "where plugins are searched");
    v("env", env, "the environment: physics plugin, task and their parameters");
    v("train", train, "the schedule: budget, evaluation, checkpoints");
    v("agent", agent, "the algorithm's hyperparameters");
    v("optimizer", optimizer, "one optimizer plugin per role: [optimizer.actor], ...");
  }
};

}  // namespace onsac::cli
