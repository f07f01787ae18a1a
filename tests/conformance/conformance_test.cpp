// The engine conformance suite (issue 6 §4): one source, registered once per physics plugin
// (`onsac_conformance_test --engine mujoco|bullet|ode [--plugin-dir DIR]`, as gz-physics'
// common_test does). The engine is loaded by name through the plugin host with its default
// [env.engine] parameters, so the suite tests exactly what a user gets; `--set
// env.engine.<key>=<value>` (as on the onsac command line) tries another calibration.
//
// Every reference is computed independently of the engine under test: analytically (free fall,
// pendulum period and energy, joint limits, rest) or with MuJoCo called directly through its C API
// (initial accelerations, the zero-action Hopper). The models are in tests/conformance/models/.
//
// Each check has one bound for every engine. An engine that cannot meet a bound because of a
// physical modelling difference gets a per-engine allowance in kAllowances below (with its
// measured value and the reason), listed in docs/engines.md; bounds are never loosened for all.
// Every check prints one line "CONFORMANCE <engine> <check> measured=<x> bound=<b>" (the source
// of the table in docs/engines.md).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <onsac/config/document.hpp>
#include <onsac/config/plugin_params.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/physics.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace {

namespace fs = std::filesystem;
using std::numbers::pi;

// ---- command line ----------------------------------------------------------------------------

struct Options {
  std::string engine = "mujoco";
  std::vector<fs::path> plugin_dirs;   // empty: the default search path
  std::vector<std::string> overrides;  // --set assignments
};
Options& options() {
  static Options o;
  return o;
}

// ---- per-engine allowances -------------------------------------------------------------------

// A check an engine cannot pass at the common bound because of a modelling difference it cannot
// avoid. `bound` replaces the common bound for that engine only; the comment gives the measured
// value and the command (ctest -R Conformance.<engine>. -V). Mirrored in docs/engines.md.
struct Allowance {
  std::string_view engine;
  std::string_view check;
  double bound;
  std::string_view why;
};
const std::vector<Allowance> kAllowances = {};

double bound_for(std::string_view check, double common) {
  for (const Allowance& a : kAllowances) {
    if (a.engine == options().engine && a.check == check) {
      std::printf("ALLOWANCE %s %s bound=%.6g (common %.6g): %s\n", options().engine.c_str(),
                  std::string(check).c_str(), a.bound, common, std::string(a.why).c_str());
      return a.bound;
    }
  }
  return common;
}

// Checks measured <= bound (the engine's allowance if it has one) and prints the conformance line.
void expect_within(std::string_view check, double measured, double common_bound) {
  const double bound = bound_for(check, common_bound);
  std::printf("CONFORMANCE %s %s measured=%.9g bound=%.9g\n", options().engine.c_str(),
              std::string(check).c_str(), measured, bound);
  EXPECT_LE(measured, bound) << options().engine << ": " << check;
}

// ---- loading ---------------------------------------------------------------------------------

fs::path source_dir() {
  const char* s = std::getenv("ONSAC_SOURCE_DIR");
  return s ? fs::path(s) : fs::path(".");
}
fs::path model(std::string_view name) {
  return source_dir() / "tests" / "conformance" / "models" / name;
}

const onsac::host::PluginRegistry& registry() {
  static const onsac::host::PluginRegistry r = [] {
    if (options().plugin_dirs.empty())
      return onsac::host::PluginRegistry(onsac::host::search_path());
    std::vector<onsac::host::SearchDir> dirs;
    for (const auto& d : options().plugin_dirs) dirs.push_back({d, "--plugin-dir"});
    return onsac::host::PluginRegistry(dirs);
  }();
  return r;
}

// The [env] configuration of the run: the engine, its [env.engine] table (defaults plus --set)
// and the Hopper-v5 task without reset noise.
const onsac::env::EnvConfig& env_config() {
  static const onsac::env::EnvConfig cfg = [] {
    setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
    auto doc = onsac::config::Document::parse("[env]\nplugin = \"" + options().engine +
                                                  "\"\n[env.task]\nid = \"Hopper-v5\"\n"
                                                  "reset_noise_scale = 0.0\n",
                                              "conformance.toml");
    doc.apply_overrides(options().overrides);
    return onsac::env::read_env_config(doc);
  }();
  return cfg;
}

