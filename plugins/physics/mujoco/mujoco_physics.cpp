#include "mujoco_physics.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>

namespace onsac::mujoco {
namespace {

// The optional quantities: the SDK's order and names are this plugin's ids.
using enum quantities::Id;

int instability_warnings(const mjData* d) {
  return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number +
         d->warning[mjWARN_BADQACC].number;
}

}  // namespace

std::string version_mismatch(int header_version, int library_version) {
  if (header_version == library_version) return {};
  return "the MuJoCo library is version " + std::to_string(library_version) +
         " but the mujoco plugin was compiled with headers of version " +
         std::to_string(header_version) + "; rebuild the plugin against the installed MuJoCo";
}

MujocoPhysics::MujocoPhysics(const std::string& path, const Options& options) {
  if (std::string v = version_mismatch(mjVERSION_HEADER, mj_version()); !v.empty()) {
    throw std::runtime_error(v);
  }
  char error[1024] = "";
  m_ = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  if (!m_) {
    throw std::runtime_error("MuJoCo cannot load the model '" + path + "': " +
                             (error[0] ? std::string(error) : std::string("unknown error")));
  }
  if (options.timestep < 0.0) {
    mj_deleteModel(m_);
    throw std::runtime_error("timestep must be positive (0 keeps the model's)");
  }
  if (options.timestep > 0.0) m_->opt.timestep = options.timestep;
  if (options.iterations > 0) m_->opt.iterations = options.iterations;
  if (options.integrator == "Euler") {
    m_->opt.integrator = mjINT_EULER;
  } else if (options.integrator == "RK4") {
    m_->opt.integrator = mjINT_RK4;
  } else if (options.integrator == "implicit") {
    m_->opt.integrator = mjINT_IMPLICIT;
  } else if (options.integrator != "model") {
    mj_deleteModel(m_);
    throw std::runtime_error("unknown integrator '" + options.integrator +
                             "' (model, Euler, RK4, implicit)");
  }
  d_ = mj_makeData(m_);
  if (!d_) {
    mj_deleteModel(m_);
    throw std::runtime_error("MuJoCo cannot allocate the data of '" + path + "'");
  }
  body_mass0_.assign(m_->body_mass, m_->body_mass + m_->nbody);
  body_inertia0_.assign(m_->body_inertia, m_->body_inertia + 3 * m_->nbody);
  geom_friction0_.assign(m_->geom_friction, m_->geom_friction + 3 * m_->ngeom);
  actuator_gear0_.assign(m_->actuator_gear, m_->actuator_gear + 6 * m_->nu);
  info_.nq = m_->nq;
  info_.nv = m_->nv;
  info_.nu = m_->nu;
  info_.nbody = m_->nbody;
  info_.njoint = m_->njnt;
  info_.nsite = m_->nsite;
  info_.ntendon = m_->ntendon;
  info_.timestep = m_->opt.timestep;
  for (int i = 0; i < 3; ++i) info_.gravity[i] = m_->opt.gravity[i];
  mj_forward(m_, d_);
}

MujocoPhysics::~MujocoPhysics() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

std::int32_t MujocoPhysics::name_to_id(int type, const char* name) const noexcept {
  if (!name || !*name) return -1;
  return mj_name2id(m_, type, name);
}
const char* MujocoPhysics::id_to_name(int type, std::int32_t id) const noexcept {
  const char* n = mj_id2name(m_, type, id);
  return n ? n : "";
}

std::int32_t MujocoPhysics::joint_index(const char* name) const noexcept {
  return name_to_id(mjOBJ_JOINT, name);
}
std::int32_t MujocoPhysics::actuator_index(const char* name) const noexcept {
  return name_to_id(mjOBJ_ACTUATOR, name);
}
std::int32_t MujocoPhysics::body_index(const char* name) const noexcept {
  return name_to_id(mjOBJ_BODY, name);
}
std::int32_t MujocoPhysics::site_index(const char* name) const noexcept {
  return name_to_id(mjOBJ_SITE, name);
}
std::int32_t MujocoPhysics::tendon_index(const char* name) const noexcept {
  return name_to_id(mjOBJ_TENDON, name);
}
const char* MujocoPhysics::joint_name(std::int32_t joint) const noexcept {
  return id_to_name(mjOBJ_JOINT, joint);
}
const char* MujocoPhysics::actuator_name(std::int32_t actuator) const noexcept {
  return id_to_name(mjOBJ_ACTUATOR, actuator);
}
const char* MujocoPhysics::body_name(std::int32_t body) const noexcept {
  return id_to_name(mjOBJ_BODY, body);
}

JointType MujocoPhysics::joint_type(std::int32_t joint) const noexcept {
  switch (m_->jnt_type[joint]) {
    case mjJNT_FREE:
      return JointType::kFree;
    case mjJNT_BALL:
      return JointType::kBall;
    case mjJNT_SLIDE:
      return JointType::kSlide;
    default:
      return JointType::kHinge;
  }
}

std::int32_t MujocoPhysics::actuator_joint(std::int32_t actuator) const noexcept {
  if (actuator < 0 || actuator >= m_->nu) return -1;
  if (m_->actuator_trntype[actuator] != mjTRN_JOINT &&
      m_->actuator_trntype[actuator] != mjTRN_JOINTINPARENT) {
    return -1;
  }
  return m_->actuator_trnid[2 * actuator];
}

std::int32_t MujocoPhysics::joint_qpos_address(std::int32_t joint) const noexcept {
  return m_->jnt_qposadr[joint];
}
std::int32_t MujocoPhysics::joint_dof_address(std::int32_t joint) const noexcept {
  return m_->jnt_dofadr[joint];
}

void MujocoPhysics::actuator_ctrl_range(std::int32_t actuator, double* low,
                                        double* high) const noexcept {
  if (m_->actuator_ctrllimited[actuator]) {
    *low = m_->actuator_ctrlrange[2 * actuator];
    *high = m_->actuator_ctrlrange[2 * actuator + 1];
  } else {
    *low = -std::numeric_limits<double>::infinity();
    *high = std::numeric_limits<double>::infinity();
  }
}

double MujocoPhysics::body_mass(std::int32_t body) const noexcept {
  return body_mass0_[static_cast<std::size_t>(body)];
}

void MujocoPhysics::initial_qpos(double* out) const noexcept {
  std::copy_n(m_->qpos0, m_->nq, out);
}

bool MujocoPhysics::set_scales(const PhysicsScales& scales) noexcept {
  for (double v : {scales.mass, scales.friction, scales.actuator}) {
    if (!std::isfinite(v) || v <= 0.0) return false;
  }
  pending_ = scales;
  return true;
}

// Writes loaded value x scale into the model; mass changes also refresh MuJoCo's derived
// constants (subtree masses, inverse weights) through mj_setConst.
void MujocoPhysics::apply_scales() {
  auto scaled = [](const std::vector<double>& from, double* to, double s) {
    for (std::size_t i = 0; i < from.size(); ++i) to[i] = from[i] * s;
  };
  if (pending_.mass != applied_.mass) {
    scaled(body_mass0_, m_->body_mass, pending_.mass);
    scaled(body_inertia0_, m_->body_inertia, pending_.mass);
    mj_setConst(m_, d_);
  }
  if (pending_.friction != applied_.friction) {
    scaled(geom_friction0_, m_->geom_friction, pending_.friction);
  }
  if (pending_.actuator != applied_.actuator) {
    scaled(actuator_gear0_, m_->actuator_gear, pending_.actuator);
  }
  applied_ = pending_;
}

void MujocoPhysics::reset(const double* qpos, const double* qvel) noexcept {
  if (pending_.mass != applied_.mass || pending_.friction != applied_.friction ||
      pending_.actuator != applied_.actuator) {
    apply_scales();
  }
  mj_resetData(m_, d_);
  std::copy_n(qpos, m_->nq, d_->qpos);
  std::copy_n(qvel, m_->nv, d_->qvel);
  mj_forward(m_, d_);
}

void MujocoPhysics::set_controls(const double* ctrl) noexcept {
  std::copy_n(ctrl, m_->nu, d_->ctrl);
}
void MujocoPhysics::controls(double* out) const noexcept { std::copy_n(d_->ctrl, m_->nu, out); }

bool MujocoPhysics::step(std::int32_t substeps) noexcept {
  const int before = instability_warnings(d_);
  for (std::int32_t i = 0; i < substeps; ++i) mj_step(m_, d_);
  if (post_constraint_) mj_rnePostConstraint(m_, d_);
  return instability_warnings(d_) == before;
}

double MujocoPhysics::time() const noexcept { return d_->time; }
void MujocoPhysics::qpos(double* out) const noexcept { std::copy_n(d_->qpos, m_->nq, out); }
void MujocoPhysics::qvel(double* out) const noexcept { std::copy_n(d_->qvel, m_->nv, out); }

void MujocoPhysics::body_state(std::int32_t body, BodyState* out) const noexcept {
  std::copy_n(d_->xpos + 3 * body, 3, out->pos);
  std::copy_n(d_->xquat + 4 * body, 4, out->quat);
  std::copy_n(d_->xipos + 3 * body, 3, out->com);
  mjtNum v[6];
  // The body frame origin (mjOBJ_XBODY), as physics.hpp defines it; [angular; linear], world axes.
  mj_objectVelocity(m_, d_, mjOBJ_XBODY, body, v, 0);
  std::copy_n(v, 3, out->angvel);
  std::copy_n(v + 3, 3, out->linvel);
}

void MujocoPhysics::site_position(std::int32_t site, double* out3) const noexcept {
  std::copy_n(d_->site_xpos + 3 * site, 3, out3);
}

std::int32_t MujocoPhysics::quantity(const char* name) noexcept {
  if (!name) return -1;
  const std::int32_t id = quantities::id_of(name);
  if (id < 0) return -1;
  if (id == kCfrcExt) post_constraint_ = true;
  return id;
}

std::size_t MujocoPhysics::quantity_size(std::int32_t id) const noexcept {
  const auto nbody = static_cast<std::size_t>(m_->nbody);
  switch (id) {
    case kCfrcExt:
    case kCvel:
      return 6 * nbody;
    case kCinert:
      return 10 * nbody;
    case kSubtreeCom:
      return 3 * nbody;
    case kQfrcActuator:
    case kQfrcConstraint:
      return static_cast<std::size_t>(m_->nv);
    case kTenLength:
    case kTenVelocity:
      return static_cast<std::size_t>(m_->ntendon);
    default:
      return 0;
  }
}

void MujocoPhysics::read_quantity(std::int32_t id, double* out) const noexcept {
  const mjtNum* src = nullptr;
  switch (id) {
    case kCfrcExt:
      src = d_->cfrc_ext;
      break;
    case kCinert:
      src = d_->cinert;
      break;
    case kCvel:
      src = d_->cvel;
      break;
    case kSubtreeCom:
      src = d_->subtree_com;
      break;
    case kQfrcActuator:
      src = d_->qfrc_actuator;
      break;
    case kQfrcConstraint:
      src = d_->qfrc_constraint;
      break;
    case kTenLength:
      src = d_->ten_length;
      break;
    case kTenVelocity:
      src = d_->ten_velocity;
      break;
    default:
      return;
  }
  std::copy_n(src, quantity_size(id), out);
}

}  // namespace onsac::mujoco
