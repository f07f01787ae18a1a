// `onsac rollout`: plays an action file through the configured environment and writes the
// trajectory as CSV (issue 3 §5).
//
//   onsac rollout --config FILE --actions FILE --out FILE [--seed N] [--set key=value ...]
//
// Actions: one action per line, comma separated, one column per actuator (blank lines are
// skipped). Output: `step,reward,terminated,truncated,obs_0,...,obs_{n-1}`, every double in its
// shortest exact form; row 0 is the reset observation with reward 0. The rollout stops after the
// first terminated or truncated step, or at the end of the action file.
#include "command.hpp"

#include <onsac/config/binding.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>
#include <onsac/config/run_config.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace onsac::cli {
namespace {

struct RolloutOptions {
  std::string config, actions, out;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
};

// The parts of a full run configuration the rollout uses besides [env].
struct RunSeed {
  std::uint64_t seed = 0;
  config::RawTable rest;
  template <class V>
  void visit(V& v) {
    v("seed", seed, "seed of every random stream of the run");
    v.rest(rest);
  }
};
struct RolloutRoot {
  RunSeed run;
  config::PluginsSection plugins;
  config::RawTable rest;
  template <class V>
  void visit(V& v) {
    v("run", run, "the run");
    v("plugins", plugins, "where plugins are searched");
    v.rest(rest);
  }
};

// A malformed action file: the message names the file, line and column.
class ActionFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string where(const std::string& file, std::size_t line, std::size_t column) {
  std::string s = file;
  s.append(":").append(std::to_string(line));
  if (column) s.append(":").append(std::to_string(column));
  return s;
}

// Reads every action; width = the env's action size.
std::vector<double> read_actions(const std::string& file, std::size_t width) {
  std::ifstream in(file);
  if (!in) throw ActionFileError("cannot open the action file '" + file + "'");
  std::vector<double> actions;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::size_t pos = 0, field = 0;
    while (true) {
      const std::size_t end = std::min(line.find(',', pos), line.size());
      std::size_t b = pos, e = end;
      while (b < e && (line[b] == ' ' || line[b] == '\t')) ++b;
      while (e > b && (line[e - 1] == ' ' || line[e - 1] == '\t')) --e;
      ++field;
      if (field > width) {
        throw ActionFileError(where(file, line_no, pos + 1) + ": error: expected " +
                              std::to_string(width) + " comma-separated values (one per " +
                              "actuator), found more");
      }
      const char* first = line.data() + b;
      if (b < e && *first == '+') ++first;
      double value = 0.0;
      const auto r = std::from_chars(first, line.data() + e, value);
      if (b == e || r.ec != std::errc() || r.ptr != line.data() + e) {
        throw ActionFileError(where(file, line_no, b + 1) + ": error: value " +
                              std::to_string(field) + " is not a number: '" +
                              line.substr(b, e - b) + "'");
      }
      actions.push_back(value);
      if (end == line.size()) break;
      pos = end + 1;
    }
    if (field != width) {
      throw ActionFileError(where(file, line_no, line.size() + 1) + ": error: expected " +
                            std::to_string(width) + " comma-separated values (one per actuator), " +
                            "found " + std::to_string(field));
    }
  }
  return actions;
}

void put(std::string& out, double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

void write_row(std::string& out, std::int64_t step, double reward, bool terminated, bool truncated,
               const std::vector<double>& obs) {
  out.append(std::to_string(step)).append(",");
  put(out, reward);
  out.append(terminated ? ",1" : ",0").append(truncated ? ",1" : ",0");
  for (double o : obs) {
    out.push_back(',');
    put(out, o);
  }
  out.push_back('\n');
}

int run_rollout(const RolloutOptions& o) {
  std::unique_ptr<env::Env> environment;
  std::uint64_t seed = 0;
  try {
    config::Document doc = config::Document::load(o.config);
    doc.apply_overrides(env::expand_env_overrides(doc, o.sets));
    const env::EnvConfig env_config = env::read_env_config(doc);
    const auto root = config::bind<RolloutRoot>(doc.table());
    seed = o.seed.value_or(root.run.seed);
    const auto dirs = root.plugins.directories(doc.base_directory());
    host::PluginRegistry registry(host::search_path(dirs));
    environment = env::make_env(env_config, registry, seed);
  } catch (const host::PluginError& e) {  // a ConfigError propagates to main()
    std::fprintf(stderr, "onsac rollout: %s\n", e.what());
    return kUsageError;
  } catch (const env::BindError& e) {
    std::fprintf(stderr, "onsac rollout: %s\n", e.what());
    return kUsageError;
  }
  std::vector<double> actions;
  try {
    actions = read_actions(o.actions, environment->action_size());
  } catch (const ActionFileError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kUsageError;
  }

  const std::size_t nu = environment->action_size();
  std::vector<double> obs(environment->observation_size());
  std::string text = "step,reward,terminated,truncated";
  for (std::size_t i = 0; i < obs.size(); ++i) text.append(",obs_").append(std::to_string(i));
  text.push_back('\n');
  environment->reset(obs);
  write_row(text, 0, 0.0, false, false, obs);
  double episode_return = 0.0;
  std::int64_t steps = 0;
  for (std::size_t t = 0; t * nu < actions.size(); ++t) {
    const std::span<const double> a(actions.data() + t * nu, nu);
    const env::StepResult r = environment->step(a, obs);
    ++steps;
    episode_return += r.reward;
    write_row(text, steps, r.reward, r.terminated, r.truncated, obs);
    if (r.terminated || r.truncated) break;
  }
  std::ofstream out(o.out, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "onsac rollout: cannot write '%s'\n", o.out.c_str());
    return kRunFailure;
  }
  std::printf("onsac rollout: %s, seed %llu: %lld steps, return %.17g -> %s\n",
              std::string(environment->task_id()).c_str(), static_cast<unsigned long long>(seed),
              static_cast<long long>(steps), episode_return, o.out.c_str());
  return kSuccess;
}

}  // namespace

void register_rollout(CLI::App& app, Action& action) {
  auto opts = std::make_shared<RolloutOptions>();
  CLI::App* sub = app.add_subcommand(
      "rollout",
      "Play an action file (CSV, one action per line) through the configured environment and "
      "write the trajectory as CSV: step,reward,terminated,truncated,obs_0,...");
  sub->add_option("--config", opts->config, "configuration file with an [env] table")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--actions", opts->actions, "action file: one action per line, comma separated")
      ->required();
  sub->add_option("--out", opts->out, "trajectory CSV to write")->required();
  sub->add_option("--seed", opts->seed, "seed of the reset noise (default: [run] seed, or 0)");
  sub->add_option("--set", opts->sets, "override a configuration value: key=value (repeatable)");
  sub->callback([opts, &action] { action = [opts] { return run_rollout(*opts); }; });
}

}  // namespace onsac::cli