// The engine under test, loaded through the host with the [env.engine] parameters.
std::shared_ptr<onsac::Physics> load(const fs::path& xml) {
  const auto& plugin = registry().find(ONSAC_PLUGIN_ENVIRONMENT, options().engine);
  const auto params = onsac::config::resolve_params(env_config().engine, plugin.params.data(),
                                                    plugin.params.size(), options().engine);
  const std::string path = xml.string();
  onsac_create_request request{};
  request.params = params.data();
  request.param_count = params.size();
  request.path = path.c_str();
  return onsac::host::create<onsac::Physics>(plugin, request);
}

// MuJoCo itself, for the references that need a simulator.
struct Mujoco {
  explicit Mujoco(const fs::path& xml) {
    char error[1000] = "";
    m = mj_loadXML(xml.string().c_str(), nullptr, error, sizeof(error));
    if (!m) throw std::runtime_error("MuJoCo cannot load " + xml.string() + ": " + error);
    d = mj_makeData(m);
  }
  ~Mujoco() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Mujoco(const Mujoco&) = delete;
  Mujoco& operator=(const Mujoco&) = delete;
  int joint(const char* name) const { return mj_name2id(m, mjOBJ_JOINT, name); }
  mjModel* m = nullptr;
  mjData* d = nullptr;
};

// State helpers on the engine under test.
struct State {
  explicit State(const onsac::Physics& p)
      : q(static_cast<std::size_t>(p.info().nq)), v(static_cast<std::size_t>(p.info().nv)) {}
  void read(const onsac::Physics& p) {
    p.qpos(q.data());
    p.qvel(v.data());
  }
  std::vector<double> q, v;
};

std::int32_t joint(const onsac::Physics& p, const char* name) {
  const std::int32_t j = p.joint_index(name);
  EXPECT_GE(j, 0) << "the engine does not report joint '" << name << "'";
  return j;
}

// ---- physical constants of the models (from the XML files, not from any engine) ---------------

constexpr double kG = 9.81;
constexpr double kDensity = 1000.0;

// Mass and moment of inertia about a transverse axis through the centre, of a capsule of radius r
// whose cylinder is `length` long (hemispherical caps: each of mass m_s/2 with its centre 3r/8
// from the flat face, 83/320 m r^2 about its own centre).
struct Inertia {
  double mass, transverse;
};
Inertia capsule(double r, double length) {
  const double mc = kDensity * pi * r * r * length;
  const double ms = kDensity * 4.0 / 3.0 * pi * r * r * r;
  return {mc + ms, mc * (3 * r * r + length * length) / 12.0 +
                       ms * (0.4 * r * r + length * length / 4.0 + 3.0 * length * r / 8.0)};
}
Inertia sphere(double r) {
  const double m = kDensity * 4.0 / 3.0 * pi * r * r * r;
  return {m, 0.4 * m * r * r};
}

// pendulum.xml: rod capsule r 0.02 from the pivot to 0.5 m below it, sphere bob r 0.05 at its end
// (MuJoCo and the test both add overlapping geoms' masses).
struct Pendulum {
  double inertia;  // about the pivot axis
  double mgd;      // m * g * (distance from the pivot to the centre of mass)
};
Pendulum pendulum_constants() {
  const Inertia rod = capsule(0.02, 0.5), bob = sphere(0.05);
  const double inertia =
      rod.transverse + rod.mass * 0.25 * 0.25 + bob.transverse + bob.mass * 0.5 * 0.5;
  return {inertia, kG * (rod.mass * 0.25 + bob.mass * 0.5)};
}

// ---- the tests -------------------------------------------------------------------------------

