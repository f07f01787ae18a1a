// The training loop shared by every algorithm: iterate, evaluate on schedule, log, checkpoint,
// resume, stop cleanly on SIGINT/SIGTERM, stop loudly on NaN.
//
// Run directory (created by the caller, see cli/cmd_train.cpp):
//   config.toml       the fully resolved config (all defaults filled in): `onsac train --config` it
//                     to repeat the run exactly
//   metrics.csv       one row per iteration (metrics.jsonl: the same rows as JSON lines)
//   checkpoint.bin    the latest checkpoint (atomic); `onsac train --resume DIR` continues from it
//   summary.json      written at the end
//   learning_curve.png
#pragma once

#include <onsac/env/env.hpp>
#include <onsac/train/algorithm.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace onsac::train {

// [train]: the schedule of a run.
struct TrainSection {
  std::uint64_t total_steps = 1'000'000;
  std::uint64_t eval_interval = 10'000;
  int eval_episodes = 10;
  bool eval_deterministic = true;
  std::uint64_t checkpoint_interval = 50'000;
  double progress_interval = 30.0;
  bool plot = true;

  template <class V>
  void visit(V& v);  // defined in trainer_config.hpp (keeps this header free of the config lib)
};

struct EvalResult {
  std::vector<double> returns;
  std::vector<double> lengths;
  double return_mean = 0, return_std = 0, length_mean = 0;
};

// Plays `episodes` complete episodes of `policy` on `env` (each ends when terminated or
// truncated). Throws NumericalError on a non-finite observation or reward.
EvalResult evaluate(Policy& policy, env::Env& env, int episodes, bool deterministic, Rng& rng);

enum class RunOutcome { kCompleted, kInterrupted };

// A resumed run's configuration differs from the one its checkpoint was written with.
class ConfigChangedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Trainer {
 public:
  using EnvFactory = std::function<std::unique_ptr<env::Env>()>;

  // `make_eval_env` builds the evaluation environment (the task with its default reward).
  Trainer(TrainSection schedule, std::uint64_t seed, std::filesystem::path run_dir,
          Algorithm& algorithm, EnvFactory make_eval_env);

  // Runs to total_steps. With `resume`, first loads run_dir/checkpoint.bin and truncates the
  // metrics files to it. Throws NumericalError (after printing nothing; the caller reports), and
  // CheckpointError / std::runtime_error on I/O problems.
  RunOutcome run(bool resume);

  // The metrics columns, in file order.
  std::vector<std::string> columns() const;

  // The run's configuration as text (what must not change when it resumes): stored in every
  // checkpoint; run(true) throws ConfigChangedError, naming the lines, when it differs from the
  // stored one. Empty (the default): neither stored nor checked.
  // `free`: full key paths ("agent.threads") that may differ too (settings that cannot change
  // the results).
  void set_fixed_config(std::string text, std::vector<std::string> free = {}) {
    fixed_config_ = std::move(text);
    free_keys_ = std::move(free);
  }

  static constexpr const char* kCheckpointFile = "checkpoint.bin";

 private:
  void write_checkpoint() const;
  void check_config(const Checkpoint& c) const;
  void evaluate_into(std::vector<double>& row, std::size_t first_eval_column);

  TrainSection schedule_;
  std::uint64_t seed_;
  std::filesystem::path dir_;
  Algorithm& algo_;
  EnvFactory make_eval_env_;
  std::string fixed_config_;
  std::vector<std::string> free_keys_;
  std::unique_ptr<env::Env> eval_env_;
  std::uint64_t iteration_ = 0, next_eval_ = 0, next_checkpoint_ = 0, evaluations_ = 0;
  double wall_time_ = 0;  // seconds of training, summed over resumed segments
  double last_eval_return_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace onsac::train
