// A stand-in for the `onsac` executable with only the rollout and bench subcommands, so that the
// CLI tests of this folder run the commands exactly as `onsac` does (same registration, same exit
// codes) before and independently of the full executable.
#include "command.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

namespace onsac::cli {
void register_rollout(CLI::App& app, Action& action);
void register_bench(CLI::App& app, Action& action);
}  // namespace onsac::cli

int main(int argc, char** argv) {
  CLI::App app{"onsac (rollout and bench env only)"};
  app.require_subcommand(1);
  onsac::cli::Action action;
  onsac::cli::register_rollout(app, action);
  onsac::cli::register_bench(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? onsac::cli::kSuccess : onsac::cli::kUsageError;
  }
  if (!action) return onsac::cli::kUsageError;
  try {
    return action();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onsac: error: %s\n", e.what());
    return onsac::cli::kRunFailure;
  }
}