// A free body under gravity alone: x(t) = x0 + vx t, v(t) = v0 - g t exactly for any integrator
// with constant acceleration; z(t) = z0 + v0 t - g t^2/2 up to the first-order integrators'
// discretisation term: semi-implicit Euler gives exactly z_analytic - g h t/2 (explicit Euler
// + g h t/2, RK4 0). The bound on z is that term, g h t / 2, plus 1e-9 m.
TEST(FreeFall, SphereAndBoxFollowTheParabola) {
  auto p = load(model("free_fall.xml"));
  const double h = p->info().timestep;
  ASSERT_DOUBLE_EQ(h, 0.002);
  ASSERT_DOUBLE_EQ(p->info().gravity[2], -kG);
  State s(*p);
  std::vector<double> q0(s.q.size()), v0(s.v.size(), 0.0);
  p->initial_qpos(q0.data());
  const std::int32_t ball = joint(*p, "ball_free"), brick = joint(*p, "brick_free");
  ASSERT_TRUE(ball >= 0 && brick >= 0);
  const std::int32_t bodies[] = {ball, brick};
  const double init_v[2][3] = {{0.3, -0.2, 1.5}, {-0.4, 0.1, 3.0}};
  for (int b = 0; b < 2; ++b) {
    ASSERT_EQ(p->joint_type(bodies[b]), onsac::JointType::kFree);
    for (int k = 0; k < 3; ++k) {
      v0[static_cast<std::size_t>(p->joint_dof_address(bodies[b]) + k)] = init_v[b][k];
    }
  }
  p->reset(q0.data(), v0.data());
  double worst_z = 0.0, worst_z_ratio = 0.0, worst_linear = 0.0, worst_rest = 0.0;
  const int n = 500;  // 1 s
  for (int i = 1; i <= n; ++i) {
    ASSERT_TRUE(p->step(1));
    const double t = i * h;
    s.read(*p);
    for (int b = 0; b < 2; ++b) {
      const auto qa = static_cast<std::size_t>(p->joint_qpos_address(bodies[b]));
      const auto va = static_cast<std::size_t>(p->joint_dof_address(bodies[b]));
      const double* x0 = &q0[qa];
      const double* u = init_v[b];
      const double z_exact = x0[2] + u[2] * t - 0.5 * kG * t * t;
      const double z_err = std::fabs(s.q[qa + 2] - z_exact);
      worst_z = std::max(worst_z, z_err);
      worst_z_ratio = std::max(worst_z_ratio, z_err / (0.5 * kG * h * t + 1e-9));
      worst_linear =
          std::max({worst_linear, std::fabs(s.q[qa] - (x0[0] + u[0] * t)),
                    std::fabs(s.q[qa + 1] - (x0[1] + u[1] * t)), std::fabs(s.v[va] - u[0]),
                    std::fabs(s.v[va + 1] - u[1]), std::fabs(s.v[va + 2] - (u[2] - kG * t))});
      // No torque: orientation and (zero) angular velocity are unchanged.
      for (int k = 0; k < 4; ++k)
        worst_rest = std::max(worst_rest, std::fabs(s.q[qa + 3 + k] - x0[3 + k]));
      for (int k = 3; k < 6; ++k) worst_rest = std::max(worst_rest, std::fabs(s.v[va + k]));
    }
  }
  EXPECT_NEAR(p->time(), n * h, 1e-9);
  std::printf(
      "free fall: max |z - z_analytic| = %.6g m over 1 s (first-order term g h t/2 = %.6g)\n",
      worst_z, 0.5 * kG * h * 1.0);
  expect_within("free_fall.z_error_over_first_order_term", worst_z_ratio, 1.0);
  expect_within("free_fall.xy_and_velocity_error", worst_linear, 1e-9);
  expect_within("free_fall.rotation_error", worst_rest, 1e-9);
}

// Small oscillations of the compound pendulum: T0 = 2 pi sqrt(I / (m g d)), I about the pivot
// from the geometry, times (1 + theta0^2/16) for the finite amplitude (1e-2 rad: +6e-6). The
// bound, 2e-4 relative, covers the symplectic-Euler frequency error (omega h)^2/24 = 8e-7, the
// next amplitude term (1e-10) and the linear interpolation of the zero crossings (< 1e-5).
TEST(Pendulum, SmallAnglePeriodMatchesCompoundInertia) {
  auto p = load(model("pendulum.xml"));
  const Pendulum c = pendulum_constants();
  const double theta0 = 0.01;
  const double period = 2 * pi * std::sqrt(c.inertia / c.mgd) * (1 + theta0 * theta0 / 16);
  const std::int32_t j = joint(*p, "swing");
  ASSERT_GE(j, 0);
  State s(*p);
  std::vector<double> q(s.q.size(), 0.0), v(s.v.size(), 0.0);
  p->initial_qpos(q.data());
  q[static_cast<std::size_t>(p->joint_qpos_address(j))] = theta0;
  p->reset(q.data(), v.data());
  const auto qa = static_cast<std::size_t>(p->joint_qpos_address(j));
  std::vector<double> crossings;  // times where theta changes sign
  double prev = theta0, prev_t = 0.0;
  while (p->time() < 10.5 * period) {
    ASSERT_TRUE(p->step(1));
    s.read(*p);
    const double theta = s.q[qa], t = p->time();
    if ((prev > 0) != (theta > 0))
      crossings.push_back(prev_t + (t - prev_t) * prev / (prev - theta));
    prev = theta;
    prev_t = t;
  }
  ASSERT_GE(crossings.size(), 20u);
  const double measured =
      2 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  std::printf("pendulum: period %.9f s, analytic %.9f s\n", measured, period);
  expect_within("pendulum.period_relative_error", std::fabs(measured / period - 1), 2e-4);
}

