// [env.perturbation]: the scales reach the engine (against hand-scaled MuJoCo models), observation
// noise statistics, action-delay semantics, per-episode resampling from the seed, the defaults
// leaving the env bit-identical, and the config table.
#include "mujoco_physics.hpp"
#include "test_models.hpp"

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/env/perturbation.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using onsac::Rng;
using onsac::env::Env;
using onsac::env::Perturbation;
using onsac::env::ScaleRange;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `text` with every `from` replaced by `to`; fails the test if `from` is absent.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "the model no longer contains: " << from;
  while (at != std::string::npos) {
    text.replace(at, from.size(), to);
    at = text.find(from, at + to.size());
  }
  return text;
}

fs::path write_model(const std::string& name, const std::string& text) {
  const fs::path p = onsac::test::scratch_root("onsac_perturbation") / (name + ".xml");
  std::ofstream(p) << text;
  return p;
}

std::unique_ptr<Env> make_env(const std::string& id, const fs::path& xml, std::uint64_t seed) {
  auto physics = std::make_shared<onsac::mujoco::MujocoPhysics>(xml.string());
  return std::make_unique<Env>(physics, onsac::env::make_task(onsac::env::default_task_params(id)),
                               seed);
}

fs::path sims(const std::string& id) {
  const fs::path p = testmodels::model("sims", id);
  if (p.empty()) ADD_FAILURE() << "no sims model for " << id << " (set ONSAC_SOURCE_DIR)";
  return p;
}

// Everything an episode produced, for bitwise comparisons.
struct Trace {
  std::vector<double> obs, qpos, rewards, ctrl;
  std::vector<int> ends;
};

// Plays `episodes` episodes of at most `steps` steps with a deterministic action pattern.
Trace play(Env& env, int episodes, int steps) {
  Trace t;
  std::vector<double> obs(env.observation_size()), a(env.action_size());
  std::vector<double> q(static_cast<std::size_t>(env.physics().info().nq));
  std::vector<double> c(static_cast<std::size_t>(env.physics().info().nu));
  for (int e = 0; e < episodes; ++e) {
    env.reset(obs);
    t.obs.insert(t.obs.end(), obs.begin(), obs.end());
    for (int k = 0; k < steps; ++k) {
      for (std::size_t i = 0; i < a.size(); ++i) a[i] = 0.8 * std::sin(0.37 * k + 1.3 * i + e);
      const auto r = env.step(a, obs);
      env.physics().qpos(q.data());
      env.physics().controls(c.data());
      t.obs.insert(t.obs.end(), obs.begin(), obs.end());
      t.qpos.insert(t.qpos.end(), q.begin(), q.end());
      t.ctrl.insert(t.ctrl.end(), c.begin(), c.end());
      t.rewards.push_back(r.reward);
      if (r.terminated || r.truncated) {
        t.ends.push_back(k);
        break;
      }
    }
  }
  return t;
}

void expect_close(const std::vector<double>& a, const std::vector<double>& b, double tol,
                  const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]) / std::max(1.0, std::abs(b[i])));
  EXPECT_LE(worst, tol) << what;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

Perturbation with_scales(ScaleRange mass, ScaleRange friction, ScaleRange actuator) {
  Perturbation p;
  p.mass = mass;
  p.friction = friction;
  p.actuator = actuator;
  return p;
}

// ---- the scales reach the engine ----

TEST(PerturbationScales, ActuatorScaleEqualsAModelWithTwiceTheGear) {
  const fs::path xml = sims("InvertedPendulum-v5");
  const fs::path doubled =
      write_model("ip_gear", replaced(read_text(xml), "gear=\"100\"", "gear=\"200\""));
  auto scaled = make_env("InvertedPendulum-v5", xml, 5);
  scaled->set_perturbation(with_scales({}, {}, {2.0, 2.0}));
  auto hand = make_env("InvertedPendulum-v5", doubled, 5);
  auto nominal = make_env("InvertedPendulum-v5", xml, 5);
  const Trace a = play(*scaled, 3, 300), b = play(*hand, 3, 300), n = play(*nominal, 3, 300);
  // 100 * 2 is exact: the trajectories are the same bits.
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_GT(max_difference(a.qpos, n.qpos), 1e-3) << "the scale changed nothing";
  EXPECT_EQ(scaled->episode_scales().actuator, 2.0);
}

