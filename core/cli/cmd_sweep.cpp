// `onsac sweep`: a grid of training runs from a sweep file (core/sweep/), run locally with N
// workers or submitted to Slurm as one job array. Each run is an `onsac train` child process; a
// finished run (summary.json) is skipped and an interrupted one (checkpoint.bin) resumed, so the
// same command continues a sweep that was killed, and a requeued array task continues its run.
#include "command.hpp"
#include "run_setup.hpp"

#include <onsac/config/diagnostics.hpp>
#include <onsac/sweep/launcher.hpp>
#include <onsac/sweep/sweep.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

namespace onsac::cli {
namespace fs = std::filesystem;
namespace {

struct SweepOptions {
  std::string file;
  bool dry_run = false;
  std::string launcher = "local";
  std::optional<int> jobs;
  std::string out;
  std::optional<std::size_t> run_index;
  bool no_submit = false;
};

void log_line(const std::string& m) { std::fprintf(stderr, "onsac sweep: %s\n", m.c_str()); }

fs::path self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the onsac executable (/proc/self/exe)");
  return p;
}

std::string command_line(const std::vector<std::string>& args) {
  std::string s = "onsac";
  for (const auto& a : args) {
    const bool plain = a.find_first_of(" '\"{}[]$\\*?") == std::string::npos && !a.empty();
    s += " " + (plain ? a : "'" + a + "'");
  }
  return s;
}

// Every distinct (config, overrides) of the sweep is read and built the way `onsac train` would
// (the seed does not change what is valid), so a typo fails the sweep before anything runs.
bool check_runs(const std::vector<sweep::Run>& runs) {
  std::set<std::pair<std::string, std::vector<std::string>>> seen;
  bool ok = true;
  for (const auto& r : runs) {
    if (!seen.emplace(r.config.string(), r.overrides).second) continue;
    try {
      (void)prepare_job(r.config, r.overrides, r.dir);
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "onsac sweep: run %s (%s):\n%s\n", r.name.c_str(),
                   command_line(sweep::train_arguments(r, sweep::RunState::kNew)).c_str(),
                   e.what());
      ok = false;
    }
  }
  return ok;
}

int run_index(const sweep::Sweep& s, std::size_t index) {
  const fs::path manifest_file = s.out / sweep::kManifestFile;
  std::ifstream in(manifest_file);
  if (!in) {
    std::fprintf(stderr, "onsac sweep: --run-index needs %s (written when the sweep is launched)\n",
                 manifest_file.string().c_str());
    return kUsageError;
  }
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onsac sweep: %s: %s\n", manifest_file.string().c_str(), e.what());
    return kUsageError;
  }
  const auto& runs = m.at("runs");
  if (index >= s.runs.size() || index >= runs.size()) {
    std::fprintf(stderr, "onsac sweep: run index %zu out of range (the sweep has %zu runs)\n",
                 index, s.runs.size());
    return kUsageError;
  }
  const sweep::Run& run = s.runs[index];
  if (runs[index].at("name").get<std::string>() != run.name) {
    std::fprintf(stderr,
                 "onsac sweep: run %zu is '%s' in %s but '%s' in %s: the sweep file changed "
                 "after the launch; launch it again\n",
                 index, runs[index].at("name").get<std::string>().c_str(),
                 manifest_file.string().c_str(), run.name.c_str(), s.source.string().c_str());
    return kUsageError;
  }
  const int code = sweep::run_one(run, self_executable(), log_line);
  return code == 0 ? kSuccess : kRunFailure;
}

int submit_slurm(const sweep::Sweep& s, bool dry_run, bool no_submit) {
  std::vector<std::size_t> pending;
  for (const auto& r : s.runs)
    if (sweep::detect_state(r.dir) != sweep::RunState::kFinished) pending.push_back(r.index);
  if (pending.empty()) {
    log_line("all " + std::to_string(s.runs.size()) + " runs are finished; nothing to submit");
    return kSuccess;
  }
  const std::string script = sweep::sbatch_script(s, {self_executable(), pending});
  const fs::path script_file = s.out / "slurm" / "sweep.sbatch";
  if (dry_run) {
    std::printf("# %s (not written: --dry-run)\n%s", script_file.string().c_str(), script.c_str());
    return kSuccess;
  }
  sweep::write_manifest(s);
  fs::create_directories(script_file.parent_path());
  {
    std::ofstream f(script_file, std::ios::trunc);
    f << script;
    if (!f) {
      log_line("cannot write " + script_file.string());
      return kRunFailure;
    }
  }
  fs::permissions(script_file, fs::perms::owner_exec, fs::perm_options::add);
  log_line("wrote " + script_file.string() + " (" + std::to_string(pending.size()) + " of " +
           std::to_string(s.runs.size()) + " runs: array " + sweep::array_ranges(pending) + ")");
  if (no_submit) return kSuccess;
  const std::string cmd = "sbatch --parsable '" + script_file.string() + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    log_line("cannot run sbatch");
    return kRunFailure;
  }
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  if (status != 0) {
    log_line("sbatch failed: " + out);
    return kRunFailure;
  }
  const std::string job = out.substr(0, out.find(';'));  // "<id>[;cluster]"
  {
    std::ofstream f(s.out / "slurm" / "jobs.txt", std::ios::app);
    f << job << " " << sweep::array_ranges(pending) << "\n";
  }
  std::printf("%s\n", job.c_str());
  log_line("submitted job array " + job + "; follow it with: squeue -j " + job);
  return kSuccess;
}