// A frictionless, undamped pendulum released at 1.2 rad, 20 s (about 14 swings). E = I w^2/2 -
// m g d cos(theta) with I and m g d from the geometry. Two bounds, in units of m g d:
// - secular drift: E interpolated to the turning points (where w crosses 0, so the first-order
//   oscillation below vanishes) must stay within 1e-5 of E(0) over the run; an engine that
//   dissipates or gains energy shows here;
// - band: a first-order symplectic integrator conserves a modified energy E + O(h w dV/dtheta),
//   so |E(t) - E(0)| oscillates with amplitude (h/2) max |w sin(theta)| (along the exact motion:
//   w^2 = 2 m g d (cos(theta) - cos(theta0)) / I); the bound is that plus 10 % for the
//   higher-order terms. An explicit (non-symplectic) or less accurate integrator exceeds it.
TEST(Pendulum, EnergyOfAFrictionlessPendulumDoesNotDrift) {
  auto p = load(model("pendulum.xml"));
  const Pendulum c = pendulum_constants();
  const double h = p->info().timestep, theta0 = 1.2;
  const std::int32_t j = joint(*p, "swing");
  ASSERT_GE(j, 0);
  State s(*p);
  std::vector<double> q(s.q.size(), 0.0), v(s.v.size(), 0.0);
  p->initial_qpos(q.data());
  const auto qa = static_cast<std::size_t>(p->joint_qpos_address(j));
  const auto va = static_cast<std::size_t>(p->joint_dof_address(j));
  q[qa] = theta0;
  p->reset(q.data(), v.data());
  auto energy = [&](double theta, double w) {
    return 0.5 * c.inertia * w * w - c.mgd * std::cos(theta);
  };
  const double e0 = energy(theta0, 0.0);
  double max_w_sin = 0.0;  // max |w sin(theta)| along the exact motion, on a fine grid
  for (int k = 0; k <= 100000; ++k) {
    const double theta = theta0 * k / 100000.0;
    const double w = std::sqrt(2 * c.mgd * (std::cos(theta) - std::cos(theta0)) / c.inertia);
    max_w_sin = std::max(max_w_sin, w * std::sin(theta));
  }
  double band = 0.0, drift = 0.0, prev_w = 0.0, prev_e = e0;
  int turns = 0;
  while (p->time() < 20.0) {
    ASSERT_TRUE(p->step(1));
    s.read(*p);
    const double w = s.v[va], e = energy(s.q[qa], w);
    band = std::max(band, std::fabs(e - e0) / c.mgd);
    if (prev_w != 0.0 && (prev_w > 0) != (w > 0)) {  // w crossed 0 between the two steps
      const double e_turn = prev_e + (e - prev_e) * prev_w / (prev_w - w);
      drift = std::max(drift, std::fabs(e_turn - e0) / c.mgd);
      ++turns;
    }
    prev_w = w;
    prev_e = e;
  }
  ASSERT_GE(turns, 20);
  std::printf("pendulum energy: %d turning points, max |w sin(theta)| %.4f rad/s\n", turns,
              max_w_sin);
  expect_within("pendulum.energy_drift_at_turning_points", drift, 1e-5);
  expect_within("pendulum.energy_band", band, 1.1 * 0.5 * h * max_w_sin);
}

