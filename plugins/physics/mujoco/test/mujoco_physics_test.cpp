// The MuJoCo glue against raw MuJoCo: Gymnasium's step semantics (frame_skip mj_step, one
// mj_rnePostConstraint only when cfrc_ext was asked for, stale derived quantities), resets,
// lookups, the version check and load errors.
#include "mujoco_physics.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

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
  const fs::path bad = fs::temp_directory_path() / "onsac_bad_model.xml";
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
