// The ode plugin as a user gets it: found and loaded by the plugin host, configured from TOML
// (configs/env/ode/*.toml), driving the eight tasks exactly like the glue linked directly.
#include "ode_physics.hpp"

#include <gtest/gtest.h>
#include <onsac/extensions.h>
#include <onsac/config/document.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/plugin_host/registry.hpp>
#include <onsac/test/env_rollout.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

fs::path source_dir() {
  const char* s = std::getenv("ONSAC_SOURCE_DIR");
  return s ? fs::path(s) : fs::path(".");
}

const onsac::host::PluginRegistry& registry() {
  static const onsac::host::PluginRegistry r(
      std::vector<onsac::host::SearchDir>{{fs::path(ONSAC_TEST_PLUGIN_DIR), "test"}});
  return r;
}

onsac::env::EnvConfig load(const fs::path& file) {
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  return onsac::env::read_env_config(onsac::config::Document::load(file));
}

onsac::env::EnvConfig parse(const std::string& text) {
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  return onsac::env::read_env_config(onsac::config::Document::parse(text, "test.toml"));
}

TEST(OdePlugin, DescriptorCapabilitiesAndParameters) {
  const auto& p = registry().find(ONSAC_PLUGIN_ENVIRONMENT, "ode");
  for (const char* c : {"cfrc_ext", "cinert", "cvel", "subtree_com", "qfrc_actuator",
                        "qfrc_constraint", "ten_length"}) {
    EXPECT_TRUE(p.has_capability(c)) << c;
  }
  EXPECT_EQ(p.params.size(), 18u);
}

// Every shipped ode config builds its task through the host and runs random actions; the
// observations equal those of the glue linked directly (same code, same state).
TEST(OdePlugin, EveryShippedConfigRunsAndMatchesTheLinkedGlue) {
  const fs::path dir = source_dir() / "configs" / "env" / "ode";
  int configs = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++configs;
    SCOPED_TRACE(entry.path().filename().string());
    const auto cfg = load(entry.path());
    ASSERT_EQ(cfg.plugin, "ode");
    auto env = onsac::env::make_env(cfg, registry(), 3);
    auto direct = std::make_unique<onsac::env::Env>(
        std::make_shared<onsac::ode::OdePhysics>(cfg.model.string()),
        onsac::env::make_task(cfg.task), 3);
    std::vector<double> a(env->observation_size()), b(a.size()), act(env->action_size());
    ASSERT_EQ(a.size(), direct->observation_size());
    env->reset(a);
    direct->reset(b);
    ASSERT_EQ(a, b);
    onsac::Rng rng(1);
    for (int t = 0; t < 20; ++t) {
      for (double& x : act) x = rng.uniform(-1.0, 1.0);
      const auto ra = env->step(act, a), rb = direct->step(act, b);
      ASSERT_EQ(a, b) << "step " << t;
      ASSERT_EQ(ra.reward, rb.reward);
      for (double x : a) ASSERT_TRUE(std::isfinite(x)) << "step " << t;
      if (ra.terminated) break;
    }
  }
  EXPECT_EQ(configs, 8);
}

// The observation after 25 steps of a fixed action sequence (observation_after) from the
// noise-free reset state, with these [env.engine] lines.
std::vector<double> rollout_with(const std::string& engine_lines) {
  const auto cfg = parse(
      "[env]\nplugin = \"ode\"\n[env.task]\nid = \"Hopper-v5\"\n"
      "reset_noise_scale = 0\n[env.engine]\n" +
      engine_lines);
  auto env = onsac::env::make_env(cfg, registry(), 0);
  return onsac::test::observation_after(*env);
}