// Constant torque drives a hinge and a slide into their limits from 0.1 rad / 0.05 m away, and
// holds them there for 1.5 s; then the same towards the lower limits. Checked: the largest
// excursion beyond a limit (impact included), the mean distance from the limit over the last
// 0.5 s (held at the limit, not stopped short nor pushed through), and that it got there.
// Bounds: 0.03 rad / 0.01 m beyond the limit at impact (arrival speeds 2.8 rad/s and 0.9 m/s),
// 0.005 rad / 0.002 m from the limit while held.
TEST(JointLimits, HoldUnderConstantTorque) {
  auto p = load(model("limits.xml"));
  const std::int32_t hinge = joint(*p, "arm_hinge"), slide = joint(*p, "sled_slide");
  ASSERT_TRUE(hinge >= 0 && slide >= 0);
  const auto hq = static_cast<std::size_t>(p->joint_qpos_address(hinge));
  const auto sq = static_cast<std::size_t>(p->joint_qpos_address(slide));
  const double h_lo = -0.5, h_hi = 0.5, s_lo = -0.1, s_hi = 0.2;
  State s(*p);
  std::vector<double> ctrl(static_cast<std::size_t>(p->info().nu));
  ASSERT_EQ(ctrl.size(), 2u);
  double excess_hinge = 0.0, excess_slide = 0.0, held_hinge = 0.0, held_slide = 0.0;
  for (int dir : {1, -1}) {
    std::vector<double> q(s.q.size(), 0.0), v(s.v.size(), 0.0);
    p->initial_qpos(q.data());
    q[hq] = dir > 0 ? h_hi - 0.1 : h_lo + 0.1;
    q[sq] = dir > 0 ? s_hi - 0.05 : s_lo + 0.05;
    p->reset(q.data(), v.data());
    for (std::size_t a = 0; a < ctrl.size(); ++a) ctrl[a] = dir * 1.0;
    p->set_controls(ctrl.data());
    const double lim_h = dir > 0 ? h_hi : h_lo, lim_s = dir > 0 ? s_hi : s_lo;
    double sum_h = 0.0, sum_s = 0.0;
    int held = 0;
    while (p->time() < 1.5 - 1e-9) {
      ASSERT_TRUE(p->step(1));
      s.read(*p);
      excess_hinge = std::max(excess_hinge, dir * (s.q[hq] - lim_h));
      excess_slide = std::max(excess_slide, dir * (s.q[sq] - lim_s));
      if (p->time() > 1.0) {
        sum_h += std::fabs(s.q[hq] - lim_h);
        sum_s += std::fabs(s.q[sq] - lim_s);
        ++held;
      }
    }
    held_hinge = std::max(held_hinge, sum_h / held);
    held_slide = std::max(held_slide, sum_s / held);
  }
  expect_within("limits.hinge_beyond_limit_rad", excess_hinge, 0.03);
  expect_within("limits.slide_beyond_limit_m", excess_slide, 0.01);
  expect_within("limits.hinge_held_from_limit_rad", held_hinge, 0.005);
  expect_within("limits.slide_held_from_limit_m", held_slide, 0.002);
}

// limits.xml: the hinge's inertia about its axis (box 0.4 x 0.06 x 0.06 m centred 0.2 m out) plus
// its armature, and the sled's mass (0.2 x 0.2 x 0.1 m) plus its armature.
double arm_inertia() {
  const double m = kDensity * 0.4 * 0.06 * 0.06;
  return m * (0.4 * 0.4 + 0.06 * 0.06) / 12.0 + m * 0.2 * 0.2 + 0.05;
}
double sled_inertia() { return kDensity * 0.2 * 0.2 * 0.1 + 2.0; }

