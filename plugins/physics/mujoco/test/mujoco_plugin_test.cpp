// The mujoco plugin as a user gets it: found and loaded by the plugin host, configured from TOML,
// driving every task exactly like the glue linked directly.
#include "mujoco_physics.hpp"

#include <onsac/test/env_rollout.hpp>
#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

onsac::env::EnvConfig parse(const std::string& text) {
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  return onsac::env::read_env_config(onsac::config::Document::parse(text, "test.toml"));
}

TEST(MujocoPlugin, DescriptorAndCapabilities) {
  const auto& p = registry().find(ONSAC_PLUGIN_ENVIRONMENT, "mujoco");
  for (const char* c : {"cfrc_ext", "cinert", "cvel", "qfrc_actuator", "ten_length"}) {
    EXPECT_TRUE(p.has_capability(c)) << c;
  }
  EXPECT_EQ(p.params.size(), 3u);
}

TEST(MujocoPlugin, EveryTaskThroughThePluginMatchesTheLinkedGlue) {
  for (std::string_view id : onsac::env::task_ids()) {
    const auto cfg = parse("[env]\nplugin = \"mujoco\"\ntask = \"" + std::string(id) + "\"\n");
    auto env = onsac::env::make_env(cfg, registry(), 3);
    auto direct = std::make_unique<onsac::env::Env>(
        std::make_shared<onsac::mujoco::MujocoPhysics>(cfg.model.string()),
        onsac::env::make_task(cfg.task), 3);
    std::vector<double> a(env->observation_size()), b(a.size()), act(env->action_size());
    env->reset(a);
    direct->reset(b);
    ASSERT_EQ(a, b) << id;
    onsac::Rng rng(1);
    for (int t = 0; t < 30; ++t) {
      for (std::size_t i = 0; i < act.size(); ++i) act[i] = rng.uniform(-1.0, 1.0);
      const auto ra = env->step(act, a), rb = direct->step(act, b);
      ASSERT_EQ(a, b) << id << " step " << t;
      ASSERT_EQ(ra.reward, rb.reward);
      ASSERT_EQ(ra.terminated, rb.terminated);
      if (ra.terminated) break;
    }
  }
}

// The observation after 25 steps of a fixed action sequence (observation_after) from the
// noise-free reset state, with these [env.engine] lines.
std::vector<double> rollout_with(const std::string& engine_lines) {
  const auto cfg = parse(
      "[env]\nplugin = \"mujoco\"\n[env.task]\nid = \"Hopper-v5\"\n"
      "reset_noise_scale = 0\n[env.engine]\n" +
      engine_lines);
  auto env = onsac::env::make_env(cfg, registry(), 0);
  return onsac::test::observation_after(*env);
}

TEST(MujocoPlugin, LongFormParametersAndEngineParameters) {
  const auto cfg = parse(
      "[env]\nplugin = \"mujoco\"\n[env.task]\nid = \"Hopper-v5\"\nreset_noise_scale = 0\n"
      "frame_skip = 2\n[env.engine]\nintegrator = \"Euler\"\n");
  auto env = onsac::env::make_env(cfg, registry(), 0);
  EXPECT_EQ(env->frame_skip(), 2);
  std::vector<double> obs(env->observation_size());
  env->reset(obs);
  EXPECT_EQ(obs[0], 1.25);  // no noise: rootz at its reference
  // The integrator is the one asked for: Euler moves the trajectory off the model file's own
  // (sims/hopper.xml: RK4), "model" and "RK4" keep it, and each is reproducible.
  const auto model = rollout_with("");
  EXPECT_EQ(rollout_with("integrator = \"model\"\n"), model);
  EXPECT_EQ(rollout_with("integrator = \"RK4\"\n"), model);
  const auto euler = rollout_with("integrator = \"Euler\"\n");
  EXPECT_NE(euler, model);
  EXPECT_EQ(rollout_with("integrator = \"Euler\"\n"), euler);
  EXPECT_NE(rollout_with("timestep = 0.001\n"), model);
}

TEST(MujocoPlugin, ConfigurationErrorsAreLocated) {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      const auto cfg = parse(text);
      onsac::env::make_env(cfg, registry(), 0);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  std::string e = error_of("[env]\ntask = \"Hoper-v5\"\n");
  EXPECT_NE(e.find("test.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("Hopper-v5"), std::string::npos) << e;
  e = error_of("[env]\n[env.task]\nid = \"Hopper-v5\"\nreset_noise = 0.0\n");
  EXPECT_NE(e.find("reset_noise_scale"), std::string::npos) << e;  // suggestion
  EXPECT_NE(e.find("test.toml:4"), std::string::npos) << e;
  e = error_of("[env]\ntask = \"Hopper-v5\"\n[env.engine]\nintegrator = \"Verlet\"\n");
  EXPECT_NE(e.find("integrator"), std::string::npos) << e;
  e = error_of("[env]\n[env.task]\nid = \"Walker2d-v5\"\nframe_skip = 0\n");
  EXPECT_NE(e.find("frame_skip"), std::string::npos) << e;
  e = error_of("[env]\ntask = \"Hopper-v5\"\nplugin = \"bullet9\"\n");
  EXPECT_NE(e.find("bullet9"), std::string::npos) << e;
}

TEST(MujocoPlugin, BadModelReportsMujocosMessageWithTheFile) {
  const fs::path dir = onsac::test::scratch_dir("onsac_plugin_test", "bad_model");
  std::ofstream(dir / "broken.xml") << "<mujoco><worldbody><geom type=\"box\"/></worldbody>\n";
  std::ofstream(dir / "env.toml")
      << "[env]\n[env.task]\nid = \"Hopper-v5\"\nxml_file = \"broken.xml\"\n";
  const auto cfg = onsac::env::read_env_config(onsac::config::Document::load(dir / "env.toml"));
  EXPECT_EQ(cfg.model, dir / "broken.xml");  // relative to the config file
  try {
    onsac::env::make_env(cfg, registry(), 0);
    FAIL() << "loaded a broken model";
  } catch (const onsac::host::PluginError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find((dir / "broken.xml").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("MuJoCo cannot load"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

}  // namespace