TEST(PerturbationScales, PendulumInitialAccelerationDoublesUnderActuatorScaleTwo) {
  // At rest, the generalised actuator force is gear * ctrl: twice the gear, twice the force, and
  // the cart's first velocity change (force-driven, nothing else acts at rest upright) about
  // doubles.
  const fs::path xml = sims("InvertedPendulum-v5");
  double force[2] = {0, 0}, dv[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    auto env = make_env("InvertedPendulum-v5", xml, 0);
    if (k == 1) env->set_perturbation(with_scales({}, {}, {2.0, 2.0}));
    std::vector<double> obs(4), a = {0.5};
    env->reset(obs);
    // Start exactly at rest (the reset noise is irrelevant to this check).
    const double q0[2] = {0, 0}, v0[2] = {0, 0};
    env->physics().reset(q0, v0);
    const auto id = env->physics().quantity("qfrc_actuator");
    ASSERT_GE(id, 0);
    env->physics().set_controls(a.data());
    env->physics().step(1);
    double qfrc[2], qvel[2];
    env->physics().read_quantity(id, qfrc);
    env->physics().qvel(qvel);
    force[k] = qfrc[0];
    dv[k] = qvel[0];
  }
  EXPECT_DOUBLE_EQ(force[1], 2 * force[0]);
  EXPECT_NEAR(dv[1] / dv[0], 2.0, 0.01);
}

TEST(PerturbationScales, MassScaleEqualsAModelAtTwiceTheDensity) {
  // Hopper's masses and inertias come from geom volumes at density 1000: density 2000 is the
  // hand-scaled model (x2 is exact in floating point). Contacts, damping and armature are as
  // loaded.
  const fs::path xml = sims("Hopper-v5");
  const fs::path heavy = write_model("hopper_mass", replaced(read_text(xml), "solref=\"0.02 1\"",
                                                             "solref=\"0.02 1\" density=\"2000\""));
  auto scaled = make_env("Hopper-v5", xml, 3);
  scaled->set_perturbation(with_scales({2.0, 2.0}, {}, {}));
  auto hand = make_env("Hopper-v5", heavy, 3);
  auto nominal = make_env("Hopper-v5", xml, 3);
  const Trace a = play(*scaled, 2, 150), b = play(*hand, 2, 150), n = play(*nominal, 2, 150);
  expect_close(a.qpos, b.qpos, 1e-9, "qpos");
  expect_close(a.rewards, b.rewards, 1e-9, "rewards");
  EXPECT_GT(max_difference(a.qpos, n.qpos), 1e-3) << "the scale changed nothing";
  for (int body = 1; body < scaled->physics().info().nbody; ++body)
    EXPECT_EQ(scaled->physics().body_mass(body), nominal->physics().body_mass(body))
        << "body_mass() reports the loaded model";
}

TEST(PerturbationScales, FrictionScaleEqualsAModelWithHalfTheFriction) {
  const fs::path xml = sims("Hopper-v5");
  std::string text = read_text(xml);
  // Every geom's (sliding, torsional, rolling) coefficients halved, written out in full.
  text = replaced(text, "solref=\"0.02 1\"", "solref=\"0.02 1\" friction=\"0.5 0.0025 0.00005\"");
  text = replaced(text, "<geom friction=\"0.9\"/>", "<geom friction=\"0.45 0.0025 0.00005\"/>");
  text = replaced(text, "friction=\"2\"/>", "friction=\"1 0.0025 0.00005\"/>");
  const fs::path slippery = write_model("hopper_friction", text);
  auto scaled = make_env("Hopper-v5", xml, 4);
  scaled->set_perturbation(with_scales({}, {0.5, 0.5}, {}));
  auto hand = make_env("Hopper-v5", slippery, 4);
  auto nominal = make_env("Hopper-v5", xml, 4);
  const Trace a = play(*scaled, 2, 200), b = play(*hand, 2, 200), n = play(*nominal, 2, 200);
  expect_close(a.qpos, b.qpos, 1e-9, "qpos");
  EXPECT_GT(max_difference(a.qpos, n.qpos), 1e-4) << "the scale changed nothing";
}