// A limit pushes only: a joint held at a limit by a torque and then given the opposite torque, or
// reset exactly at a limit (as the Hopper's thigh and knee are at qpos0) with a torque away from
// it, leaves the limit as a free joint would. The time to travel from the start to the middle of
// the range (0.5 rad / 0.15 m) must be sqrt(2 d / a), a = gear * ctrl / (inertia + armature)
// from the geometry, within one model timestep h (semi-implicit Euler arrives h/2 early; a
// joint that sticks to its limit for a step, or ignores its armature, is later than that).
TEST(JointLimits, ReleaseWhenTheTorqueReverses) {
  auto p = load(model("limits.xml"));
  const std::int32_t hinge = joint(*p, "arm_hinge"), slide = joint(*p, "sled_slide");
  ASSERT_TRUE(hinge >= 0 && slide >= 0);
  const auto hq = static_cast<std::size_t>(p->joint_qpos_address(hinge));
  const auto sq = static_cast<std::size_t>(p->joint_qpos_address(slide));
  State s(*p);
  std::vector<double> ctrl(static_cast<std::size_t>(p->info().nu));
  double worst = 0.0;
  // dir: the limit the joints start at (+1 upper, -1 lower); held: pushed there for 0.5 s first.
  for (const auto& [dir, held] : {std::pair{1, true}, {-1, true}, {1, false}, {-1, false}}) {
    std::vector<double> q(s.q.size(), 0.0), v(s.v.size(), 0.0);
    p->initial_qpos(q.data());
    if (held) {
      q[hq] = dir > 0 ? 0.45 : -0.45;
      q[sq] = dir > 0 ? 0.15 : -0.05;
    } else {
      q[hq] = dir > 0 ? 0.5 : -0.5;
      q[sq] = dir > 0 ? 0.2 : -0.1;
    }
    p->reset(q.data(), v.data());
    if (held) {
      std::fill(ctrl.begin(), ctrl.end(), dir * 1.0);
      p->set_controls(ctrl.data());
      ASSERT_TRUE(p->step(250));  // 0.5 s: at the limit, at rest
    }
    s.read(*p);
    const double t0 = p->time(), start_h = s.q[hq], start_s = s.q[sq];
    const double target_h = 0.0, target_s = 0.05;
    std::fill(ctrl.begin(), ctrl.end(), -dir * 1.0);
    p->set_controls(ctrl.data());
    double t_h = -1.0, t_s = -1.0, prev_h = start_h, prev_s = start_s, prev_t = t0;
    while ((t_h < 0 || t_s < 0) && p->time() < t0 + 2.0) {
      ASSERT_TRUE(p->step(1));
      s.read(*p);
      const double t = p->time();
      auto crossing = [&](double prev, double now, double target) {
        return prev_t + (t - prev_t) * (prev - target) / (prev - now);
      };
      if (t_h < 0 && dir * (s.q[hq] - target_h) <= 0) t_h = crossing(prev_h, s.q[hq], target_h);
      if (t_s < 0 && dir * (s.q[sq] - target_s) <= 0) t_s = crossing(prev_s, s.q[sq], target_s);
      prev_h = s.q[hq];
      prev_s = s.q[sq];
      prev_t = t;
    }
    ASSERT_GE(t_h, 0.0) << "the hinge never left its limit";
    ASSERT_GE(t_s, 0.0) << "the slide never left its limit";
    const double expect_h = std::sqrt(2 * std::fabs(start_h - target_h) * arm_inertia() / 5.0);
    const double expect_s = std::sqrt(2 * std::fabs(start_s - target_s) * sled_inertia() / 50.0);
    std::printf(
        "release (%s limit, %s): hinge %.5f s (analytic %.5f), slide %.5f s "
        "(analytic %.5f)\n",
        dir > 0 ? "upper" : "lower", held ? "held" : "reset there", t_h - t0, expect_h, t_s - t0,
        expect_s);
    worst = std::max({worst, std::fabs(t_h - t0 - expect_h), std::fabs(t_s - t0 - expect_s)});
  }
  expect_within("limits.release_time_error_s", worst, p->info().timestep);
}

