// What the training loop (trainer.hpp) needs of a learning algorithm. ON-SAC and PPO implement it
// (core/agents/<name>/); the loop owns everything else: the run directory, the resolved config,
// metrics files, the progress line, evaluation, checkpoints, resume, signals and the NaN guard.
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/config/document.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/env/env.hpp>
#include <onsac/plugin_host/registry.hpp>
#include <onsac/train/checkpoint.hpp>

#include <toml++/toml.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace onsac::train {

// A non-finite loss, parameter or observation. The loop stops the run with the message (which
// names the quantity) and the env step, and leaves the last good checkpoint as it is.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The policy being trained, as evaluation sees it.
class Policy {
 public:
  virtual ~Policy() = default;
  // One action (in the environment's action space, already within its bounds) for one
  // observation. Stochastic actions draw from `rng` only.
  virtual void act(const double* observation, double* action, bool deterministic, Rng& rng) = 0;
};

class Algorithm {
 public:
  virtual ~Algorithm() = default;

  // Names of the values iterate() reports, in order. The loop prepends env_steps, wall_time and
  // the evaluation columns itself.
  virtual std::vector<std::string> metric_names() const = 0;

  // One iteration: collect experience, update. Writes one value per metric_names() entry into
  // `metrics` (NaN where a value does not apply this iteration). Throws NumericalError.
  virtual void iterate(std::vector<double>& metrics) = 0;

  // Environment steps taken so far (the x-axis of every curve).
  virtual std::uint64_t env_steps() const = 0;

  // Short text for the progress line, e.g. "train return 512.3 | alpha 1.0e-06".
  virtual std::string progress_text() const = 0;

  virtual Policy& policy() = 0;

  // Everything needed to continue bit-exactly: networks, optimizer states, buffers, random
  // generators, counters.
  virtual void save(Checkpoint& checkpoint) const = 0;
  virtual void load(const Checkpoint& checkpoint) = 0;
};

// What an algorithm is built from (see cli/algorithms.cpp for the table of algorithms).
struct AlgorithmContext {
  // [agent] as written in the config: bind it with config::bind<YourAgentConfig>(agent), which
  // reports unknown keys, wrong types and ranges with file:line:column.
  config::RawTable agent;
  // [optimizer.<role>] sections; resolve each against its plugin's parameter list with
  // config::resolve_params() after registry.find(ONSAC_PLUGIN_OPTIMIZER, section.plugin).
  std::map<std::string, config::PluginSection> optimizers;
  host::PluginRegistry* plugins = nullptr;
  std::uint64_t seed = 0;
  std::uint64_t total_steps = 0;  // [train] total_steps
  // Builds a training environment as [env] specifies (a new one per call).
  std::function<std::unique_ptr<env::Env>()> make_env;

  // Filled by the factory: the resolved (defaults included) tables of what it bound, written into
  // the run's config.toml: "agent" and "optimizer.<role>" (as nested tables).
  toml::table resolved;
  // Filled by the factory: settings that are valid but make the run pointless (e.g. the first
  // update lies beyond total_steps); `onsac train` prints them as warnings.
  std::vector<std::string> warnings;
};

using AlgorithmFactory = std::function<std::unique_ptr<Algorithm>(AlgorithmContext&)>;

}  // namespace onsac::train
