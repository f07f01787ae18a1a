#include "bullet_physics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

namespace onsac::bullet {
namespace {

// The optional quantities: the SDK's order and names are this plugin's ids.
using enum quantities::Id;

template <class Vec>
const char* name_of(const Vec& items, std::int32_t i) {
  if (i < 0 || static_cast<std::size_t>(i) >= items.size()) return "";
  return items[static_cast<std::size_t>(i)].name.c_str();
}

}  // namespace

BulletPhysics::BulletPhysics(mjcf::Model model, const Options& options)
    : model_(std::move(model)), options_(options) {
  world_ = std::make_unique<World>(model_, options_, applied_);
  info_.nq = model_.nq;
  info_.nv = model_.nv;
  info_.nu = static_cast<std::int32_t>(model_.actuators.size());
  info_.nbody = static_cast<std::int32_t>(model_.bodies.size());
  info_.njoint = static_cast<std::int32_t>(model_.joints.size());
  info_.nsite = static_cast<std::int32_t>(model_.sites.size());
  info_.ntendon = static_cast<std::int32_t>(model_.tendons.size());
  info_.timestep = model_.option.timestep;
  for (int i = 0; i < 3; ++i) info_.gravity[i] = model_.option.gravity[static_cast<std::size_t>(i)];
  ctrl_.assign(static_cast<std::size_t>(info_.nu), 0.0);
}

std::int32_t BulletPhysics::joint_index(const char* name) const noexcept {
  return name ? model_.joint_index(name) : -1;
}
std::int32_t BulletPhysics::actuator_index(const char* name) const noexcept {
  return name ? model_.actuator_index(name) : -1;
}
std::int32_t BulletPhysics::body_index(const char* name) const noexcept {
  return name ? model_.body_index(name) : -1;
}
std::int32_t BulletPhysics::site_index(const char* name) const noexcept {
  return name ? model_.site_index(name) : -1;
}
std::int32_t BulletPhysics::tendon_index(const char* name) const noexcept {
  return name ? model_.tendon_index(name) : -1;
}
const char* BulletPhysics::joint_name(std::int32_t joint) const noexcept {
  return name_of(model_.joints, joint);
}
const char* BulletPhysics::actuator_name(std::int32_t actuator) const noexcept {
  return name_of(model_.actuators, actuator);
}
const char* BulletPhysics::body_name(std::int32_t body) const noexcept {
  return name_of(model_.bodies, body);
}
JointType BulletPhysics::joint_type(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].type;
}
std::int32_t BulletPhysics::actuator_joint(std::int32_t actuator) const noexcept {
  if (actuator < 0 || actuator >= info_.nu) return -1;
  return model_.actuators[static_cast<std::size_t>(actuator)].joint;
}
std::int32_t BulletPhysics::joint_qpos_address(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].qpos_address;
}
std::int32_t BulletPhysics::joint_dof_address(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].dof_address;
}
void BulletPhysics::actuator_ctrl_range(std::int32_t actuator, double* low,
                                        double* high) const noexcept {
  const auto& a = model_.actuators[static_cast<std::size_t>(actuator)];
  if (a.ctrllimited) {
    *low = a.ctrlrange[0];
    *high = a.ctrlrange[1];
  } else {
    *low = -std::numeric_limits<double>::infinity();
    *high = std::numeric_limits<double>::infinity();
  }
}
double BulletPhysics::body_mass(std::int32_t body) const noexcept {
  return model_.bodies[static_cast<std::size_t>(body)].mass;
}
void BulletPhysics::initial_qpos(double* out) const noexcept {
  std::copy_n(model_.qpos0.begin(), model_.nq, out);
}

bool BulletPhysics::set_scales(const PhysicsScales& scales) noexcept {
  for (double v : {scales.mass, scales.friction, scales.actuator}) {
    if (!std::isfinite(v) || v <= 0.0) return false;
  }
  pending_ = scales;
  return true;
}

void BulletPhysics::reset(const double* qpos, const double* qvel) noexcept {
  // The world is kept: set_state forgets Bullet's collision history (manifolds, pairs,
  // broadphase), so an episode is the same as in a freshly built world, bit for bit (tested).
  // New scales rebuild it (the link frames depend on the inertias). The model was built once with
  // these options, so this cannot throw on a model that loaded; if it did, the previous world and
  // scales are kept.
  const bool rescale = pending_.mass != applied_.mass || pending_.friction != applied_.friction ||
                       pending_.actuator != applied_.actuator;
  if (rescale) {
    try {
      world_ = std::make_unique<World>(model_, options_, pending_);
      applied_ = pending_;
    } catch (...) {
      pending_ = applied_;
    }
  }
  time_ = 0.0;
  std::fill(ctrl_.begin(), ctrl_.end(), 0.0);
  world_->set_state(qpos, qvel);
}

