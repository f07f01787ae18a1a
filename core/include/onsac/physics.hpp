// The physics contract: what an `environment` (physics engine) plugin implements.
//
// One Physics object is one loaded model plus its mutable simulation state (MuJoCo's mjModel +
// mjData pair behind one handle). Everything is expressed in MuJoCo's conventions so that tasks are
// written once for every engine:
//   - qpos: hinge/slide joint values; a free joint is (x, y, z, qw, qx, qy, qz);
//   - qvel: hinge/slide rates; a free joint is (world linear velocity, body-local angular velocity);
//   - world frame z up, gravity along -z unless the model says otherwise; SI units; radians.
// Joints, actuators, bodies and sites are found by name; indices returned by the *_index functions
// are this object's own and are only meaningful with it.
//
// Optional quantities (contact forces, cinert, cvel, actuator forces, ...) are capabilities: the
// caller looks each one up by name once with quantity(), gets -1 if the engine lacks it, and reads it
// by id in the hot loop. A task lists what it needs and the core reports every missing name at load.
//
// Only fundamental types, raw pointers and the plain structs below cross the boundary.
#pragma once

#include <onsac/visibility.hpp>

#include <cstddef>
#include <cstdint>

namespace onsac {

enum class JointType : std::int32_t { kFree = 0, kBall = 1, kSlide = 2, kHinge = 3 };

// Sizes of the loaded model; immutable after load.
struct ModelInfo {
  std::int32_t nq = 0;      // generalised coordinates
  std::int32_t nv = 0;      // degrees of freedom
  std::int32_t nu = 0;      // actuators
  std::int32_t nbody = 0;   // bodies, including the world body 0
  std::int32_t njoint = 0;  // joints
  std::int32_t nsite = 0;   // sites
  double timestep = 0.0;    // seconds per substep
  double gravity[3] = {0.0, 0.0, 0.0};
};

// World-frame pose and velocity of one body, as MuJoCo reports them after a forward pass.
struct BodyState {
  double pos[3];     // body frame origin (xpos)
  double quat[4];    // body orientation (w, x, y, z) (xquat)
  double com[3];     // centre of mass (xipos)
  double linvel[3];  // linear velocity of the body origin, world frame
  double angvel[3];  // angular velocity, world frame
};

class ONSAC_INTERFACE Physics {
 public:
  virtual ~Physics() = default;

  // ---- model (immutable) ----
  virtual const ModelInfo& info() const noexcept = 0;
  // -1 when absent.
  virtual std::int32_t joint_index(const char* name) const noexcept = 0;
  virtual std::int32_t actuator_index(const char* name) const noexcept = 0;
  virtual std::int32_t body_index(const char* name) const noexcept = 0;
  virtual std::int32_t site_index(const char* name) const noexcept = 0;
  virtual JointType joint_type(std::int32_t joint) const noexcept = 0;
  virtual std::int32_t joint_qpos_address(std::int32_t joint) const noexcept = 0;
  virtual std::int32_t joint_dof_address(std::int32_t joint) const noexcept = 0;
  virtual void actuator_ctrl_range(std::int32_t actuator, double* low, double* high) const noexcept = 0;
  virtual double body_mass(std::int32_t body) const noexcept = 0;
  // The model's reference configuration (MuJoCo's qpos0), nq values.
  virtual void initial_qpos(double* out) const noexcept = 0;

  // ---- state ----
  // Sets qpos (nq) and qvel (nv), zeroes time, controls and warm starts, and brings every derived
  // quantity up to date with that state (MuJoCo: mj_resetData + mj_forward).
  virtual void reset(const double* qpos, const double* qvel) noexcept = 0;
  // nu controls, applied from the next step on. Values outside ctrlrange are clamped by the engine
  // for the dynamics only.
  virtual void set_controls(const double* ctrl) noexcept = 0;
  // Advances `substeps` timesteps. Derived quantities afterwards follow the engine's native
  // semantics (for MuJoCo: Gymnasium's, see docs/architecture.md). Returns false if the state
  // became non-finite.
  virtual bool step(std::int32_t substeps) noexcept = 0;
  virtual double time() const noexcept = 0;
  virtual void qpos(double* out) const noexcept = 0;  // nq
  virtual void qvel(double* out) const noexcept = 0;  // nv
  virtual void body_state(std::int32_t body, BodyState* out) const noexcept = 0;
  virtual void site_position(std::int32_t site, double* out3) const noexcept = 0;

  // ---- optional quantities (capabilities) ----
  // Id of a named optional quantity ("cfrc_ext", "cinert", "cvel", "qfrc_actuator",
  // "qfrc_constraint", "subtree_com", ...), or -1 if this engine does not provide it. Looking a
  // quantity up may enable its computation (e.g. MuJoCo's mj_rnePostConstraint after a step).
  virtual std::int32_t quantity(const char* name) noexcept = 0;
  // Number of doubles the quantity holds (e.g. nbody * 6 for cfrc_ext).
  virtual std::size_t quantity_size(std::int32_t id) const noexcept = 0;
  virtual void read_quantity(std::int32_t id, double* out) const noexcept = 0;

 protected:
  Physics() = default;
  Physics(const Physics&) = default;
  Physics& operator=(const Physics&) = default;
};

}  // namespace onsac
