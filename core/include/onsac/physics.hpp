// The physics contract: what an `environment` (physics engine) plugin implements.
//
// One Physics object is one loaded model plus its mutable simulation state (MuJoCo's mjModel +
// mjData pair behind one handle). It knows nothing about tasks: observation, reward, termination
// and reset distributions live in the core (core/env) and are written once against this interface.
//
// Conventions (every engine reports its state in MuJoCo's, so tasks are written once):
//   - qpos: hinge/slide joint values; a free joint is (x, y, z, qw, qx, qy, qz), a ball joint is
//     (qw, qx, qy, qz);
//   - qvel: hinge/slide rates; a free joint is (linear velocity in the world frame, angular
//   velocity
//     in the body-local frame), a ball joint is the body-local angular velocity;
//   - world frame z up, gravity as the model says (info().gravity); SI units; radians;
//   - spatial 6-vectors are [rotational(3); translational(3)].
//
// Names, not indices: joints, actuators, bodies, sites and tendons are found by name with the
// *_index functions; the index they return is this object's own and only meaningful with it. Body 0
// is the world body, and bodies are numbered in the model file's document order (so per-body arrays
// such as cfrc_ext have the same row order on every engine, unnamed bodies included). Per-joint
// addresses (joint_qpos_address, joint_dof_address) locate a joint's entries in qpos/qvel, so a
// task never assumes an engine's ordering.
//
// Optional quantities are capabilities: the caller looks each up by name once with quantity(),
// gets -1 when the engine cannot provide it, and reads it by id in the hot loop. The env asks for
// every quantity its task needs when it is built and reports all missing names at once. The names
// and layouts (MuJoCo's) are:
//   "cfrc_ext"        nbody x 6  external (contact) spatial force on each body, [torque; force],
//                                at the subtree COM of the body's root, world-aligned axes
//   "cinert"          nbody x 10 [Ixx Iyy Izz Ixy Ixz Iyz m*cx m*cy m*cz m] in the same frame
//   "cvel"            nbody x 6  spatial velocity [angular; linear] in the same frame
//   "subtree_com"     nbody x 3  centre of mass of each body's subtree, world frame
//   "qfrc_actuator"   nv         generalised actuator force
//   "qfrc_constraint" nv         generalised constraint force
//   "ten_length"      ntendon    tendon lengths
//   "ten_velocity"    ntendon    tendon velocities
// A plugin lists the names it provides in its capabilities string (onsac_plugin_info).
//
// Freshness of derived quantities: after step(), qpos, qvel and time are post-integration; body
// poses, site positions and the optional quantities follow the engine's native semantics. For
// MuJoCo these are exactly Gymnasium's: the values of the last internal forward evaluation of the
// last substep (stale by up to one substep, see core/env/README.md); an engine whose step leaves
// everything consistent reports the current state. After reset() everything is current.
//
// Only fundamental types, raw pointers and the plain structs below cross the boundary; every
// virtual is noexcept. Errors are reported at creation (the plugin's factory throws, the SDK turns
// that into a message for the host).
#pragma once

#include <onsac/visibility.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace onsac {

// The optional quantities of the list above in one order. An engine plugin may use these
// positions as its quantity ids (the built-in ones do, through id_of()); callers only ever use
// the id that Physics::quantity() returns.
namespace quantities {
enum Id : std::int32_t {
  kCfrcExt = 0,
  kCinert,
  kCvel,
  kSubtreeCom,
  kQfrcActuator,
  kQfrcConstraint,
  kTenLength,
  kTenVelocity,
  kCount
};
inline constexpr std::array<std::string_view, kCount> kNames = {
    "cfrc_ext",      "cinert",          "cvel",       "subtree_com",
    "qfrc_actuator", "qfrc_constraint", "ten_length", "ten_velocity"};
// The position of `name` in kNames, or -1 for a name not in the list.
constexpr std::int32_t id_of(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<std::int32_t>(i);
  return -1;
}
}  // namespace quantities

enum class JointType : std::int32_t { kFree = 0, kBall = 1, kSlide = 2, kHinge = 3 };

// Sizes and global options of the loaded model; immutable after load.
struct ModelInfo {
  std::int32_t nq = 0;       // generalised coordinates
  std::int32_t nv = 0;       // degrees of freedom
  std::int32_t nu = 0;       // actuators (controls)
  std::int32_t nbody = 0;    // bodies, including the world body 0
  std::int32_t njoint = 0;   // joints
  std::int32_t nsite = 0;    // sites
  std::int32_t ntendon = 0;  // tendons
  std::int32_t reserved = 0;
  double timestep = 0.0;  // seconds per substep
  double gravity[3] = {0.0, 0.0, 0.0};
};

// Multipliers of the loaded model's physical parameters, for robustness sweeps and domain
// randomisation. All 1 = the model as loaded. Scales are relative to the loaded model, never
// cumulative.
struct PhysicsScales {
  double mass = 1.0;      // every body's mass and rotational inertia (so densities scale)
  double friction = 1.0;  // every geom's friction coefficients (sliding, torsional, rolling)
  double actuator = 1.0;  // every actuator's strength: torque = actuator * gear * clamp(ctrl)
};

