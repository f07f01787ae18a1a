// The Bullet side of the `bullet` plugin: an onsac::mjcf::Model built as btMultiBody trees in a
// btMultiBodyDynamicsWorld, with the state read and written in MuJoCo's qpos/qvel layout.
//
// One multibody per kinematic tree (a body with joints whose parent is the world or welded to
// it). A free joint makes a floating base; any other root gets a fixed, massless base. Every
// hinge/slide joint is one Bullet link, so stacked joints in one body become a chain of massless
// links, the last of which carries the body's mass (Hopper's rootx/rootz/rooty: prismatic,
// prismatic, revolute). Bodies without joints below a moving body are fixed links; bodies welded
// to the world are static collision objects. Link frames are the principal inertial frames
// (Bullet's convention), so each body keeps its MuJoCo frame as an offset from its link.
//
// Forces that Bullet does not model natively are applied explicitly before every Bullet step
// (apply_forces): actuator torques gear * clamp(ctrl), joint damping and stiffness, and MuJoCo
// 2.2's inertia-box fluid model. See README.md for the mapping and its measured differences.
#pragma once

#include <onsac/mjcf/model.hpp>
#include <onsac/physics.hpp>

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <memory>
#include <string>
#include <vector>

namespace onsac::bullet {

// The [env.engine] parameters (plugin.cpp declares them with their documented defaults).
struct Options {
  int substeps = 4;     // Bullet steps per model timestep
  int iterations = 50;  // constraint solver iterations
  double erp = 0.0;     // error reduction of joint limits (m_erp); 0: Bullet step / the model's
                        // solreflimit time constant (MuJoCo's limit relaxation time)
  double erp2 = 0.2;    // error reduction of contacts (m_erp2)
  double friction_erp = 0.2;               // error reduction of friction anchors (m_frictionERP)
  double cfm = 0.001;                      // global constraint force mixing (m_globalCfm)
  bool split_impulse = false;              // position correction without adding momentum
  double split_impulse_threshold = -0.04;  // penetration beyond which split impulse is not used
  double linear_slop = 0.0;                // penetration allowed before correction (m)
  double shape_margin = 0.001;             // collision margin of box and cylinder shapes (m)
  std::string friction_combine = "max";    // "max" (MuJoCo) or "multiply" (Bullet's default)
  std::string armature = "exact";          // "exact": reflected inertia on the diagonal of the mass
                                   // matrix, as MuJoCo (a correction torque from Bullet's ABA);
                                   // "inertia": added to the link inertia about the axis;
                                   // "ignore": dropped
};

// "" when this build's btScalar is double, else the message the plugin fails with.
std::string precision_mismatch();

// Per-collider data, reached from btCollisionObject::getUserPointer() in the callbacks.
struct ColliderData {
  int body = 0;         // MuJoCo body owning the geoms
  int weld = 0;         // MuJoCo body_weldid of that body
  int weld_parent = 0;  // weld id of the weld body's parent (0 for the world)
  int contype = 1;
  int conaffinity = 1;
  std::vector<double> friction;  // per compound child (or the single geom): sliding friction
  std::vector<int> condim;
  bool multiply_friction = false;  // the world's friction_combine ("multiply" or "max"): kept
                                   // per collider, since Bullet's contact callback is global
};

class World {
 public:
  // Throws std::runtime_error naming the element when the model uses something this engine
  // cannot build (ball joints, planes on moving bodies, mixed contype within one body).
  World(const mjcf::Model& model, const Options& options, const PhysicsScales& scales);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const mjcf::Model& model() const noexcept { return model_; }
  double bullet_step() const noexcept { return h_; }
  int substeps() const noexcept { return options_.substeps; }
  btMultiBodyDynamicsWorld* dynamics() noexcept { return world_.get(); }

  // qpos (nq) / qvel (nv) in MuJoCo's layout; set_state also clears the contact warm starts and
  // brings the collider transforms and the body cache up to date.
  // Until the next step, get_qpos/get_qvel return the state as given (free-joint quaternions
  // normalised as MuJoCo does, idempotently), so that a state read back and set again is the same.
  // Every call also forgets the collision history (forget_contacts), so that what follows depends
  // only on the state given: the same as in a freshly built world, bit for bit.
  void set_state(const double* qpos, const double* qvel);
  void get_qpos(double* out) const;
  void get_qvel(double* out) const;

  // Joint torques for one Bullet step: actuators gear * clamp(ctrl) (x actuator scale), joint
  // damping and stiffness, the fluid forces. Bullet clears them after every step.
  void apply_forces(const double* ctrl);
  // One Bullet step of bullet_step() seconds.
  void step_once() {
    world_->stepSimulation(h_, 0, h_);
    stepped_ = true;
  }
  // Recomputes the per-body cache (poses, COMs, velocities) from the multibodies.
  void update_bodies();
  bool state_finite() const;