// ---- observation noise ----

TEST(PerturbationNoise, GaussianWithTheConfiguredStdAndTheTrueStateUntouched) {
  const fs::path xml = sims("Hopper-v5");
  auto noisy = make_env("Hopper-v5", xml, 9);
  Perturbation p;
  p.obs_noise = 0.1;
  noisy->set_perturbation(p);
  auto clean = make_env("Hopper-v5", xml, 9);
  const Trace a = play(*noisy, 20, 40), b = play(*clean, 20, 40);
  // The dynamics, rewards and terminations see the true state: same bits.
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.ends, b.ends);
  ASSERT_EQ(a.obs.size(), b.obs.size());
  const std::size_t n = a.obs.size(), dim = noisy->observation_size();
  ASSERT_GT(n, 2000u);
  double sum = 0, ss = 0, lag = 0, cross = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = a.obs[i] - b.obs[i];
    sum += d;
    ss += d * d;
    if (i + 1 < n) lag += d * (a.obs[i + 1] - b.obs[i + 1]);
    if (i + dim < n) cross += d * (a.obs[i + dim] - b.obs[i + dim]);
  }
  const double mean = sum / n, var = ss / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4 * 0.1 / std::sqrt(n));
  // The sample std of n normals has a relative std of about 1/sqrt(2n).
  EXPECT_NEAR(std::sqrt(var), 0.1, 4 * 0.1 / std::sqrt(2.0 * n));
  // Independent across dimensions and steps: correlations within 4 / sqrt(n).
  EXPECT_NEAR(lag / n / var, 0.0, 4 / std::sqrt(n));
  EXPECT_NEAR(cross / n / var, 0.0, 4 / std::sqrt(n));
}

TEST(PerturbationNoise, ReproducibleFromTheSeedAndDifferentAcrossSeeds) {
  const fs::path xml = sims("InvertedPendulum-v5");
  Perturbation p;
  p.obs_noise = 0.05;
  auto a = make_env("InvertedPendulum-v5", xml, 11);
  auto b = make_env("InvertedPendulum-v5", xml, 11);
  auto c = make_env("InvertedPendulum-v5", xml, 12);
  for (auto* e : {a.get(), b.get(), c.get()}) e->set_perturbation(p);
  const Trace ta = play(*a, 3, 50), tb = play(*b, 3, 50), tc = play(*c, 3, 50);
  EXPECT_EQ(ta.obs, tb.obs);
  EXPECT_NE(ta.obs, tc.obs);
}

// ---- action delay ----

TEST(PerturbationDelay, TheActionOfDStepsAgoIsAppliedZerosFirstAndTheFifoEmptiesAtReset) {
  const fs::path xml = sims("Hopper-v5");
  const int d = 3;
  auto delayed = make_env("Hopper-v5", xml, 2);
  Perturbation p;
  p.action_delay = d;
  delayed->set_perturbation(p);
  auto plain = make_env("Hopper-v5", xml, 2);
  std::vector<double> obs_d(delayed->observation_size()), obs_p(plain->observation_size());
  const std::size_t na = delayed->action_size();
  for (int episode = 0; episode < 2; ++episode) {
    delayed->reset(obs_d);
    plain->reset(obs_p);
    ASSERT_EQ(obs_d, obs_p);
    std::vector<std::vector<double>> given;
    for (int t = 0; t < 60; ++t) {
      std::vector<double> a(na);
      for (std::size_t i = 0; i < na; ++i) a[i] = 0.1 * (t + 1) + 0.01 * i + 0.5 * episode;
      given.push_back(a);
      const std::vector<double> expected =
          t >= d ? given[static_cast<std::size_t>(t - d)] : std::vector<double>(na, 0.0);
      const auto rd = delayed->step(a, obs_d);
      const auto rp = plain->step(expected, obs_p);
      std::vector<double> ctrl(na);
      delayed->physics().controls(ctrl.data());
      ASSERT_EQ(ctrl, expected) << "step " << t;
      ASSERT_EQ(obs_d, obs_p) << "step " << t;
      // ctrl_cost is computed from the applied action.
      ASSERT_EQ(rd.reward, rp.reward) << "step " << t;
      ASSERT_EQ(rd.terminated, rp.terminated);
      if (rp.terminated) break;
    }
  }
}

