#include <onsac/train/metrics.hpp>
#include <onsac/train/progress.hpp>
#include <onsac/train/trainer.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>

namespace onsac::train {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Columns the loop writes itself, before and after the algorithm's.
const std::vector<std::string> kHead = {"env_steps", "wall_time", "iteration"};
const std::vector<std::string> kEval = {"eval_return",         "eval_return_std",
                                        "eval_length",         "eval_det_return",
                                        "eval_det_return_std", "eval_det_length"};
const std::vector<std::string> kTail = {"env_steps_per_s"};

void summarise(EvalResult& r) {
  const double n = static_cast<double>(r.returns.size());
  r.return_mean = std::accumulate(r.returns.begin(), r.returns.end(), 0.0) / n;
  r.length_mean = std::accumulate(r.lengths.begin(), r.lengths.end(), 0.0) / n;
  double ss = 0;
  for (double x : r.returns) ss += (x - r.return_mean) * (x - r.return_mean);
  r.return_std = std::sqrt(ss / n);
}

}  // namespace

EvalResult evaluate(Policy& policy, env::Env& env, int episodes, bool deterministic, Rng& rng) {
  EvalResult r;
  std::vector<double> obs(env.observation_size()), action(env.action_size());
  for (int e = 0; e < episodes; ++e) {
    env.reset(obs);
    double ret = 0;
    int len = 0;
    for (;;) {
      for (double x : obs)
        if (!std::isfinite(x))
          throw NumericalError("evaluation: non-finite observation at episode step " +
                               std::to_string(len));
      policy.act(obs.data(), action.data(), deterministic, rng);
      const env::StepResult s = env.step(action, obs);
      if (!std::isfinite(s.reward) || !s.physics_ok)
        throw NumericalError("evaluation: the simulation became unstable at episode step " +
                             std::to_string(len));
      ret += s.reward;
      ++len;
      if (s.terminated || s.truncated) break;
    }
    r.returns.push_back(ret);
    r.lengths.push_back(len);
  }
  summarise(r);
  return r;
}

Trainer::Trainer(TrainSection schedule, std::uint64_t seed, fs::path run_dir, Algorithm& algorithm,
                 EnvFactory make_eval_env)
    : schedule_(schedule),
      seed_(seed),
      dir_(std::move(run_dir)),
      algo_(algorithm),
      make_eval_env_(std::move(make_eval_env)) {}

std::vector<std::string> Trainer::columns() const {
  std::vector<std::string> c = kHead;
  for (auto& m : algo_.metric_names()) c.push_back(m);
  c.insert(c.end(), kEval.begin(), kEval.end());
  c.insert(c.end(), kTail.begin(), kTail.end());
  return c;
}

void Trainer::write_checkpoint() const {
  Checkpoint c;
  c.put_value<std::uint64_t>("trainer/iteration", iteration_);
  c.put_value<std::uint64_t>("trainer/next_eval", next_eval_);
  c.put_value<std::uint64_t>("trainer/next_checkpoint", next_checkpoint_);
  c.put_value<std::uint64_t>("trainer/evaluations", evaluations_);
  c.put_value<std::uint64_t>("trainer/env_steps", algo_.env_steps());
  c.put_value<double>("trainer/last_eval_return", last_eval_return_);
  c.put_value<double>("time/wall_time", wall_time_);  // the one section that differs across runs
  if (!fixed_config_.empty()) c.put("run/config", std::as_bytes(std::span(fixed_config_)));
  algo_.save(c);
  c.write(dir_ / kCheckpointFile);
}

