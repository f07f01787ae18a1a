// The MuJoCo glue against raw MuJoCo: Gymnasium's step semantics (frame_skip mj_step, one
// mj_rnePostConstraint only when cfrc_ext was asked for, stale derived quantities), resets,
// lookups, the version check and load errors.
#include "mujoco_physics.hpp"

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string sims(const char* file) {
  const char* src = std::getenv("ONSAC_SOURCE_DIR");
  return (fs::path(src ? src : ".") / "sims" / file).string();
}

TEST(MujocoPhysics, VersionCheck) {
  EXPECT_EQ(onsac::mujoco::version_mismatch(222, 222), "");
  const std::string msg = onsac::mujoco::version_mismatch(222, 231);
  EXPECT_NE(msg.find("231"), std::string::npos) << msg;
  EXPECT_NE(msg.find("222"), std::string::npos) << msg;
  EXPECT_EQ(onsac::mujoco::version_mismatch(mjVERSION_HEADER, mj_version()), "");
}

TEST(MujocoPhysics, LoadErrorsCarryMujocosMessageAndTheFile) {
  const fs::path bad = onsac::test::scratch_root("onsac_bad_model") / "bad.xml";
  std::ofstream(bad) << "<mujoco><worldbody><body><geom type=\"sphere\" size=\"x\"/></body>"
                        "</worldbody></mujoco>\n";
  char err[1000] = "";
  mjModel* m = mj_loadXML(bad.c_str(), nullptr, err, sizeof err);
  ASSERT_EQ(m, nullptr);
  try {
    onsac::mujoco::MujocoPhysics p(bad.string());
    FAIL() << "loaded a bad model";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(err), std::string::npos) << msg << " / " << err;
  }
  fs::remove(bad);
  EXPECT_THROW(onsac::mujoco::MujocoPhysics("/nonexistent/model.xml"), std::runtime_error);
  onsac::mujoco::Options o;
  o.integrator = "Verlet";
  EXPECT_THROW(onsac::mujoco::MujocoPhysics(sims("hopper.xml"), o), std::runtime_error);
}

TEST(MujocoPhysics, LookupsByName) {
  onsac::mujoco::MujocoPhysics p(sims("ant.xml"));
  const auto& info = p.info();
  EXPECT_EQ(info.nq, 15);
  EXPECT_EQ(info.nv, 14);
  EXPECT_EQ(info.nu, 8);
  EXPECT_EQ(info.nbody, 14);
  const int root = p.joint_index("root");
  ASSERT_GE(root, 0);
  EXPECT_EQ(p.joint_type(root), onsac::JointType::kFree);
  EXPECT_EQ(p.joint_qpos_address(root), 0);
  const int hip4 = p.joint_index("hip_4");
  EXPECT_EQ(p.joint_qpos_address(hip4), 13);
  EXPECT_EQ(p.joint_dof_address(hip4), 12);
  EXPECT_EQ(p.actuator_joint(0), hip4);  // Ant's first actuator drives hip_4
  EXPECT_EQ(p.joint_index("nope"), -1);
  EXPECT_EQ(p.body_index(""), -1);
  EXPECT_STREQ(p.body_name(p.body_index("torso")), "torso");
  double lo, hi;
  p.actuator_ctrl_range(0, &lo, &hi);
  EXPECT_EQ(lo, -1.0);
  EXPECT_EQ(hi, 1.0);
  EXPECT_EQ(p.quantity("no_such_quantity"), -1);
  EXPECT_EQ(p.quantity(nullptr), -1);
  EXPECT_EQ(p.quantity_size(p.quantity("cfrc_ext")), 6u * 14u);
  EXPECT_EQ(p.quantity_size(p.quantity("cinert")), 10u * 14u);
  EXPECT_EQ(p.quantity_size(p.quantity("qfrc_actuator")), 14u);
  EXPECT_EQ(p.quantity_size(99), 0u);
}