// ---- per-episode resampling ----

TEST(PerturbationRanges, ResampledEveryEpisodeInRangeAndReproducibleFromTheSeed) {
  const fs::path xml = sims("InvertedPendulum-v5");
  const Perturbation p = with_scales({0.5, 1.5}, {1.0, 1.0}, {0.8, 1.2});
  const auto scales_of = [&](std::uint64_t seed, int episodes) {
    auto env = make_env("InvertedPendulum-v5", xml, seed);
    env->set_perturbation(p);
    std::vector<double> obs(env->observation_size()), out;
    for (int e = 0; e < episodes; ++e) {
      env->reset(obs);
      out.push_back(env->episode_scales().mass);
      out.push_back(env->episode_scales().friction);
      out.push_back(env->episode_scales().actuator);
    }
    return out;
  };
  const auto a = scales_of(21, 400), b = scales_of(21, 400), c = scales_of(22, 400);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double mass_sum = 0, lo = 2, hi = 0;
  for (std::size_t e = 0; e < a.size(); e += 3) {
    EXPECT_GE(a[e], 0.5);
    EXPECT_LT(a[e], 1.5);
    EXPECT_EQ(a[e + 1], 1.0);  // fixed
    EXPECT_GE(a[e + 2], 0.8);
    EXPECT_LT(a[e + 2], 1.2);
    mass_sum += a[e];
    lo = std::min(lo, a[e]);
    hi = std::max(hi, a[e]);
  }
  // 400 uniforms on [0.5, 1.5): mean 1 +- 4 * 0.289 / 20, and they spread over the range.
  EXPECT_NEAR(mass_sum / 400, 1.0, 4 * 0.2887 / 20);
  EXPECT_LT(lo, 0.55);
  EXPECT_GT(hi, 1.45);
}

TEST(PerturbationRanges, InitialStatesAsUnperturbedAndResumableFromTheResetStream) {
  const fs::path xml = sims("InvertedPendulum-v5");
  Perturbation p = with_scales({0.5, 1.5}, {}, {0.5, 2.0});
  p.obs_noise = 0.01;
  auto perturbed = make_env("InvertedPendulum-v5", xml, 7);
  perturbed->set_perturbation(p);
  auto plain = make_env("InvertedPendulum-v5", xml, 7);
  std::vector<double> o(4), q1(2), q2(2);
  for (int e = 0; e < 5; ++e) {
    perturbed->reset(o);
    plain->reset(o);
    perturbed->physics().qpos(q1.data());
    plain->physics().qpos(q2.data());
    EXPECT_EQ(q1, q2) << "episode " << e << ": the perturbation advanced the reset stream";
  }
  // A checkpoint keeps Env::reset_rng(): a fresh env given that state continues the same way.
  auto resumed = make_env("InvertedPendulum-v5", xml, 999);
  resumed->set_perturbation(p);
  resumed->reset_rng().set_state(perturbed->reset_rng().state());
  const Trace a = play(*perturbed, 2, 100), b = play(*resumed, 2, 100);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(perturbed->episode_scales().mass, resumed->episode_scales().mass);
}

// ---- defaults ----

TEST(PerturbationDefaults, NoPerturbationIsBitIdenticalAndSwitchingBackRestoresTheModel) {
  const fs::path xml = sims("Hopper-v5");
  auto plain = make_env("Hopper-v5", xml, 13);
  auto defaults = make_env("Hopper-v5", xml, 13);
  defaults->set_perturbation(Perturbation{});
  EXPECT_FALSE(Perturbation{}.active());
  const Trace a = play(*plain, 3, 100), b = play(*defaults, 3, 100);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(plain->reset_rng(), defaults->reset_rng());

  // Perturbed for a while, then back to none: the loaded model again.
  Perturbation p = with_scales({1.7, 1.7}, {0.3, 0.3}, {0.6, 0.6});
  p.obs_noise = 0.2;
  p.action_delay = 2;
  auto back = make_env("Hopper-v5", xml, 13);
  back->set_perturbation(p);
  (void)play(*back, 2, 50);
  back->set_perturbation(Perturbation{});
  auto fresh = make_env("Hopper-v5", xml, 13);
  back->reset_rng().set_state(fresh->reset_rng().state());
  const Trace c = play(*back, 2, 100), f = play(*fresh, 2, 100);
  EXPECT_EQ(c.qpos, f.qpos);
  EXPECT_EQ(c.obs, f.obs);
  EXPECT_EQ(back->episode_scales().mass, 1.0);
}

