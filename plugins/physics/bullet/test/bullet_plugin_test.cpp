// The bullet plugin as a user gets it: found and loaded by the plugin host, configured from TOML
// (configs/env/bullet/), driving the eight tasks exactly like the glue linked directly.
#include "bullet_physics.hpp"

#include <gtest/gtest.h>
#include <onsac/common/random.hpp>
#include <onsac/config/document.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/mjcf/model.hpp>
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

onsac::env::EnvConfig load_config(const std::string& task) {
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  return onsac::env::read_env_config(onsac::config::Document::load(
      source_dir() / "configs" / "env" / "bullet" / (task + ".toml")));
}

const char* const kTasks[] = {"inverted_pendulum",
                              "inverted_double_pendulum",
                              "swimmer",
                              "hopper",
                              "walker2d",
                              "half_cheetah",
                              "ant",
                              "humanoid"};

TEST(BulletPlugin, DescriptorCapabilitiesAndParameters) {
  const auto& p = registry().find(ONSAC_PLUGIN_ENVIRONMENT, "bullet");
  for (const char* c : {"cfrc_ext", "cinert", "cvel", "subtree_com", "qfrc_actuator"}) {
    EXPECT_TRUE(p.has_capability(c)) << c;
  }
  EXPECT_TRUE(p.has_capability("qfrc_constraint"));
  EXPECT_EQ(p.params.size(), 12u);
}

// Every task of configs/env/bullet/ binds on the plugin (no missing capability), steps with random
// actions, and equals the glue linked directly with the same options, bit for bit.
TEST(BulletPlugin, EveryTaskThroughThePluginMatchesTheLinkedGlue) {
  for (const char* task : kTasks) {
    const auto cfg = load_config(task);
    auto env = onsac::env::make_env(cfg, registry(), 3);
    onsac::bullet::Options o;  // the configs write the defaults out
    auto direct = std::make_unique<onsac::env::Env>(
        std::make_shared<onsac::bullet::BulletPhysics>(onsac::mjcf::load(cfg.model), o),
        onsac::env::make_task(cfg.task), 3);
    std::vector<double> a(env->observation_size()), b(a.size()), act(env->action_size());
    env->reset(a);
    direct->reset(b);
    ASSERT_EQ(a, b) << task;
    onsac::Rng rng(1);
    for (int t = 0; t < 30; ++t) {
      for (std::size_t i = 0; i < act.size(); ++i) act[i] = rng.uniform(-1.0, 1.0);
      const auto ra = env->step(act, a), rb = direct->step(act, b);
      ASSERT_EQ(a, b) << task << " step " << t;
      ASSERT_EQ(ra.reward, rb.reward);
      for (double x : a) ASSERT_TRUE(std::isfinite(x)) << task;
      if (ra.terminated) break;
    }
  }
}

// The task on the bullet plugin from its noise-free reset state, with these [env.engine] lines.
std::unique_ptr<onsac::env::Env> bullet_env(const std::string& task,
                                            const std::string& engine_lines) {
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  const auto cfg = onsac::env::read_env_config(
      onsac::config::Document::parse("[env]\nplugin = \"bullet\"\n[env.task]\nid = \"" + task +
                                         "\"\nreset_noise_scale = 0\n[env.engine]\n" + engine_lines,
                                     "test.toml"));
  return onsac::env::make_env(cfg, registry(), 0);
}

// The observation after 25 steps of a fixed action sequence (observation_after) of Hopper.
std::vector<double> rollout_with(const std::string& engine_lines) {
  return onsac::test::observation_after(*bullet_env("Hopper-v5", engine_lines));
}

TEST(BulletPlugin, EngineParametersAreCheckedAndUsed) {
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  auto error_of = [](const std::string& text) -> std::string {
    try {
      const auto cfg =
          onsac::env::read_env_config(onsac::config::Document::parse(text, "test.toml"));
      onsac::env::make_env(cfg, registry(), 0);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  const std::string head = "[env]\nplugin = \"bullet\"\ntask = \"Hopper-v5\"\n[env.engine]\n";
  EXPECT_EQ(error_of(head + "substeps = 2\n"), "");
  std::string e = error_of(head + "substeps = 0\n");
  EXPECT_NE(e.find("substeps"), std::string::npos) << e;
  e = error_of(head + "friction_combine = \"min\"\n");
  EXPECT_NE(e.find("friction_combine"), std::string::npos) << e;
  e = error_of(head + "erp3 = 0.1\n");
  EXPECT_NE(e.find("erp3"), std::string::npos) << e;
  // Used: each changes the trajectory against the defaults (4 substeps, 50 iterations),
  // and the same parameters give the same bits.
  const auto defaults = rollout_with("");
  EXPECT_EQ(rollout_with("substeps = 4\niterations = 50\n"), defaults);
  const auto two = rollout_with("substeps = 2\n");
  EXPECT_NE(two, defaults);
  EXPECT_EQ(rollout_with("substeps = 2\n"), two);
  EXPECT_NE(rollout_with("iterations = 2\n"), defaults);
}

// Two worlds with different engine options in one process (Bullet's contact callback is a
// process-wide function): each steps exactly as it does alone.
TEST(BulletPlugin, WorldsWithDifferentFrictionRulesCoexist) {
  const auto make = [](const std::string& rule) {
    return bullet_env("HalfCheetah-v5", "friction_combine = \"" + rule + "\"\n");
  };
  const int steps = 100;
  const auto alone_max = onsac::test::observation_after(*make("max"), steps);
  const auto alone_mul = onsac::test::observation_after(*make("multiply"), steps);
  ASSERT_NE(alone_max, alone_mul) << "the rule must matter for this test to mean anything";
  auto a = make("max");
  auto b = make("multiply");  // built last: a global rule would now be "multiply" for both
  std::vector<double> oa(a->observation_size()), ob(b->observation_size()), act(a->action_size());
  a->reset(oa);
  b->reset(ob);
  for (int t = 0; t < steps; ++t) {
    for (std::size_t i = 0; i < act.size(); ++i) act[i] = onsac::test::probe_action(t, i);
    a->step(act, oa);
    b->step(act, ob);
  }
  EXPECT_EQ(oa, alone_max);
  EXPECT_EQ(ob, alone_mul);
}

}  // namespace