void Trainer::check_config(const Checkpoint& c) const {
  const auto bytes = c.get("run/config");
  const std::string stored(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (stored == fixed_config_) return;
  // Lines as full key paths ("agent.gamma = 0.995"): the text is TOML with one key per line.
  // The free keys are left out.
  const auto lines = [&](const std::string& text) {
    std::vector<std::string> v;
    std::istringstream in(text);
    std::string table;
    for (std::string l; std::getline(in, l);) {
      if (l.empty() || l[0] == '#') continue;
      if (l[0] == '[') {
        table = l.substr(1, l.find(']') - 1) + ".";
        continue;
      }
      const std::string line = table + l;
      const std::string key = line.substr(0, line.find(" ="));
      if (std::find(free_keys_.begin(), free_keys_.end(), key) == free_keys_.end())
        v.push_back(line);
    }
    return v;
  };
  const auto was = lines(stored), now = lines(fixed_config_);
  if (was == now) return;
  std::string diff;
  for (const auto& l : was)
    if (std::find(now.begin(), now.end(), l) == now.end()) diff += "\n  checkpoint: " + l;
  for (const auto& l : now)
    if (std::find(was.begin(), was.end(), l) == was.end()) diff += "\n  now:        " + l;
  throw ConfigChangedError(
      "the configuration of " + dir_.string() +
      " changed since its checkpoint was written (only [train] and agent.threads may change on "
      "--resume):" +
      diff + "\nrestore those values, or start a new run with --config");
}

void Trainer::evaluate_into(std::vector<double>& row, std::size_t first) {
  if (!eval_env_) eval_env_ = make_eval_env_();
  // Every evaluation has its own streams, derived from the run seed and its index: evaluating
  // never perturbs training, and a resumed run evaluates exactly as an uninterrupted one.
  const std::uint64_t k = evaluations_++;
  eval_env_->seed(Rng::derive(seed_, "eval.env." + std::to_string(k)).next());
  Rng rng = Rng::derive(seed_, "eval.policy." + std::to_string(k));
  const EvalResult s = evaluate(algo_.policy(), *eval_env_, schedule_.eval_episodes, false, rng);
  row[first + 0] = s.return_mean;
  row[first + 1] = s.return_std;
  row[first + 2] = s.length_mean;
  last_eval_return_ = s.return_mean;
  if (schedule_.eval_deterministic) {
    eval_env_->seed(Rng::derive(seed_, "eval.env.det." + std::to_string(k)).next());
    const EvalResult d = evaluate(algo_.policy(), *eval_env_, schedule_.eval_episodes, true, rng);
    row[first + 3] = d.return_mean;
    row[first + 4] = d.return_std;
    row[first + 5] = d.length_mean;
  }
}

RunOutcome Trainer::run(bool resume) {
  using Clock = std::chrono::steady_clock;
  const std::vector<std::string> cols = columns();
  const std::size_t n_algo = algo_.metric_names().size();
  const std::size_t eval_col = kHead.size() + n_algo;

  std::int64_t resume_counter = -1;
  if (resume) {
    const Checkpoint c = Checkpoint::read(dir_ / kCheckpointFile);
    if (!fixed_config_.empty() && c.has("run/config")) check_config(c);
    iteration_ = c.get_value<std::uint64_t>("trainer/iteration");
    next_eval_ = c.get_value<std::uint64_t>("trainer/next_eval");
    next_checkpoint_ = c.get_value<std::uint64_t>("trainer/next_checkpoint");
    evaluations_ = c.get_value<std::uint64_t>("trainer/evaluations");
    last_eval_return_ = c.get_value<double>("trainer/last_eval_return");
    wall_time_ = c.get_value<double>("time/wall_time");
    algo_.load(c);
    resume_counter = static_cast<std::int64_t>(c.get_value<std::uint64_t>("trainer/env_steps"));
    if (algo_.env_steps() != static_cast<std::uint64_t>(resume_counter))
      throw CheckpointError("checkpoint " + (dir_ / kCheckpointFile).string() +
                            " is inconsistent: trainer and algorithm disagree on env steps");
  } else {
    next_eval_ = schedule_.eval_interval;
    next_checkpoint_ = schedule_.checkpoint_interval;
  }
  MetricsLog log(dir_, cols, resume_counter);
  Progress progress(schedule_.total_steps, stderr, schedule_.progress_interval);
  StopSignal stop;

  // What a failed run leaves behind, for its message: a checkpoint of THIS run (the one resumed
  // from, or one written since), never a file of another run in the same directory.
  const fs::path checkpoint_file = dir_ / kCheckpointFile;
  bool have_checkpoint = resume;
  const auto numerical_stop = [&](const NumericalError& e) {
    progress.finish("");
    return NumericalError(
        "at env step " + std::to_string(algo_.env_steps()) + " (iteration " +
        std::to_string(iteration_ + 1) + "): " + e.what() + "; " +
        (have_checkpoint ? "the last good checkpoint is kept in " + checkpoint_file.string()
                         : std::string("no checkpoint had been written yet")) +
        ". A resume would repeat the same steps: lower the learning rates ([optimizer.*] "
        "learning_rate) or check the task and its engine settings, and start a new run");
  };
  const auto io_failure = [&](const std::runtime_error& e) {
    progress.finish("");
    const std::string fix = "free space, raise a file-size limit (ulimit -f) or fix the directory";
    return CheckpointError(
        std::string(e.what()) + "; " +
        (have_checkpoint
             ? "the last checkpoint is intact: " + fix +
                   ", then continue with: onsac train --resume " + dir_.string()
             : "no checkpoint had been written yet: " + fix + ", then start the run again"));
  };
  const auto save = [&] {
    try {
      write_checkpoint();
    } catch (const std::runtime_error& e) {
      throw io_failure(e);
    }
    have_checkpoint = true;
  };

  std::vector<double> algo_row(n_algo), row(cols.size());
  while (algo_.env_steps() < schedule_.total_steps) {
    if (stop.requested()) {
      save();
      progress.finish("stopped by signal " + std::to_string(stop.signal_number()) + " at " +
                      std::to_string(algo_.env_steps()) +
                      " env steps; checkpoint written. Continue with: onsac train --resume " +
                      dir_.string());
      return RunOutcome::kInterrupted;
    }
    const std::uint64_t steps_before = algo_.env_steps();
    const auto t0 = Clock::now();
    std::fill(algo_row.begin(), algo_row.end(), kNaN);
    try {
      algo_.iterate(algo_row);
    } catch (const NumericalError& e) {
      throw numerical_stop(e);
    }
    ++iteration_;
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    wall_time_ += dt;
    const std::uint64_t steps = algo_.env_steps();

    std::fill(row.begin(), row.end(), kNaN);
    row[0] = static_cast<double>(steps);
    row[1] = wall_time_;
    row[2] = static_cast<double>(iteration_);
    std::copy(algo_row.begin(), algo_row.end(), row.begin() + kHead.size());
    row[cols.size() - 1] = dt > 0 ? static_cast<double>(steps - steps_before) / dt : kNaN;
    if (schedule_.eval_interval > 0 && steps >= next_eval_) {
      try {
        evaluate_into(row, eval_col);
      } catch (const NumericalError& e) {
        throw numerical_stop(e);
      }
      while (next_eval_ <= steps) next_eval_ += schedule_.eval_interval;
    }
    try {
      log.write(row);
    } catch (const std::runtime_error& e) {  // the disk; a wrong row width is a logic_error
      throw io_failure(e);
    }
    if (schedule_.checkpoint_interval > 0 && steps >= next_checkpoint_) {
      while (next_checkpoint_ <= steps) next_checkpoint_ += schedule_.checkpoint_interval;
      save();
    }
    std::string extra = algo_.progress_text();
    if (std::isfinite(last_eval_return_)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "eval %.1f", last_eval_return_);
      extra += (extra.empty() ? "" : " | ") + std::string(buf);
    }
    progress.update(steps, extra);
  }
  save();
  char buf[128];
  std::snprintf(buf, sizeof buf, "done: %llu env steps in %s",
                static_cast<unsigned long long>(algo_.env_steps()),
                Progress::format_duration(wall_time_).c_str());
  progress.finish(buf);
  return RunOutcome::kCompleted;
}

}  // namespace onsac::train