TEST(OdePlugin, EngineParametersReachThePlugin) {
  const auto cfg = parse(
      "[env]\nplugin = \"ode\"\n[env.task]\nid = \"Hopper-v5\"\nreset_noise_scale = 0\n"
      "[env.engine]\nsubsteps = 2\nsolver = \"quickstep\"\n");
  auto env = onsac::env::make_env(cfg, registry(), 0);
  std::vector<double> obs(env->observation_size()), act(env->action_size(), 0.0);
  env->reset(obs);
  EXPECT_EQ(obs[0], 1.25);  // no noise: rootz at its reference
  env->step(act, obs);
  EXPECT_LT(obs[0], 1.25);  // falling
  // Each parameter changes the trajectory (against the defaults: 4 substeps, solver "step"), and
  // the same parameters give the same bits.
  const auto defaults = rollout_with("");
  EXPECT_EQ(rollout_with("substeps = 4\nsolver = \"step\"\n"), defaults);
  EXPECT_NE(rollout_with("substeps = 2\n"), defaults);
  const auto quick = rollout_with("solver = \"quickstep\"\n");
  EXPECT_NE(quick, defaults);
  // (quickstep reorders its constraints with ODE's global generator; each world keeps its own
  // state of it, so a second world in the process repeats the first one's trajectory)
  EXPECT_EQ(rollout_with("solver = \"quickstep\"\n"), quick);
  auto error_of = [](const std::string& text) -> std::string {
    try {
      onsac::env::make_env(parse(text), registry(), 0);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  std::string e =
      error_of("[env]\nplugin = \"ode\"\ntask = \"Hopper-v5\"\n[env.engine]\nsolver = \"pgs\"\n");
  EXPECT_NE(e.find("solver"), std::string::npos) << e;
  e = error_of("[env]\nplugin = \"ode\"\ntask = \"Hopper-v5\"\n[env.engine]\nsubstep = 2\n");
  EXPECT_NE(e.find("substeps"), std::string::npos) << e;  // suggestion
}

// raw_step_benchmark/2 runs the engine with the request's [env.engine] values (here substeps 2
// and max_contacts 2, not the defaults): replaying the env's trace ends on the env's final qpos
// exactly, while /1 (the defaults) ends elsewhere.
TEST(OdePlugin, RawStepBenchmarkUsesTheRequestsCalibration) {
  const auto cfg = parse(
      "[env]\nplugin = \"ode\"\n[env.task]\nid = \"Hopper-v5\"\n"
      "[env.engine]\nsubsteps = 2\nmax_contacts = 2\n");
  const auto& plugin = registry().find(ONSAC_PLUGIN_ENVIRONMENT, "ode");
  const auto raw2 = reinterpret_cast<onsac_raw_step_benchmark2_fn>(
      plugin.extension(ONSAC_EXTENSION_RAW_STEP_BENCHMARK_2));
  const auto raw1 = reinterpret_cast<onsac_raw_step_benchmark_fn>(
      plugin.extension(ONSAC_EXTENSION_RAW_STEP_BENCHMARK));
  ASSERT_NE(raw2, nullptr);
  ASSERT_NE(raw1, nullptr);
  auto env = onsac::env::make_env(cfg, registry(), 0);
  const auto& info = env->physics().info();
  const auto nq = static_cast<std::size_t>(info.nq), nv = static_cast<std::size_t>(info.nv);
  std::vector<double> obs(env->observation_size()), qpos(nq), qvel(nv);
  env->reset(obs);
  env->physics().qpos(qpos.data());
  env->physics().qvel(qvel.data());
  const std::int64_t steps = 40;
  std::vector<double> actions(static_cast<std::size_t>(steps) * env->action_size());
  for (std::size_t i = 0; i < actions.size(); ++i)
    actions[i] = 0.2 * std::sin(0.7 * static_cast<double>(i));
  for (std::int64_t t = 0; t < steps; ++t) {
    const auto r = env->step(
        std::span<const double>(actions.data() + t * static_cast<std::int64_t>(env->action_size()),
                                env->action_size()),
        obs);
    ASSERT_FALSE(r.terminated || r.truncated) << "step " << t;
  }
  std::vector<double> env_q(nq);
  env->physics().qpos(env_q.data());

  const std::int64_t reset_at = 0;
  onsac_raw_trace trace{};
  trace.nu = static_cast<std::int32_t>(env->action_size());
  trace.nq = info.nq;
  trace.nv = info.nv;
  trace.frame_skip = env->frame_skip();
  trace.steps = steps;
  trace.actions = actions.data();
  trace.resets = 1;
  trace.reset_at = &reset_at;
  trace.reset_qpos = qpos.data();
  trace.reset_qvel = qvel.data();
  const auto params = onsac::config::resolve_params(cfg.engine, plugin.params.data(),
                                                    plugin.params.size(), cfg.plugin);
  const std::string model = cfg.model.string();
  onsac_create_request request{};
  request.params = params.data();
  request.param_count = params.size();
  request.path = model.c_str();
  char error[512] = "";
  std::vector<double> q2(nq), q1(nq);
  onsac_raw_result r2{0.0, 0, q2.data()}, r1{0.0, 0, q1.data()};
  ASSERT_EQ(raw2(&request, &trace, &r2, error, sizeof error), 0) << error;
  ASSERT_EQ(raw1(model.c_str(), &trace, &r1, error, sizeof error), 0) << error;
  EXPECT_EQ(r2.env_steps, steps);
  EXPECT_EQ(q2, env_q);
  double gap = 0.0;
  for (std::size_t i = 0; i < nq; ++i) gap = std::max(gap, std::fabs(q1[i] - env_q[i]));
  EXPECT_GT(gap, 1e-6) << "the default calibration should end elsewhere";
  // A request without a model is an error, not a crash.
  request.path = nullptr;
  EXPECT_NE(raw2(&request, &trace, &r2, error, sizeof error), 0);
  EXPECT_NE(std::string(error).find("model"), std::string::npos) << error;
}

}  // namespace
