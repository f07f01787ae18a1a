// Turning a config file into a ready-to-run training job, and what happens around the run:
// the resolved config before it, summary.json and the plot after it.
#pragma once

#include "job_config.hpp"

#include <onsac/config/document.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/plugin_host/registry.hpp>
#include <onsac/train/algorithm.hpp>
#include <onsac/train/trainer.hpp>

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace onsac::cli {

inline constexpr const char* kResolvedConfigFile = "config.toml";

struct Job {
  config::Document doc;
  JobConfig config;
  env::EnvConfig env;
  train::TrainSection schedule;
  std::unique_ptr<host::PluginRegistry> registry;
  std::string algorithm, task_id;
  std::uint64_t seed = 0;
  std::filesystem::path run_dir;
  train::AlgorithmContext context;
  std::unique_ptr<train::Algorithm> agent;
  std::function<std::unique_ptr<env::Env>()> make_eval_env;
  toml::table resolved;  // the whole resolved config
};

// Reads and checks everything (config, plugins, environment, algorithm) before anything is
// written. `run_dir`, when not empty, replaces [run] out (resume). Throws config::ConfigError for
// every configuration problem.
std::unique_ptr<Job> prepare_job(const std::filesystem::path& config_file,
                                 const std::vector<std::string>& overrides,
                                 const std::filesystem::path& run_dir);
// The same from a document already parsed (e.g. a config built in memory; relative paths in it
// resolve against the document's base directory).
std::unique_ptr<Job> prepare_job(config::Document doc, const std::vector<std::string>& overrides,
                                 const std::filesystem::path& run_dir);

// Creates the run directory and writes config.toml atomically.
void write_resolved_config(const Job& job);
// Budgets that make the run pointless, as warnings: the algorithm's (AlgorithmContext::warnings,
// e.g. its first update beyond train.total_steps) and the first evaluation's.
std::vector<std::string> budget_warnings(const Job& job);
// ONSAC_PLUGIN_PATH entries that do not exist and plugin files from [plugins] path or
// ONSAC_PLUGIN_PATH that did not load (each with its reason), as warnings.
std::vector<std::string> plugin_warnings(const host::PluginRegistry& registry);
// The plugins the run uses (environment, optimizers): "name version (file), ...".
std::string plugins_used(const Job& job);
// summary.json and learning_curve.png.
void finish_run(const Job& job);

// A TOML string literal for `s` (for building --set assignments).
std::string toml_string(const std::string& s);

// The environment of [env] as the evaluation sees it: with train.eval_task_defaults, the task's
// default parameters except the model, frame skip and time limit, which stay as trained. Never
// perturbed ([env.perturbation] is for training only).
env::EnvConfig evaluation_env(const env::EnvConfig& training, bool task_defaults);

}  // namespace onsac::cli