// From rest, one substep of h: qvel / h is the initial acceleration M^-1 gear clamp(ctrl) (no
// velocity yet, so no Coriolis or damping terms), compared with MuJoCo's qacc after mj_forward
// on the same file: 1 % of each component. Controls inside and outside ctrlrange; the actuators
// are listed elbow first in the file, so an engine must map them by the joint they drive.
TEST(Actuators, InitialAccelerationIsGearTimesClampedControl) {
  const fs::path xml = model("arm.xml");
  auto p = load(xml);
  Mujoco ref(xml);
  const double h = p->info().timestep;
  ASSERT_EQ(p->info().nu, 2);
  ASSERT_EQ(ref.m->nu, 2);
  const char* names[] = {"shoulder", "elbow"};
  // Engine actuator index and MuJoCo actuator index of each joint's motor.
  int engine_act[2] = {-1, -1}, ref_act[2] = {-1, -1}, ref_dof[2], dof[2];
  for (int k = 0; k < 2; ++k) {
    const std::int32_t j = joint(*p, names[k]);
    ASSERT_GE(j, 0);
    dof[k] = p->joint_dof_address(j);
    for (std::int32_t a = 0; a < p->info().nu; ++a)
      if (p->actuator_joint(a) == j) engine_act[k] = a;
    const int rj = ref.joint(names[k]);
    ref_dof[k] = ref.m->jnt_dofadr[rj];
    for (int a = 0; a < ref.m->nu; ++a)
      if (ref.m->actuator_trnid[2 * a] == rj) ref_act[k] = a;
    ASSERT_GE(engine_act[k], 0) << "no actuator drives " << names[k];
  }
  const double cases[][2] = {{0.6, -0.3}, {0.9, 0.2}, {-2.5, 0.4}, {1.7, -3.0}, {-0.4, 1.0}};
  double worst = 0.0;
  State s(*p);
  std::vector<double> q0(s.q.size()), zero(s.v.size(), 0.0), ctrl(2), back(2);
  p->initial_qpos(q0.data());
  for (const auto& c : cases) {  // c = {shoulder ctrl, elbow ctrl}
    p->reset(q0.data(), zero.data());
    for (int k = 0; k < 2; ++k) ctrl[static_cast<std::size_t>(engine_act[k])] = c[k];
    p->set_controls(ctrl.data());
    p->controls(back.data());
    EXPECT_EQ(back, ctrl) << "controls() must return the raw (unclamped) values";
    ASSERT_TRUE(p->step(1));
    s.read(*p);
    mj_resetData(ref.m, ref.d);
    for (int k = 0; k < 2; ++k) ref.d->ctrl[ref_act[k]] = c[k];
    mj_forward(ref.m, ref.d);
    for (int k = 0; k < 2; ++k) {
      const double expected = ref.d->qacc[ref_dof[k]];
      const double measured = s.v[static_cast<std::size_t>(dof[k])] / h;
      ASSERT_GT(std::fabs(expected), 1.0);  // the cases are chosen so that no component is ~0
      std::printf("ctrl (%g, %g) %s: qacc %.6f, MuJoCo %.6f\n", c[0], c[1], names[k], measured,
                  expected);
      worst = std::max(worst, std::fabs(measured / expected - 1));
    }
  }
  expect_within("actuators.initial_acceleration_relative_error", worst, 0.01);
}

// A 24 kg box placed exactly on the plane must stay put: over 3 s, the largest displacement of
// its centre from where it started (1 mm: MuJoCo's soft contact lets it sink 0.2 mm) and its
// largest tilt (1e-3 rad); after the first 0.5 s (settling into the contact), the largest
// displacement from its pose at 0.5 s (creep, 0.1 mm) and its largest speed (1 mm/s linear,
// 0.01 rad/s angular).
TEST(BoxAtRest, StaysAtRestOnThePlane) {
  auto p = load(model("box_rest.xml"));
  const std::int32_t j = joint(*p, "box_free");
  ASSERT_GE(j, 0);
  const auto qa = static_cast<std::size_t>(p->joint_qpos_address(j));
  const auto va = static_cast<std::size_t>(p->joint_dof_address(j));
  State s(*p);
  std::vector<double> q0(s.q.size()), zero(s.v.size(), 0.0);
  p->initial_qpos(q0.data());
  ASSERT_DOUBLE_EQ(q0[qa + 2], 0.1);
  p->reset(q0.data(), zero.data());
  double moved = 0.0, tilt = 0.0, creep = 0.0, speed = 0.0, spin = 0.0;
  std::vector<double> settled;
  while (p->time() < 3.0 - 1e-9) {
    ASSERT_TRUE(p->step(1));
    s.read(*p);
    const double dx = s.q[qa] - q0[qa], dy = s.q[qa + 1] - q0[qa + 1],
                 dz = s.q[qa + 2] - q0[qa + 2];
    moved = std::max(moved, std::sqrt(dx * dx + dy * dy + dz * dz));
    // Angle of the rotation from the initial (identity) orientation: 2 acos |w|.
    const double w = std::min(1.0, std::fabs(s.q[qa + 3]));
    tilt = std::max(tilt, 2 * std::acos(w));
    if (p->time() > 0.5) {
      if (settled.empty())
        settled.assign(s.q.begin() + static_cast<std::ptrdiff_t>(qa),
                       s.q.begin() + static_cast<std::ptrdiff_t>(qa + 3));
      creep = std::max(creep, std::hypot(s.q[qa] - settled[0], s.q[qa + 1] - settled[1],
                                         s.q[qa + 2] - settled[2]));
      speed = std::max(speed, std::hypot(s.v[va], s.v[va + 1], s.v[va + 2]));
      spin = std::max(spin, std::hypot(s.v[va + 3], s.v[va + 4], s.v[va + 5]));
    }
  }
  expect_within("box_rest.displacement_m", moved, 1e-3);
  expect_within("box_rest.tilt_rad", tilt, 1e-3);
  expect_within("box_rest.creep_after_settling_m", creep, 1e-4);
  expect_within("box_rest.speed_after_settling_m_per_s", speed, 1e-3);
  expect_within("box_rest.spin_after_settling_rad_per_s", spin, 1e-2);
}