// World-frame pose and velocity of one body.
struct BodyState {
  double pos[3];     // body frame origin (MuJoCo xpos)
  double quat[4];    // body orientation (w, x, y, z) (xquat)
  double com[3];     // centre of mass (xipos)
  double linvel[3];  // linear velocity of the body frame origin, world frame
  double angvel[3];  // angular velocity, world frame
};

class ONSAC_INTERFACE Physics {
 public:
  virtual ~Physics() = default;

  // ---- model (immutable) ----
  virtual const ModelInfo& info() const noexcept = 0;
  // Index of the named element, or -1 when the model has none of that name.
  virtual std::int32_t joint_index(const char* name) const noexcept = 0;
  virtual std::int32_t actuator_index(const char* name) const noexcept = 0;
  virtual std::int32_t body_index(const char* name) const noexcept = 0;
  virtual std::int32_t site_index(const char* name) const noexcept = 0;
  virtual std::int32_t tendon_index(const char* name) const noexcept = 0;
  // Name of an element by index ("" when unnamed), for messages and observation layouts. The
  // pointer stays valid as long as this object.
  virtual const char* joint_name(std::int32_t joint) const noexcept = 0;
  virtual const char* actuator_name(std::int32_t actuator) const noexcept = 0;
  virtual const char* body_name(std::int32_t body) const noexcept = 0;
  virtual JointType joint_type(std::int32_t joint) const noexcept = 0;
  // The joint an actuator drives, or -1 when its transmission is not a joint (tendon, site, ...).
  // Tasks identify their actions by the driven joints' names, since actuators are often unnamed.
  virtual std::int32_t actuator_joint(std::int32_t actuator) const noexcept = 0;
  virtual std::int32_t joint_qpos_address(std::int32_t joint) const noexcept = 0;
  virtual std::int32_t joint_dof_address(std::int32_t joint) const noexcept = 0;
  // The control range of an actuator; (-inf, inf) when it is not limited.
  virtual void actuator_ctrl_range(std::int32_t actuator, double* low,
                                   double* high) const noexcept = 0;
  virtual double body_mass(std::int32_t body) const noexcept = 0;
  // The model's reference configuration (MuJoCo's qpos0: joint `ref` values, free-joint body
  // poses), nq values. Reset distributions are centred on it.
  virtual void initial_qpos(double* out) const noexcept = 0;

  // ---- state ----
  // Sets qpos (nq) and qvel (nv), zeroes time, controls and solver warm starts, and brings every
  // derived quantity up to date with that state (MuJoCo: mj_resetData, copy, mj_forward). A
  // non-unit free-joint quaternion is stored as given; the engine normalises where it must.
  virtual void reset(const double* qpos, const double* qvel) noexcept = 0;
  // nu controls, applied from the next step on and kept as given: values outside ctrlrange are
  // clamped by the engine for the dynamics only.
  virtual void set_controls(const double* ctrl) noexcept = 0;
  // The controls as last set (nu values, unclamped).
  virtual void controls(double* out) const noexcept = 0;
  // Advances `substeps` timesteps with the current controls. Returns false if the engine detected
  // an instability during these substeps (MuJoCo: a bad qpos/qvel/qacc warning, after which
  // MuJoCo itself resets the state).
  virtual bool step(std::int32_t substeps) noexcept = 0;
  virtual double time() const noexcept = 0;
  virtual void qpos(double* out) const noexcept = 0;  // nq
  virtual void qvel(double* out) const noexcept = 0;  // nv
  virtual void body_state(std::int32_t body, BodyState* out) const noexcept = 0;
  virtual void site_position(std::int32_t site, double* out3) const noexcept = 0;

  // ---- perturbations ----
  // Replaces the scales in force; they take effect at the next reset() (not before, on every
  // engine, so that an episode never changes its dynamics half way). Returns false and changes
  // nothing when a scale is not finite and positive. body_mass() keeps reporting the loaded model.
  virtual bool set_scales(const PhysicsScales& scales) noexcept = 0;

  // ---- optional quantities (capabilities) ----
  // Id of a named optional quantity (see the list at the top), or -1 if this engine does not
  // provide it. Looking a quantity up may enable its computation on every later step (MuJoCo: one
  // mj_rnePostConstraint after the substeps, for cfrc_ext).
  virtual std::int32_t quantity(const char* name) noexcept = 0;
  // Number of doubles the quantity holds (e.g. nbody * 6 for cfrc_ext); 0 for an invalid id.
  virtual std::size_t quantity_size(std::int32_t id) const noexcept = 0;
  // Copies quantity_size(id) doubles.
  virtual void read_quantity(std::int32_t id, double* out) const noexcept = 0;

 protected:
  Physics() = default;
  Physics(const Physics&) = default;
  Physics& operator=(const Physics&) = default;
};

}  // namespace onsac
