// `onsac bench env`: env steps per second next to the engine's raw loop of the same model, frame
// skip, actions and reset states, in the same process (issue 3 §6), with the env's [env.engine]
// calibration (extension raw_step_benchmark/2; plugins with only /1 run it with their defaults,
// and the JSON says so). One JSON line per repetition, then a summary line with the best of each.
//
//   onsac bench env --config FILE [--steps N] [--repeat R] [--set key=value ...]
#include "command.hpp"

#include <onsac/extensions.h>
#include <onsac/common/random.hpp>
#include <onsac/config/binding.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/config/run_config.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace onsac::cli {
namespace {

struct BenchEnvOptions {
  std::string config;
  std::int64_t steps = 20000;
  int repeat = 3;
  std::vector<std::string> sets;
};

struct BenchRoot {
  config::PluginsSection plugins;
  config::RawTable rest;
  template <class V>
  void visit(V& v) {
    v("plugins", plugins, "where plugins are searched");
    v.rest(rest);
  }
};

// What the env did, for the engine's raw loop to replay (flattened for onsac_raw_trace).
struct Trace {
  int nu = 0, nq = 0, nv = 0, frame_skip = 1;
  bool post_constraint = false;
  std::vector<double> actions;
  std::vector<std::int64_t> reset_at;
  std::vector<double> reset_qpos, reset_qvel;

