// The ODE 0.16 (double precision) implementation of onsac::Physics, built from the engine-neutral
// model (onsac::mjcf::Model) in maximal coordinates. Design and measured differences vs MuJoCo:
// README.md in this folder.
#pragma once

#include "ode_math.hpp"

#include <onsac/mjcf/model.hpp>
#include <onsac/physics.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

// ODE's handles, declared here so that this header does not pull in <ode/ode.h>.
struct dxWorld;
struct dxSpace;
struct dxBody;
struct dxJoint;
struct dxJointGroup;
struct dxGeom;
struct dJointFeedback;

namespace onsac::ode {

// Every optional quantity this plugin provides, for the plugin record.
inline constexpr const char* kCapabilities =
    "cfrc_ext,cinert,cvel,subtree_com,qfrc_actuator,qfrc_constraint,ten_length,ten_velocity";

// The [env.engine] calibration (plugin.cpp declares each with its default and range).
struct Options {
  int substeps = 4;               // ODE steps per model timestep
  std::string solver = "step";    // step (dWorldStep, big-matrix LCP) | quickstep (SOR)
  int quickstep_iterations = 50;  // dWorldSetQuickStepNumIterations
  double quickstep_sor = 1.3;     // dWorldSetQuickStepW
  double erp = 0.2;               // world ERP (joint drift correction)
  double cfm = 1e-10;             // world CFM
  std::string contact_softness = "impedance";  // impedance (MuJoCo's soft contact, pyramid rows,
                                               // contact) | solref (spring-damper) | fixed
  double contact_erp = 0.2;                    // used when contact_softness = fixed
  double contact_cfm = 1e-5;                   // used when contact_softness = fixed
  std::string limit_softness = "impedance";    // impedance (MuJoCo's soft limit, per ODE step) |
                                               // solref (spring-damper) | fixed
  double limit_erp = 0.2;                      // used when limit_softness = fixed
  double limit_cfm = 1e-10;                    // used when limit_softness = fixed
  int max_contacts = 4;                        // contact points per geom pair
  std::string friction_combine = "max";        // max (MuJoCo) | min | mean | product
  bool contact_margin = true;                  // inflate colliding geoms by their MuJoCo margin
  std::string armature = "row";                // row (implicit motor row) | inertia (fold) | off
  std::string damping = "implicit";            // implicit (in the armature row) | explicit (torque)
  double dummy_mass = 1e-3;  // stacked-joint dummy body mass, fraction of its child's
};

// Throws std::runtime_error when the ODE library is not built in double precision; initialises
// ODE once per process otherwise.
void ensure_ode_initialised();
// The same check as a message ("" when the library is double precision).
std::string precision_problem(bool double_precision);

class OdePhysics final : public Physics {
 public:
  OdePhysics(const std::string& mjcf_path, const Options& options = {});
  OdePhysics(mjcf::Model model, const Options& options = {});
  ~OdePhysics() override;
  OdePhysics(const OdePhysics&) = delete;
  OdePhysics& operator=(const OdePhysics&) = delete;

  const ModelInfo& info() const noexcept override { return info_; }
  std::int32_t joint_index(const char* name) const noexcept override;
  std::int32_t actuator_index(const char* name) const noexcept override;
  std::int32_t body_index(const char* name) const noexcept override;
  std::int32_t site_index(const char* name) const noexcept override;
  std::int32_t tendon_index(const char* name) const noexcept override;
  const char* joint_name(std::int32_t joint) const noexcept override;
  const char* actuator_name(std::int32_t actuator) const noexcept override;
  const char* body_name(std::int32_t body) const noexcept override;
  JointType joint_type(std::int32_t joint) const noexcept override;
  std::int32_t actuator_joint(std::int32_t actuator) const noexcept override;
  std::int32_t joint_qpos_address(std::int32_t joint) const noexcept override;
  std::int32_t joint_dof_address(std::int32_t joint) const noexcept override;
  void actuator_ctrl_range(std::int32_t actuator, double* low,
                           double* high) const noexcept override;
  double body_mass(std::int32_t body) const noexcept override;
  void initial_qpos(double* out) const noexcept override;

