// onsac: the command-line entry point. Every subcommand is registered from its own cmd_<name>.cpp;
// see command.hpp for the contract and the exit codes.
#include "command.hpp"

#include <onsac/config/diagnostics.hpp>

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>

namespace onsac::cli {
void register_plugins(CLI::App& app, Action& action);
void register_train(CLI::App& app, Action& action);
void register_rollout(CLI::App& app, Action& action);
void register_bench(CLI::App& app, Action& action);
void register_robustness(CLI::App& app, Action& action);
void register_sweep(CLI::App& app, Action& action);
void register_report(CLI::App& app, Action& action);
void register_config(CLI::App& app, Action& action);
}  // namespace onsac::cli

int main(int argc, char** argv) {
  CLI::App app{
      "onsac: on-policy soft actor-critic with physics engines and optimizers as plugins.\n"
      "Exit codes: 0 success, 1 run failure, 2 usage or configuration error."};
  app.require_subcommand(1);
  // Past a file-size limit (ulimit -f) the kernel would kill the process without a word; ignored,
  // the write fails with EFBIG and the usual error path (message, intact checkpoint) runs.
  std::signal(SIGXFSZ, SIG_IGN);
  // Output to a closed pipe (`onsac train 2>&1 | tee log`, and Ctrl-C ends tee too) would kill
  // the process before its checkpoint; ignored, the write fails with EPIPE and the run goes on.
  std::signal(SIGPIPE, SIG_IGN);
  app.set_version_flag("--version", "onsac " ONSAC_VERSION);

  onsac::cli::Action action;
  onsac::cli::register_plugins(app, action);
  onsac::cli::register_train(app, action);
  onsac::cli::register_rollout(app, action);
  onsac::cli::register_bench(app, action);
  onsac::cli::register_robustness(app, action);
  onsac::cli::register_sweep(app, action);
  onsac::cli::register_report(app, action);
  onsac::cli::register_config(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? onsac::cli::kSuccess : onsac::cli::kUsageError;
  }
  if (!action) return onsac::cli::kUsageError;
  try {
    return action();
  } catch (const onsac::config::ConfigError& e) {
    // A configuration error of any subcommand: the file, line, key and fix, as the message says.
    std::fprintf(stderr, "%s\n", e.what());
    return onsac::cli::kUsageError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onsac: error: %s\n", e.what());
    return onsac::cli::kRunFailure;
  }
}