  onsac_raw_trace view() const {
    onsac_raw_trace t{};
    t.nu = nu;
    t.nq = nq;
    t.nv = nv;
    t.frame_skip = frame_skip;
    t.post_constraint = post_constraint ? 1 : 0;
    t.steps = nu ? static_cast<std::int64_t>(actions.size()) / nu : 0;
    t.actions = actions.data();
    t.resets = static_cast<std::int64_t>(reset_at.size());
    t.reset_at = reset_at.data();
    t.reset_qpos = reset_qpos.data();
    t.reset_qvel = reset_qvel.data();
    return t;
  }
};

// One timed pass of the env; records the trace the raw loop replays.
double time_env(env::Env& e, const std::vector<double>& actions, Trace& trace) {
  const std::size_t nu = e.action_size();
  const auto steps = static_cast<std::int64_t>(actions.size() / nu);
  std::vector<double> obs(e.observation_size());
  std::vector<double> q(static_cast<std::size_t>(e.physics().info().nq)),
      v(static_cast<std::size_t>(e.physics().info().nv));
  trace.reset_at.clear();
  trace.reset_qpos.clear();
  trace.reset_qvel.clear();
  bool done = true;
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t t = 0; t < steps; ++t) {
    if (done) {
      e.reset(obs);
      e.physics().qpos(q.data());
      e.physics().qvel(v.data());
      trace.reset_at.push_back(t);
      trace.reset_qpos.insert(trace.reset_qpos.end(), q.begin(), q.end());
      trace.reset_qvel.insert(trace.reset_qvel.end(), v.begin(), v.end());
    }
    const env::StepResult r = e.step(
        std::span<const double>(actions.data() + t * static_cast<std::int64_t>(nu), nu), obs);
    done = r.terminated || r.truncated;
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(stop - start).count();
}

int run_bench_env(const BenchEnvOptions& o) {
  env::EnvConfig cfg;
  std::unique_ptr<env::Env> environment;
  onsac_raw_step_benchmark2_fn raw_loop2 = nullptr;
  onsac_raw_step_benchmark_fn raw_loop1 = nullptr;
  config::ResolvedParams engine_params;
  try {
    config::Document doc = config::Document::load(o.config);
    doc.apply_overrides(env::expand_env_overrides(doc, o.sets));
    cfg = env::read_env_config(doc);
    const auto root = config::bind<BenchRoot>(doc.table());
    host::PluginRegistry registry(
        host::search_path(root.plugins.directories(doc.base_directory())));
    environment = env::make_env(cfg, registry, 0);
    // The engine's own loop, if its plugin offers one (the core links no engine): /2 gets the
    // create request the env's physics got (env::make_env builds it the same way), /1 only the
    // model path.
    const host::PluginDescriptor& plugin = registry.find(ONSAC_PLUGIN_ENVIRONMENT, cfg.plugin);
    engine_params =
        config::resolve_params(cfg.engine, plugin.params.data(), plugin.params.size(), cfg.plugin);
    raw_loop2 = reinterpret_cast<onsac_raw_step_benchmark2_fn>(
        plugin.extension(ONSAC_EXTENSION_RAW_STEP_BENCHMARK_2));
    if (!raw_loop2) {
      raw_loop1 = reinterpret_cast<onsac_raw_step_benchmark_fn>(
          plugin.extension(ONSAC_EXTENSION_RAW_STEP_BENCHMARK));
    }
  } catch (const config::ConfigError&) {
    throw;  // main() reports it as it is (not as one of the errors below)
  } catch (const std::exception& e) {
    std::fprintf(stderr, "onsac bench env: %s\n", e.what());
    return kUsageError;
  }
  env::Env& e = *environment;
  const std::size_t nu = e.action_size();
  std::vector<double> actions(static_cast<std::size_t>(o.steps) * nu);
  Rng rng = Rng::derive(0, "bench.actions");
  for (std::size_t i = 0; i < actions.size(); ++i) {
    actions[i] = rng.uniform(e.action_space().low[i % nu], e.action_space().high[i % nu]);
  }
  Trace trace;
  trace.nu = static_cast<int>(nu);
  trace.nq = e.physics().info().nq;
  trace.nv = e.physics().info().nv;
  trace.frame_skip = e.frame_skip();
  // The tasks that read cfrc_ext make the plugin call mj_rnePostConstraint once per step.
  const std::string task(e.task_id());
  trace.post_constraint = task == "Ant-v5" || task == "Humanoid-v5" || task == "HumanoidStandup-v5";
  trace.actions = actions;
  const bool raw = raw_loop2 != nullptr || raw_loop1 != nullptr;
  const std::string model = cfg.model.string();
  onsac_create_request request{};
  request.params = engine_params.data();
  request.param_count = engine_params.size();
  request.path = model.c_str();
  // Which raw loop ran, and what the reader must know when it is the old one.
  const char* raw_extension =
      raw_loop2 ? ONSAC_EXTENSION_RAW_STEP_BENCHMARK_2 : ONSAC_EXTENSION_RAW_STEP_BENCHMARK;
  const std::string raw_note =
      raw_loop2 || !raw
          ? std::string()
          : "the " + cfg.plugin + " plugin offers only " + ONSAC_EXTENSION_RAW_STEP_BENCHMARK +
                ": its raw loop ran with the engine's default [env.engine] "
                "parameters, not this env's";
  // Model timesteps per second of the raw loop (env steps x frame skip); for MuJoCo these are
  // mj_step calls, under the old key too (docs/performance.md reads it).
  const bool mujoco_keys = cfg.plugin == "mujoco";

  double best_env = 0.0, best_raw = 0.0, max_qpos_gap = 0.0;
  for (int rep = 0; rep < o.repeat; ++rep) {
    e.seed(0);
    const double env_s = time_env(e, actions, trace);
    nlohmann::json line = {{"bench", "env"},
                           {"task", task},
                           {"plugin", cfg.plugin},
                           {"repetition", rep},
                           {"frame_skip", trace.frame_skip},
                           {"env_steps", o.steps},
                           {"episodes", trace.reset_at.size()},
                           {"env_steps_per_s", static_cast<double>(o.steps) / env_s}};
    best_env = std::max(best_env, static_cast<double>(o.steps) / env_s);
    if (raw) {
      std::vector<double> final_qpos(static_cast<std::size_t>(trace.nq));
      onsac_raw_result r{0.0, 0, final_qpos.data()};
      const onsac_raw_trace view = trace.view();
      char error[1024] = "";
      const int rc = raw_loop2 ? raw_loop2(&request, &view, &r, error, sizeof error)
                               : raw_loop1(model.c_str(), &view, &r, error, sizeof error);
      if (rc != 0) {
        std::fprintf(stderr, "onsac bench env: the engine's raw loop failed: %s\n", error);
        return kRunFailure;
      }
      std::vector<double> q(static_cast<std::size_t>(e.physics().info().nq));
      e.physics().qpos(q.data());
      double gap = 0.0;
      for (std::size_t i = 0; i < q.size(); ++i)
        gap = std::max(gap, std::fabs(q[i] - final_qpos[i]));
      max_qpos_gap = std::max(max_qpos_gap, gap);
      const double raw_rate = static_cast<double>(r.env_steps) / r.seconds;
      best_raw = std::max(best_raw, raw_rate);
      line["raw_extension"] = raw_extension;
      if (!raw_note.empty()) line["raw_note"] = raw_note;
      line["raw_env_steps_per_s"] = raw_rate;
      line["raw_model_steps_per_s"] = raw_rate * trace.frame_skip;
      if (mujoco_keys) line["raw_mj_step_per_s"] = raw_rate * trace.frame_skip;
      line["overhead_percent"] =
          100.0 * (raw_rate - line["env_steps_per_s"].get<double>()) / raw_rate;
      line["final_qpos_max_abs_diff"] = gap;
    }
    std::printf("%s\n", line.dump().c_str());
  }
  nlohmann::json summary = {{"bench", "env"},
                            {"task", task},
                            {"plugin", cfg.plugin},
                            {"summary", true},
                            {"env_steps", o.steps},
                            {"repeat", o.repeat},
                            {"best_env_steps_per_s", best_env}};
  if (raw) {
    summary["raw_extension"] = raw_extension;
    if (!raw_note.empty()) summary["raw_note"] = raw_note;
    summary["best_raw_env_steps_per_s"] = best_raw;
    summary["best_raw_model_steps_per_s"] = best_raw * trace.frame_skip;
    if (mujoco_keys) summary["best_raw_mj_step_per_s"] = best_raw * trace.frame_skip;
    summary["overhead_percent"] = 100.0 * (best_raw - best_env) / best_raw;
    summary["final_qpos_max_abs_diff"] = max_qpos_gap;
  }
  std::printf("%s\n", summary.dump().c_str());
  return kSuccess;
}

}  // namespace

