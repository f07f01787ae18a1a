// `onsac report DIR`: learning curves, rliable-style aggregates and a table of final returns of a
// sweep's runs. The work is done by scripts/report.py (numpy + matplotlib), found like the other
// resources (<exe>/../share/onsac, or ONSAC_DATA_DIR).
#include "command.hpp"

#include <onsac/env/resources.hpp>

#include <CLI/CLI.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace onsac::cli {
namespace fs = std::filesystem;
namespace {

struct ReportOptions {
  std::string dir;
  std::string out;
  std::string scores;
  int bootstrap = 2000;
};

int run_report(const ReportOptions& o) {
  if (!fs::is_directory(o.dir)) {
    std::fprintf(stderr, "onsac report: %s is not a directory\n", o.dir.c_str());
    return kUsageError;
  }
  fs::path script;
  try {
    script = env::find_data_file("scripts/report.py");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onsac report: %s\n", e.what());
    return kRunFailure;
  }
  // Debian's interpreter, where python3-matplotlib and python3-numpy live.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args{python, script.string(), o.dir, "--bootstrap",
                                std::to_string(o.bootstrap)};
  if (!o.out.empty()) args.insert(args.end(), {"--out", o.out});
  if (!o.scores.empty()) args.insert(args.end(), {"--scores", o.scores});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return kRunFailure;
  if (pid == 0) {
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "onsac report: cannot run %s\n", argv[0]);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status)) return kRunFailure;
  const int code = WEXITSTATUS(status);
  return code == 0 ? kSuccess : (code == 2 ? kUsageError : kRunFailure);
}

}  // namespace

void register_report(CLI::App& app, Action& action) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Report on a sweep directory (or any folder of run directories): learning curves per task "
      "with 95% bootstrap bands, IQM / median / mean / optimality gap of normalised scores with "
      "stratified bootstrap CIs, performance profiles, and a markdown table of final returns.");
  sub->add_option("dir", o->dir, "Sweep directory (holds sweep.json) or a folder of runs")
      ->required();
  sub->add_option("--out", o->out, "Where the report goes (default DIR/report)");
  sub->add_option("--scores", o->scores,
                  "Normalisation table (TOML; default share/onsac/scripts/scores.toml)");
  sub->add_option("--bootstrap", o->bootstrap, "Bootstrap resamples")->check(CLI::PositiveNumber);
  sub->callback([o, &action] { action = [o] { return run_report(*o); }; });
}

}  // namespace onsac::cli