int run_sweep(const SweepOptions& o) {
  const sweep::Sweep s = sweep::load(o.file, o.out);  // a ConfigError: main() reports it
  if (o.launcher != "local" && o.launcher != "slurm") {
    std::fprintf(stderr, "onsac sweep: --launcher must be local or slurm, not '%s'\n",
                 o.launcher.c_str());
    return kUsageError;
  }
  if (o.run_index) return run_index(s, *o.run_index);
  int lock = -1;
  const bool created = !fs::exists(s.out);
  if (o.launcher == "local" && !o.dry_run) {
    // One local launcher per sweep directory: a second one would start the same new runs.
    fs::create_directories(s.out);
    const fs::path lock_file = s.out / ".sweep.lock";
    lock = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock < 0 || ::flock(lock, LOCK_EX | LOCK_NB) != 0) {
      log_line("another `onsac sweep` is running in " + s.out.string() + " (" + lock_file.string() +
               " is locked); wait for it or stop it first");
      if (lock >= 0) ::close(lock);
      return kUsageError;
    }
  }
  if (!check_runs(s.runs)) {
    if (lock >= 0) {  // nothing was run: leave nothing behind
      std::error_code ec;
      fs::remove(s.out / ".sweep.lock", ec);
      if (created) fs::remove(s.out, ec);
      ::close(lock);
    }
    return kUsageError;
  }

  if (o.dry_run) {
    std::printf("# sweep %s: %zu runs, output %s\n", s.file.sweep.name.value.c_str(), s.runs.size(),
                s.out.string().c_str());
    std::printf("# index  state        name  (command)\n");
    for (const auto& r : s.runs) {
      const auto state = sweep::detect_state(r.dir);
      std::printf("%zu  %-11s  %s  (%s)\n", r.index, sweep::state_name(state), r.name.c_str(),
                  state == sweep::RunState::kFinished
                      ? "skipped"
                      : command_line(sweep::train_arguments(r, state)).c_str());
    }
    if (o.launcher == "slurm") return submit_slurm(s, true, true);
    return kSuccess;
  }
  if (o.launcher == "slurm") return submit_slurm(s, false, o.no_submit);

  sweep::write_manifest(s);
  sweep::LaunchOptions lo;
  lo.onsac = self_executable();
  lo.jobs = o.jobs.value_or(s.file.local.jobs);
  lo.log = log_line;
  log_line(std::to_string(s.runs.size()) + " runs, " + std::to_string(lo.jobs) + " at a time, in " +
           s.out.string());
  const auto summary = sweep::run_local(s.runs, lo);
  ::close(lock);
  log_line(std::to_string(summary.skipped) + " already finished, " +
           std::to_string(summary.finished) + " finished now, " + std::to_string(summary.failed) +
           " failed or interrupted");
  if (summary.stop_signal != 0) {
    log_line("stopped by signal " + std::to_string(summary.stop_signal) +
             "; run the same command again to continue");
    return kRunFailure;
  }
  return summary.failed == 0 ? kSuccess : kRunFailure;
}

}  // namespace

void register_sweep(CLI::App& app, Action& action) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Run a grid of trainings from a sweep file (see core/sweep/README.md), locally or as a "
      "Slurm job array. Finished runs are skipped and interrupted ones resumed, so running the "
      "same command again continues a sweep.");
  sub->add_option("file", o->file, "Sweep file (TOML)")->required();
  sub->add_flag("--dry-run", o->dry_run,
                "Print the expanded runs, their states and commands (and the Slurm script); "
                "write nothing");
  sub->add_option("--launcher", o->launcher, "local (default) or slurm")
      ->check(CLI::IsMember({"local", "slurm"}));
  sub->add_option("-j,--jobs", o->jobs, "Parallel runs of the local launcher ([local] jobs)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", o->out, "Output directory (default [sweep] out)");
  sub->add_option("--run-index", o->run_index,
                  "Run only this run of the launched sweep (what each Slurm array task does)");
  sub->add_flag("--no-submit", o->no_submit,
                "With --launcher slurm: write the job script and manifest, do not call sbatch");
  sub->callback([o, &action] { action = [o] { return run_sweep(*o); }; });
}

}  // namespace onsac::cli