// Gymnasium's Hopper-v5 is_healthy (spec §4.2), written here from the spec for the reference.
bool hopper_healthy(const double* qpos, const double* qvel) {
  for (int i = 2; i < 6; ++i)
    if (!(-100 < qpos[i] && qpos[i] < 100)) return false;
  for (int i = 0; i < 6; ++i)
    if (!(-100 < qvel[i] && qvel[i] < 100)) return false;
  return 0.7 < qpos[1] && -0.2 < qpos[2] && qpos[2] < 0.2;
}

// The real Hopper-v5 task on the engine (make_env, reset_noise_scale 0, zero actions) falls and
// terminates; the step count must be within 20 % of MuJoCo's, computed here by stepping MuJoCo
// on sims/hopper.xml from qpos0 (4 substeps per env step) with Gymnasium's termination.
TEST(Hopper, ZeroActionFallTerminatesLikeMujoco) {
  const fs::path xml = source_dir() / "sims" / "hopper.xml";
  int ref_steps = 0;
  double ref_q[6];
  {
    Mujoco ref(xml);
    mj_resetData(ref.m, ref.d);
    mj_forward(ref.m, ref.d);
    while (ref_steps < 1000) {
      for (int k = 0; k < 4; ++k) mj_step(ref.m, ref.d);
      ++ref_steps;
      if (!hopper_healthy(ref.d->qpos, ref.d->qvel)) break;
    }
    std::copy(ref.d->qpos, ref.d->qpos + 6, ref_q);
  }
  ASSERT_LT(ref_steps, 1000) << "MuJoCo's zero-action Hopper did not fall";
  auto env = onsac::env::make_env(env_config(), registry(), 0);
  std::vector<double> obs(env->observation_size()), action(env->action_size(), 0.0);
  env->reset(obs);
  int steps = 0;
  bool terminated = false;
  while (!terminated && steps < 1000) {
    terminated = env->step(action, obs).terminated;
    ++steps;
  }
  std::vector<double> q(static_cast<std::size_t>(env->physics().info().nq));
  env->physics().qpos(q.data());
  std::printf("hopper: terminated after %d steps (MuJoCo %d)\n", steps, ref_steps);
  std::printf(
      "  at termination: rootz %.4f rooty %.4f thigh %.4f leg %.4f foot %.4f"
      " (MuJoCo: %.4f %.4f %.4f %.4f %.4f)\n",
      q[1], q[2], q[3], q[4], q[5], ref_q[1], ref_q[2], ref_q[3], ref_q[4], ref_q[5]);
  EXPECT_TRUE(terminated);
  expect_within("hopper.termination_step_relative_difference",
                std::fabs(steps - ref_steps) / static_cast<double>(ref_steps), 0.2);
  // The MuJoCo plugin is the reference engine itself: the same step, not only within 20 %.
  if (options().engine == "mujoco") {
    EXPECT_EQ(steps, ref_steps);
  }
}

}  // namespace

// `onsac_conformance_test [gtest flags] --engine NAME [--plugin-dir DIR]... [--set KEY=VALUE]...`
int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if ((a == "--engine" || a == "--plugin-dir" || a == "--set") && i + 1 < argc) {
      if (a == "--engine") {
        options().engine = argv[++i];
      } else if (a == "--plugin-dir") {
        options().plugin_dirs.emplace_back(argv[++i]);
      } else {
        options().overrides.emplace_back(argv[++i]);
      }
    } else {
      std::fprintf(stderr,
                   "usage: %s [gtest flags] --engine NAME [--plugin-dir DIR]... "
                   "[--set env.engine.KEY=VALUE]...\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf("conformance suite: engine '%s'", options().engine.c_str());
  for (const auto& o : options().overrides) std::printf(" --set %s", o.c_str());
  std::printf("\n");
  return RUN_ALL_TESTS();
}
