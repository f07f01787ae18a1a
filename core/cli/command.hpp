// How a subcommand of `onsac` plugs into the CLI. Each subcommand lives in its own cmd_<name>.cpp
// and exposes one `void register_<name>(CLI::App& app, Action& action)`: it adds its CLI11
// subcommand with --help text and options, and when the subcommand is chosen sets `action` to the
// function that runs it. main.cpp parses, then runs `action`; a config::ConfigError escaping the
// action (its message names the file, line, key and fix) is printed as it is and exits with
// kUsageError, any other exception with "onsac: error: ..." and kRunFailure.
#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace onsac::cli {

// Documented exit codes of every subcommand.
enum ExitCode : int {
  kSuccess = 0,     // the job did what was asked
  kRunFailure = 1,  // the job started but failed (NaN, I/O error, simulator error, ...)
  kUsageError = 2,  // bad command line or configuration; nothing was run
};

using Action = std::function<int()>;

}  // namespace onsac::cli