void BulletPhysics::set_controls(const double* ctrl) noexcept {
  std::copy_n(ctrl, ctrl_.size(), ctrl_.begin());
}
void BulletPhysics::controls(double* out) const noexcept {
  std::copy(ctrl_.begin(), ctrl_.end(), out);
}

bool BulletPhysics::step(std::int32_t n) noexcept {
  const int sub = world_->substeps();
  for (std::int32_t i = 0; i < n; ++i) {
    for (int k = 0; k < sub; ++k) {
      world_->apply_forces(ctrl_.data());
      world_->step_once();
    }
    time_ += model_.option.timestep;
  }
  world_->update_bodies();
  return world_->state_finite();
}

void BulletPhysics::qpos(double* out) const noexcept { world_->get_qpos(out); }
void BulletPhysics::qvel(double* out) const noexcept { world_->get_qvel(out); }

void BulletPhysics::body_state(std::int32_t body, BodyState* out) const noexcept {
  const btTransform& x = world_->body_frame(body);
  const btQuaternion r = x.getRotation();
  const btVector3& c = world_->body_com(body);
  const btVector3& v = world_->body_linvel(body);
  const btVector3& w = world_->body_angvel(body);
  for (int k = 0; k < 3; ++k) {
    out->pos[k] = x.getOrigin()[k];
    out->com[k] = c[k];
    out->linvel[k] = v[k];
    out->angvel[k] = w[k];
  }
  out->quat[0] = r.w();
  out->quat[1] = r.x();
  out->quat[2] = r.y();
  out->quat[3] = r.z();
}

void BulletPhysics::site_position(std::int32_t site, double* out3) const noexcept {
  const auto& s = model_.sites[static_cast<std::size_t>(site)];
  const btVector3 p = world_->body_frame(s.body) * btVector3(s.pos[0], s.pos[1], s.pos[2]);
  for (int k = 0; k < 3; ++k) out3[k] = p[k];
}

std::int32_t BulletPhysics::quantity(const char* name) noexcept {
  if (!name) return -1;
  return quantities::id_of(name);
}

std::size_t BulletPhysics::quantity_size(std::int32_t id) const noexcept {
  const auto nbody = static_cast<std::size_t>(info_.nbody);
  switch (id) {
    case kSubtreeCom:
      return 3 * nbody;
    case kQfrcActuator:
    case kQfrcConstraint:
      return static_cast<std::size_t>(info_.nv);
    case kCfrcExt:
    case kCvel:
      return 6 * nbody;
    case kCinert:
      return 10 * nbody;
    case kTenLength:
    case kTenVelocity:
      return static_cast<std::size_t>(info_.ntendon);
    default:
      return 0;
  }
}

void BulletPhysics::read_quantity(std::int32_t id, double* out) const noexcept {
  switch (id) {
    case kSubtreeCom:
      world_->subtree_com(out);
      break;
    case kQfrcActuator:
      world_->actuator_forces(ctrl_.data(), out);
      break;
    case kCfrcExt:
      world_->contact_forces(out);
      break;
    case kQfrcConstraint:
      world_->constraint_forces(out);
      break;
    case kCinert:
      world_->com_inertia(out);
      break;
    case kCvel:
      world_->com_velocity(out);
      break;
    case kTenLength:
    case kTenVelocity: {
      std::vector<double> x(static_cast<std::size_t>(id == kTenLength ? info_.nq : info_.nv));
      if (id == kTenLength) {
        world_->get_qpos(x.data());
      } else {
        world_->get_qvel(x.data());
      }
      for (std::size_t t = 0; t < model_.tendons.size(); ++t) {
        double sum = 0.0;
        for (const auto& [joint, coef] : model_.tendons[t].joints) {
          const auto& j = model_.joints[static_cast<std::size_t>(joint)];
          sum +=
              coef * x[static_cast<std::size_t>(id == kTenLength ? j.qpos_address : j.dof_address)];
        }
        out[t] = sum;
      }
      break;
    }
    default:
      break;
  }
}

}  // namespace onsac::bullet
