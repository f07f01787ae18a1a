// `onsac train`: one training run, from a config file or a run directory to resume.
#include "algorithms.hpp"
#include "command.hpp"
#include "job_config.hpp"
#include "run_setup.hpp"

#include <onsac/config/binding.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/train/trainer.hpp>
#include <onsac/train/trainer_config.hpp>

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace onsac::cli {
namespace fs = std::filesystem;
namespace {

struct TrainOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::optional<std::string> seed;
  std::string out;
  std::string resume;
  bool force = false;
};

int run_train(const TrainOptions& o) {
  if (o.resume.empty() == o.config.empty()) {
    std::fprintf(stderr, "onsac train: give exactly one of --config FILE and --resume DIR\n");
    return kUsageError;
  }
  const bool resume = !o.resume.empty();
  if (resume && (!o.overrides.empty() || o.seed || !o.out.empty())) {
    std::fprintf(stderr,
                 "onsac train: --resume continues a run exactly as it was configured; --set, "
                 "--seed and --out cannot change it (start a new run with --config instead)\n");
    return kUsageError;
  }
  const fs::path config_file =
      resume ? fs::path(o.resume) / kResolvedConfigFile : fs::path(o.config);
  if (resume) {
    const fs::path dir(o.resume);
    if (!fs::is_directory(dir)) {
      std::fprintf(
          stderr, "onsac train: --resume %s: %s\n", o.resume.c_str(),
          fs::exists(dir) ? "is not a directory (give the run directory)" : "no such directory");
      return kUsageError;
    }
    if (!fs::exists(dir / train::Trainer::kCheckpointFile)) {
      if (fs::exists(config_file)) {
        std::fprintf(stderr,
                     "onsac train: %s holds no %s yet (the run stopped before its first "
                     "checkpoint); start it again with: onsac train --config %s --out %s "
                     "--force\n",
                     o.resume.c_str(), train::Trainer::kCheckpointFile,
                     config_file.string().c_str(), o.resume.c_str());
      } else {
        std::fprintf(stderr, "onsac train: %s is not a run directory (no %s, no %s)\n",
                     o.resume.c_str(), train::Trainer::kCheckpointFile, kResolvedConfigFile);
      }
      return kUsageError;
    }
  }

  std::vector<std::string> overrides = o.overrides;
  if (o.seed) {
    // Parsed here: CLI11 would wrap a negative number into an unsigned one.
    const std::string& s = *o.seed;
    std::uint64_t seed = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), seed);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() ||
        seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      std::fprintf(stderr, "onsac train: --seed %s is not a seed; give an integer from 0 to %lld\n",
                   s.c_str(), static_cast<long long>(std::numeric_limits<std::int64_t>::max()));
      return kUsageError;
    }
    overrides.push_back("run.seed=" + std::to_string(seed));
  }
  if (!o.out.empty()) overrides.push_back("run.out=" + toml_string(o.out));

  // A ConfigError (file, line, key, fix) propagates to main(), which exits with 2.
  const std::unique_ptr<Job> job =
      prepare_job(config_file, overrides, resume ? fs::path(o.resume) : fs::path());
  // One `onsac train` per run directory: two would write the same checkpoint and metrics. The
  // lock is held until the process ends (an unwritable directory gets no lock and fails below).
  {
    std::error_code ec;
    fs::create_directories(job->run_dir, ec);
    const fs::path lock_file = job->run_dir / ".train.lock";
    const int lock = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock >= 0 && ::flock(lock, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK) {
        std::fprintf(stderr,
                     "onsac train: another `onsac train` is running in %s (%s is locked); wait "
                     "for it or stop it first\n",
                     job->run_dir.string().c_str(), lock_file.string().c_str());
        return kUsageError;
      }
      // A file system without flock (some cluster mounts): run unguarded, but say so.
      std::fprintf(stderr,
                   "onsac train: warning: cannot lock %s (%s): nothing stops a second `onsac "
                   "train` in this run directory\n",
                   lock_file.string().c_str(), std::strerror(errno));
    }
  }
  if (!resume) {
    if (fs::exists(job->run_dir / train::Trainer::kCheckpointFile) && !o.force) {
      std::fprintf(stderr,
                   "onsac train: %s already holds a run; continue it with --resume %s, choose "
                   "another --out, or pass --force to start over\n",
                   job->run_dir.string().c_str(), job->run_dir.string().c_str());
      return kUsageError;
    }
    // Starting over: the old run's checkpoint goes first, so that nothing (a later --resume, a
    // failure message) can take it for this run's.
    std::error_code ec;
    fs::remove(job->run_dir / train::Trainer::kCheckpointFile, ec);
    try {
      write_resolved_config(*job);
    } catch (const std::exception& e) {
      std::fprintf(stderr,
                   "onsac train: cannot write the run directory %s (run.out, or --out): %s; "
                   "choose a writable directory\n",
                   job->run_dir.string().c_str(), e.what());
      return kUsageError;
    }
  }
  for (const std::string& w : plugin_warnings(*job->registry))
    std::fprintf(stderr, "onsac train: warning: %s\n", w.c_str());
  for (const std::string& w : budget_warnings(*job))
    std::fprintf(stderr, "onsac train: warning: %s\n", w.c_str());
  std::fprintf(stderr, "onsac train: %s on %s, seed %llu, run directory %s\n",
               job->algorithm.c_str(), job->task_id.c_str(),
               static_cast<unsigned long long>(job->seed), job->run_dir.string().c_str());
  std::fprintf(stderr, "onsac train: plugins: %s\n", plugins_used(*job).c_str());

  train::Trainer trainer(job->schedule, job->seed, job->run_dir, *job->agent, job->make_eval_env);
  // What a resume must find unchanged: everything but the schedule ([train], e.g. a larger
  // total_steps) and where the run lives (run.out).
  toml::table fixed = job->resolved;
  fixed.erase("train");
  if (auto* run = fixed["run"].as_table()) run->erase("out");
  // agent.threads may change as well: the kernels give the same bits on any number of threads.
  trainer.set_fixed_config(config::format_toml(fixed), {"agent.threads"});
  try {
    const auto outcome = trainer.run(resume);
    if (outcome == train::RunOutcome::kInterrupted) return kRunFailure;
  } catch (const train::ConfigChangedError& e) {
    std::fprintf(stderr, "onsac train: %s\n", e.what());
    return kUsageError;
  } catch (const train::NumericalError& e) {
    std::fprintf(stderr, "onsac train: stopped: %s\n", e.what());
    return kRunFailure;
  }
  finish_run(*job);
  return kSuccess;
}

}  // namespace

void register_train(CLI::App& app, Action& action) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* sub = app.add_subcommand(
      "train",
      "Train an agent. Writes config.toml (the resolved config), metrics.csv/.jsonl, "
      "checkpoint.bin, summary.json and learning_curve.png into the run directory.");
  sub->add_option("-c,--config", o->config, "Config file (TOML)");
  sub->add_option("--set", o->overrides,
                  "Override a config key, e.g. --set agent.gamma=0.99 (repeatable)");
  sub->add_option("--seed", o->seed, "Run seed (same as --set run.seed=N)");
  sub->add_option("--out", o->out, "Run directory (same as --set run.out=DIR)");
  sub->add_option("--resume", o->resume, "Continue the run in this directory from its checkpoint");
  sub->add_flag("--force", o->force, "Start over in a run directory that already holds a run");
  sub->callback([o, &action] { action = [o] { return run_train(*o); }; });
}

}  // namespace onsac::cli