TEST(PerturbationDefaults, InvalidValuesAreRejected) {
  auto env = make_env("InvertedPendulum-v5", sims("InvertedPendulum-v5"), 0);
  EXPECT_THROW(env->set_perturbation(with_scales({0.0, 0.0}, {}, {})), std::invalid_argument);
  EXPECT_THROW(env->set_perturbation(with_scales({}, {1.5, 0.5}, {})), std::invalid_argument);
  EXPECT_THROW(env->set_perturbation(with_scales({}, {}, {1.0, INFINITY})), std::invalid_argument);
  Perturbation p;
  p.obs_noise = -0.1;
  EXPECT_THROW(env->set_perturbation(p), std::invalid_argument);
  p = {};
  p.action_delay = -1;
  EXPECT_THROW(env->set_perturbation(p), std::invalid_argument);
}

// ---- [env.perturbation] ----

onsac::env::EnvConfig read(const std::string& text) {
  const auto doc = onsac::config::Document::parse(text, "test.toml");
  return onsac::env::read_env_config(doc);
}

TEST(PerturbationConfig, FixedValuesRangesAndTheResolvedTableRoundTrip) {
  const auto cfg = read(
      "[env]\ntask = \"Hopper-v5\"\n[env.perturbation]\nmass = 1.2\nfriction = [0.5, 1.5]\n"
      "actuator = 2\nobs_noise = 0.05\naction_delay = 3\n");
  const Perturbation& p = cfg.perturbation;
  EXPECT_EQ(p.mass, (ScaleRange{1.2, 1.2}));
  EXPECT_EQ(p.friction, (ScaleRange{0.5, 1.5}));
  EXPECT_EQ(p.actuator, (ScaleRange{2.0, 2.0}));
  EXPECT_EQ(p.obs_noise, 0.05);
  EXPECT_EQ(p.action_delay, 3);
  EXPECT_EQ(onsac::env::describe(p),
            "mass 1.2, friction [0.5, 1.5], actuator 2, obs_noise 0.05, action_delay 3");

  toml::table root, env;
  env.insert("task", "Hopper-v5");
  env.insert("perturbation", onsac::env::perturbation_table(p));
  root.insert("env", env);
  const std::string text = onsac::config::format_toml(root);
  EXPECT_EQ(read(text).perturbation, p) << text;

  const auto none = read("[env]\ntask = \"Hopper-v5\"\n");
  EXPECT_EQ(none.perturbation, Perturbation{});
  EXPECT_EQ(onsac::env::describe(none.perturbation), "none");
  // The long form of [env.task] reads the table too.
  const auto long_form =
      read("[env.task]\nid = \"Hopper-v5\"\n[env.perturbation]\naction_delay = 1\n");
  EXPECT_EQ(long_form.perturbation.action_delay, 1);
}

TEST(PerturbationConfig, ProblemsAreLocatedWithTheFix) {
  try {
    (void)read(
        "[env]\ntask = \"Hopper-v5\"\n[env.perturbation]\nmas = 1.2\nfriction = [1.5, 0.5]\n"
        "actuator = -1\nobs_noise = \"x\"\naction_delay = 1.5\n");
    FAIL() << "no error";
  } catch (const onsac::config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.toml:4:1: error: env.perturbation.mas: unknown key 'mas'"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("did you mean 'mass'?"), std::string::npos) << m;
    EXPECT_NE(m.find("test.toml:5:12: error: env.perturbation.friction"), std::string::npos) << m;
    EXPECT_NE(m.find("low > high"), std::string::npos) << m;
    EXPECT_NE(m.find("test.toml:6:12: error: env.perturbation.actuator"), std::string::npos) << m;
    EXPECT_NE(m.find("env.perturbation.obs_noise: expected a finite number >= 0"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("env.perturbation.action_delay: expected an integer"), std::string::npos) << m;
    EXPECT_EQ(e.diagnostics().size(), 5u) << m;
  }
}

}  // namespace