// step(n) is exactly n mj_step calls; derived quantities are those MuJoCo left (no forward
// afterwards), and cfrc_ext comes from one mj_rnePostConstraint once it was asked for.
TEST(MujocoPhysics, GymnasiumStepSemantics) {
  const std::string xml = sims("ant.xml");
  onsac::mujoco::MujocoPhysics p(xml);
  char err[1000] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  std::vector<double> q0(m->nq), v0(m->nv, 0.0), ctrl(m->nu);
  std::copy(m->qpos0, m->qpos0 + m->nq, q0.begin());
  q0[2] += 0.05;
  v0[0] = 0.3;
  p.reset(q0.data(), v0.data());
  mj_resetData(m, d);
  std::copy(q0.begin(), q0.end(), d->qpos);
  std::copy(v0.begin(), v0.end(), d->qvel);
  mj_forward(m, d);
  const int cfrc = p.quantity("cfrc_ext");
  std::vector<double> out(6 * m->nbody), q(m->nq);
  p.read_quantity(cfrc, out.data());
  for (double x : out) EXPECT_EQ(x, 0.0);  // no mj_rnePostConstraint at reset
  for (int t = 0; t < 20; ++t) {
    for (int i = 0; i < m->nu; ++i) ctrl[i] = 1.5 * std::sin(0.3 * t + i);  // partly out of range
    p.set_controls(ctrl.data());
    std::copy(ctrl.begin(), ctrl.end(), d->ctrl);
    ASSERT_TRUE(p.step(5));
    for (int k = 0; k < 5; ++k) mj_step(m, d);
    mj_rnePostConstraint(m, d);
    p.qpos(q.data());
    for (int i = 0; i < m->nq; ++i) ASSERT_EQ(q[i], d->qpos[i]);
    p.read_quantity(cfrc, out.data());
    for (int i = 0; i < 6 * m->nbody; ++i) ASSERT_EQ(out[i], d->cfrc_ext[i]);
    onsac::BodyState s;
    p.body_state(1, &s);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(s.pos[k], d->xpos[3 + k]);
    EXPECT_EQ(p.time(), d->time);
  }
  // Stale: the torso frame is not where qpos puts it until a forward pass.
  onsac::BodyState s;
  p.body_state(1, &s);
  mj_kinematics(m, d);
  EXPECT_NE(s.pos[0], d->xpos[3]);
  EXPECT_EQ(d->xpos[3], d->qpos[0]);
  std::vector<double> c(m->nu);
  p.controls(c.data());
  EXPECT_EQ(c, ctrl);  // unclamped
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Scales act at the next reset, and then equal a model whose masses, inertias, frictions and
// gears were multiplied by hand (mass changes re-derived with mj_setConst).
TEST(MujocoPhysics, ScalesTakeEffectAtResetAndEqualAScaledModel) {
  const std::string xml = sims("hopper.xml");
  onsac::mujoco::MujocoPhysics p(xml);
  char err[1000] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  const double mass0 = p.body_mass(1);

  EXPECT_FALSE(p.set_scales({0.0, 1.0, 1.0}));
  EXPECT_FALSE(p.set_scales({1.0, -1.0, 1.0}));
  EXPECT_FALSE(p.set_scales({1.0, 1.0, std::nan("")}));
  ASSERT_TRUE(p.set_scales({1.7, 0.4, 0.6}));

  std::vector<double> q0(m->qpos0, m->qpos0 + m->nq), v0(m->nv, 0.0), q(m->nq);
  q0[1] += 0.02;  // start slightly off the ground so the foot lands during the test
  const std::vector<double> ctrl = {0.9, -0.7, 1.4};
  // Not yet reset: the unscaled model.
  {
    mj_resetData(m, d);
    std::copy(q0.begin(), q0.end(), d->qpos);
    mj_forward(m, d);
    onsac::mujoco::MujocoPhysics fresh(xml);
    fresh.reset(q0.data(), v0.data());
    ASSERT_TRUE(fresh.set_scales({1.7, 0.4, 0.6}));
    fresh.set_controls(ctrl.data());
    std::copy(ctrl.begin(), ctrl.end(), d->ctrl);
    fresh.step(4);
    for (int k = 0; k < 4; ++k) mj_step(m, d);
    fresh.qpos(q.data());
    for (int i = 0; i < m->nq; ++i) ASSERT_EQ(q[i], d->qpos[i]) << i;
  }

  for (int b = 0; b < m->nbody; ++b) {
    m->body_mass[b] *= 1.7;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] *= 1.7;
  }
  for (int g = 0; g < 3 * m->ngeom; ++g) m->geom_friction[g] *= 0.4;
  for (int a = 0; a < 6 * m->nu; ++a) m->actuator_gear[a] *= 0.6;
  mj_setConst(m, d);
  mj_resetData(m, d);
  std::copy(q0.begin(), q0.end(), d->qpos);
  mj_forward(m, d);
  p.reset(q0.data(), v0.data());
  for (int t = 0; t < 150; ++t) {
    p.set_controls(ctrl.data());
    std::copy(ctrl.begin(), ctrl.end(), d->ctrl);
    ASSERT_TRUE(p.step(4));
    for (int k = 0; k < 4; ++k) mj_step(m, d);
    p.qpos(q.data());
    for (int i = 0; i < m->nq; ++i) ASSERT_EQ(q[i], d->qpos[i]) << "t " << t << " i " << i;
  }
  EXPECT_GT(d->ncon, 0);             // the friction scale was exercised
  EXPECT_EQ(p.body_mass(1), mass0);  // the loaded model's mass
  // Back to 1: the loaded model again.
  ASSERT_TRUE(p.set_scales({}));
  p.reset(q0.data(), v0.data());
  onsac::mujoco::MujocoPhysics plain(xml);
  plain.reset(q0.data(), v0.data());
  std::vector<double> q2(m->nq);
  for (int t = 0; t < 20; ++t) {
    p.set_controls(ctrl.data());
    plain.set_controls(ctrl.data());
    p.step(4);
    plain.step(4);
  }
  p.qpos(q.data());
  plain.qpos(q2.data());
  EXPECT_EQ(q, q2);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// body_state's velocities are those of the body frame origin (physics.hpp), checked against the
// finite difference of the frame's position along qvel (a hinge chain, so the origin and the COM
// differ).
TEST(MujocoPhysics, BodyVelocityIsTheFrameOrigins) {
  onsac::mujoco::MujocoPhysics p(sims("hopper.xml"));
  const int nq = p.info().nq;
  std::vector<double> q(static_cast<std::size_t>(nq)), v = {0.3, -0.2, 0.7, -0.5, 0.4, 0.9};
  p.initial_qpos(q.data());
  q[3] = -0.4;
  q[4] = -0.3;
  const double h = 1e-7;
  std::vector<double> q2 = q;
  for (int i = 0; i < nq; ++i)
    q2[static_cast<std::size_t>(i)] += h * v[static_cast<std::size_t>(i)];
  for (int body = 1; body < p.info().nbody; ++body) {
    onsac::BodyState a, b;
    p.reset(q2.data(), v.data());
    p.body_state(body, &b);
    p.reset(q.data(), v.data());
    p.body_state(body, &a);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.linvel[k], (b.pos[k] - a.pos[k]) / h, 1e-5) << "body " << body << " axis " << k;
    }
  }
}

TEST(MujocoPhysics, EngineOptions) {
  onsac::mujoco::Options o;
  o.timestep = 0.001;
  o.integrator = "Euler";
  o.iterations = 7;
  onsac::mujoco::MujocoPhysics p(sims("hopper.xml"), o);
  EXPECT_EQ(p.info().timestep, 0.001);
  EXPECT_EQ(p.model()->opt.integrator, mjINT_EULER);
  EXPECT_EQ(p.model()->opt.iterations, 7);
}

}  // namespace