  void reset(const double* qpos, const double* qvel) noexcept override;
  void set_controls(const double* ctrl) noexcept override;
  void controls(double* out) const noexcept override;
  bool step(std::int32_t substeps) noexcept override;
  double time() const noexcept override { return time_; }
  void qpos(double* out) const noexcept override;
  void qvel(double* out) const noexcept override;
  void body_state(std::int32_t body, BodyState* out) const noexcept override;
  void site_position(std::int32_t site, double* out3) const noexcept override;
  bool set_scales(const PhysicsScales& scales) noexcept override;

  std::int32_t quantity(const char* name) noexcept override;
  std::size_t quantity_size(std::int32_t id) const noexcept override;
  void read_quantity(std::int32_t id, double* out) const noexcept override;

  // ---- for tests and the raw benchmark ----
  const mjcf::Model& model() const noexcept { return model_; }
  const Options& options() const noexcept { return options_; }
  // World pose of every body frame (index = body), current state.
  Pose body_pose(int body) const noexcept;
  // ODE bodies: one per jointed MJCF body (jointless children merged in) plus the dummies.
  int ode_body_count() const noexcept;
  // MuJoCo's dof_invweight0 as this plugin computes it (diag(M^-1) at qpos0).
  const std::vector<double>& invweight0() const noexcept;
  // MuJoCo's body_invweight0 (translational part): mean diagonal of J_com M^-1 J_com^T at qpos0.
  const std::vector<double>& body_invweight0() const noexcept;
  int dummy_body_count() const noexcept;
  // Contacts created in the last ODE step.
  int contact_count() const noexcept { return last_contacts_; }

 private:
  struct Link;
  struct BodyMap;
  struct JointMap;
  struct GeomMap;
  struct Collider;

  void build();
  void build_links();
  void build_geoms();
  void build_joints();
  void apply_masses();
  void place(const double* qpos, const double* qvel);
  void read_joints();  // generalised coordinates from the ODE state (unwrapping hinges)
  void ode_step();
  void collide();
  void accumulate_cfrc_ext();
  void accumulate_qfrc_constraint();
  Pose link_pose(int link) const noexcept;
  Motion link_motion(int link) const noexcept;
  Motion body_motion(int body) const noexcept;
  double contact_mass(int body) const noexcept;
  double joint_inertia(int joint, const V3& axis, const V3& anchor) const noexcept;
  void compute_invweight0();  // MuJoCo's dof_invweight0: diag(M^-1) at qpos0, current scales
  void set_stop_impedance(int joint);  // this step's stop ERP/CFM (limit_softness = impedance)
  void subtree_com(double* out) const noexcept;

  mjcf::Model model_;
  Options options_;
  ModelInfo info_;
  double h_ = 0.0;  // ODE step size

  dxWorld* world_ = nullptr;
  dxSpace* space_ = nullptr;
  dxJointGroup* contacts_ = nullptr;
  std::vector<Link> links_;
  std::vector<BodyMap> bodies_;
  std::vector<JointMap> joints_;
  std::vector<GeomMap> geoms_;
  std::vector<int> weld_;                // MuJoCo's body_weldid
  std::vector<int> root_;                // MuJoCo's body_rootid
  std::vector<double> tree_mass_;        // mass of the kinematic tree each body belongs to (scaled)
  std::vector<double> invweight0_;       // nv: MuJoCo's dof_invweight0 (limit regularisation)
  std::vector<double> body_invweight0_;  // nbody: translational (contact regularisation)
  std::unique_ptr<Collider> collider_;

  std::vector<double> ctrl_;
  std::vector<double> q_, qd_;  // generalised coordinates (MuJoCo's layout), kept current
  double time_ = 0.0;
  PhysicsScales pending_{}, applied_{};
  bool want_cfrc_ = false, want_qfrc_constraint_ = false;
  std::vector<double> qfrc_constraint_;               // nv
  std::unique_ptr<dJointFeedback[]> joint_feedback_;  // per joint (stops)
  std::vector<double> cfrc_ext_;                      // nbody x 6
  int last_contacts_ = 0;
  bool explicit_damping_ = false, solref_contacts_ = true, quickstep_ = false;
  // dWorldQuickStep reorders its constraints with ODE's one global random generator: each world
  // keeps its own state of it (restarted by reset()), so that a world's trajectory depends on
  // nothing but its own steps (not on other worlds in the process, nor on what ran before).
  unsigned long quickstep_seed_ = 0;
  bool impedance_limits_ = true, impedance_contacts_ = false;
  int friction_mode_ = 0;  // max, min, mean, product
};

}  // namespace onsac::ode