void register_bench_nn(CLI::App& bench, Action& action);  // cmd_bench_nn.cpp

void register_bench(CLI::App& app, Action& action) {
  CLI::App* bench = nullptr;
  for (CLI::App* s : app.get_subcommands([](CLI::App*) { return true; })) {
    if (s->get_name() == "bench") bench = s;
  }
  if (!bench) {
    bench = app.add_subcommand("bench", "Throughput benchmarks (JSON lines on stdout)");
    bench->require_subcommand(1);
  }
  register_bench_nn(*bench, action);
  auto opts = std::make_shared<BenchEnvOptions>();
  CLI::App* sub = bench->add_subcommand(
      "env",
      "Env steps per second of the configured task, next to the engine plugin's raw stepping "
      "loop (no plugin boundary, no task code) of the same model, [env.engine] calibration, "
      "frame skip, actions and resets in the same process");
  sub->add_option("--config", opts->config, "configuration file with an [env] table")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--steps", opts->steps, "env steps per repetition")->check(CLI::PositiveNumber);
  sub->add_option("--repeat", opts->repeat, "repetitions (env and raw alternate)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--set", opts->sets, "override a configuration value: key=value (repeatable)");
  sub->callback([opts, &action] { action = [opts] { return run_bench_env(*opts); }; });
}

}  // namespace onsac::cli