  // Cached by update_bodies() (world frame).
  const btTransform& body_frame(int b) const { return body_[b].world; }
  const btVector3& body_com(int b) const { return body_[b].com; }
  const btVector3& body_linvel(int b) const { return body_[b].linvel; }  // of the frame origin
  const btVector3& body_angvel(int b) const { return body_[b].angvel; }
  double scaled_body_mass(int b) const { return body_[b].mass; }

  // nv generalised actuator forces of the given controls.
  void actuator_forces(const double* ctrl, double* qfrc) const;
  // nbody x 3 subtree centres of mass (from the cache).
  void subtree_com(double* out) const;
  // nbody x 6 contact forces of the last Bullet step, MuJoCo's cfrc_ext layout.
  void contact_forces(double* out) const;
  // nbody x 10 / nbody x 6: MuJoCo's cinert and cvel (about the subtree COM of each body's root,
  // world axes), from the cache.
  void com_inertia(double* out) const;
  // nv generalised constraint forces of the last Bullet step (joint limits and contacts:
  // J^T impulse / h), MuJoCo's qfrc_constraint layout.
  void constraint_forces(double* out) const;
  void com_velocity(double* out) const;

 private:
  struct BodyMap {
    int tree = -1;  // multibody index; -1: static (the world or welded to it)
    int link = -1;  // Bullet link holding the body's mass (-1: the base)
    btTransform body_in_link = btTransform::getIdentity();      // MuJoCo body frame in the link
    btMatrix3x3 inertial_in_link = btMatrix3x3::getIdentity();  // inertial axes in the link
    btVector3 com_in_body{0, 0, 0};                             // ipos
    btTransform world = btTransform::getIdentity();             // cache: body frame
    btVector3 com{0, 0, 0}, linvel{0, 0, 0}, angvel{0, 0, 0};   // cache
    double mass = 0.0;                                          // scaled
    btVector3 inertia{0, 0, 0};  // scaled principal moments (fluid model)
  };
  struct DofMap {
    int tree = -1;
    int link = -1;  // -1 with a floating base: the free joint
    int qadr = -1;  // qpos address of a hinge/slide dof
    double ref = 0.0;
    double damping = 0.0, stiffness = 0.0, springref = 0.0;
    bool slide = false;
  };
  struct Tree {
    btMultiBody* mb = nullptr;
    int free_body = -1;  // the body of the free joint (floating base), -1 for a fixed base
    int free_qpos = -1, free_dof = -1;
    std::vector<int> link_body;  // Bullet link -> MuJoCo body whose frame it belongs to
    std::vector<std::pair<int, double>> armature;  // (link, armature) for armature = "exact"
  };
  void apply_armature(Tree& tree);
  void forget_contacts();
  void apply_fluid();

  void build();

  mjcf::Model model_;  // scaled copy
  Options options_;
  double h_ = 0.0;
  bool stepped_ = false;  // a Bullet step since the last set_state (constraint rows exist)
  std::vector<double> gear_;
  std::vector<BodyMap> body_;
  std::vector<DofMap> dof_;  // per MuJoCo dof
  std::vector<Tree> trees_;
  std::vector<int> weld_;
  std::vector<int> root_;  // MuJoCo body_rootid
  btQuaternion pose_quat(std::size_t b) const {
    const auto& q = model_.bodies[b].iquat;
    return btQuaternion(q[1], q[2], q[3], q[0]).normalized();
  }

  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btOverlapFilterCallback> filter_;
  std::vector<std::unique_ptr<btMultiBody>> multibodies_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btCollisionObject>> objects_;
  std::vector<std::pair<int, int>> filters_;     // per object: broadphase group and mask
  std::vector<double> given_qpos_, given_qvel_;  // the state of the last set_state
  std::vector<std::unique_ptr<btMultiBodyConstraint>> limits_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> armature_rows_;  // armature = "exact"
  std::vector<std::unique_ptr<ColliderData>> collider_data_;
  // Scratch for the velocity pass.
  std::vector<int> link_offset_;         // per tree: first entry in the per-link arrays
  std::vector<btTransform> link_world_;  // base + links of every tree, world frames
  std::vector<btVector3> link_vel_;      // COM velocities, world frame
  std::vector<btVector3> omega_, vel_;
  std::vector<btQuaternion> w2l_;
  // Scratch for the armature correction.
  btAlignedObjectArray<btScalar> scratch_r_, scratch_r2_;
  btAlignedObjectArray<btVector3> scratch_v_, scratch_v2_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
  std::vector<double> unit_force_, response_, qdd0_, system_;
};

}  // namespace onsac::bullet
