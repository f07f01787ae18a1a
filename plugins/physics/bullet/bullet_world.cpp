#include "bullet_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace onsac::bullet {
namespace {

constexpr double kMinVal = 1e-15;  // MuJoCo's mjMINVAL

btVector3 vec(const mjcf::Vec3& v) { return btVector3(v[0], v[1], v[2]); }
btQuaternion quat(const mjcf::Quat& q) {  // MuJoCo (w x y z) -> Bullet (x y z w)
  btQuaternion r(q[1], q[2], q[3], q[0]);
  return r.normalized();
}
btTransform pose(const mjcf::Vec3& p, const mjcf::Quat& q) { return btTransform(quat(q), vec(p)); }

std::string where(const mjcf::Model& m, int line) {
  return (m.file.empty() ? std::string("<model>") : m.file) + ":" + std::to_string(line) + ": ";
}

// An ellipsoid with an exact support mapping: support(v) = S^2 v / |S v|, S = diag(radii).
class EllipsoidShape final : public btConvexInternalShape {
 public:
  explicit EllipsoidShape(const btVector3& radii) : radii_(radii) {
    m_shapeType = CUSTOM_CONVEX_SHAPE_TYPE;
    setMargin(0.0);
  }
  btVector3 localGetSupportingVertexWithoutMargin(const btVector3& v) const override {
    const btVector3 sv = radii_ * v;
    const btScalar n = sv.length();
    if (n < SIMD_EPSILON) return btVector3(radii_.x(), 0, 0);
    return radii_ * sv / n;
  }
  btVector3 localGetSupportingVertex(const btVector3& v) const override {
    return localGetSupportingVertexWithoutMargin(v);
  }
  void batchedUnitVectorGetSupportingVertexWithoutMargin(const btVector3* v, btVector3* out,
                                                         int n) const override {
    for (int i = 0; i < n; ++i) out[i] = localGetSupportingVertexWithoutMargin(v[i]);
  }
  void getAabb(const btTransform& t, btVector3& lo, btVector3& hi) const override {
    // Half extent along world axis k: |R^T e_k * radii|.
    const btMatrix3x3& r = t.getBasis();
    btVector3 ext;
    for (int k = 0; k < 3; ++k) ext[k] = (r.getRow(k) * radii_).length();
    lo = t.getOrigin() - ext;
    hi = t.getOrigin() + ext;
  }
  void calculateLocalInertia(btScalar mass, btVector3& inertia) const override {
    const btVector3 s = radii_ * radii_;
    inertia = btVector3(s.y() + s.z(), s.x() + s.z(), s.x() + s.y()) * (mass / 5.0);
  }
  const char* getName() const override { return "onsac ellipsoid"; }

 private:
  btVector3 radii_;
};

// MuJoCo's pair filter: contype/conaffinity, no contact inside one weld body, and none between a
// weld body and its parent's (unless one of them is the world).
struct PairFilter final : btOverlapFilterCallback {
  bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override {
    const auto* o0 = static_cast<const btCollisionObject*>(p0->m_clientObject);
    const auto* o1 = static_cast<const btCollisionObject*>(p1->m_clientObject);
    const auto* d0 = o0 ? static_cast<const ColliderData*>(o0->getUserPointer()) : nullptr;
    const auto* d1 = o1 ? static_cast<const ColliderData*>(o1->getUserPointer()) : nullptr;
    if (!d0 || !d1) {
      return (p0->m_collisionFilterGroup & p1->m_collisionFilterMask) != 0 &&
             (p1->m_collisionFilterGroup & p0->m_collisionFilterMask) != 0;
    }
    if (!((d0->contype & d1->conaffinity) || (d1->contype & d0->conaffinity))) return false;
    if (d0->weld == d1->weld) return false;
    if (d0->weld != 0 && d1->weld != 0 &&
        (d0->weld == d1->weld_parent || d0->weld_parent == d1->weld)) {
      return false;
    }
    return true;
  }
};

// Friction as MuJoCo combines it: the larger sliding coefficient of the two geoms, frictionless
// when both geoms have condim 1 (the pair takes the larger condim). Torsional and rolling friction
// (condim 4 and 6) are not modelled.
// The rule comes with the colliders (both of one world), not from a global: worlds of different
// options may live in one process.
bool contact_added(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int, int i0,
                   const btCollisionObjectWrapper* w1, int, int i1) {
  const auto* d0 = static_cast<const ColliderData*>(w0->getCollisionObject()->getUserPointer());
  const auto* d1 = static_cast<const ColliderData*>(w1->getCollisionObject()->getUserPointer());
  if (!d0 || !d1) return false;
  auto index = [](const ColliderData* d, int i) {
    return (i >= 0 && i < static_cast<int>(d->friction.size())) ? i : 0;
  };
  const int a = index(d0, i0), b = index(d1, i1);
  const int condim = std::max(d0->condim[a], d1->condim[b]);
  const double mu = d0->multiply_friction ? d0->friction[a] * d1->friction[b]
                                          : std::max(d0->friction[a], d1->friction[b]);
  cp.m_combinedFriction = condim <= 1 ? 0.0 : mu;
  cp.m_combinedRollingFriction = 0.0;
  cp.m_combinedSpinningFriction = 0.0;
  cp.m_combinedRestitution = 0.0;
  return true;
}

// The armature of one joint as a row of Bullet's constraint solver, so that contacts and limits
// see MuJoCo's mass matrix M + A instead of Bullet's M. The solver starts from the unconstrained
// velocities v* (Bullet's articulated-body pass, with the correction torque of apply_armature:
// v* = v + h (M + A)^-1 f) and adds impulses p = J^T lambda of contacts and limits; MuJoCo's step
// is (M + A) (v+ - v*) = p. This row adds, on the joint's dof, the impulse lambda_a =
// -A (v+_j - v*_j), i.e. a velocity row "v+_j = v*_j" with compliance 1/A (CFM), no bounds:
// then M (v+ - v*) = p + e_j lambda_a, which is MuJoCo's equation. Without another constraint the
// row's error is zero and it applies nothing, so free motion keeps the exact correction torque.
class ArmatureRow final : public btMultiBodyConstraint {
 public:
  ArmatureRow(btMultiBody* mb, int link, double armature)
      : btMultiBodyConstraint(mb, mb, link, link, 1, false, MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR),
        armature_(armature) {
    m_maxAppliedImpulse = BT_LARGE_FLOAT;
  }
  void finalizeMultiDof() override {
    allocateJacobiansMultiDof();
    m_numDofsFinalized = m_jacSizeBoth;
    std::fill(jacobianA(0), jacobianA(0) + m_jacSizeBoth, 0.0);  // also clears jacobianB(0)
    jacobianA(0)[6 + m_bodyA->getLink(m_linkA).m_dofOffset] = 1.0;
  }
  int getIslandIdA() const override { return island(); }
  int getIslandIdB() const override { return island(); }
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
    btMultiBodySolverConstraint& row = rows.expandNonInitializing();
    row.m_orgConstraint = this;
    row.m_orgDofIndex = 0;
    const int dof = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
    const double v = m_bodyA->getVelocityVector()[dof];
    const btVector3 zero(0, 0, 0);
    fillMultiBodyConstraint(row, data, jacobianA(0), jacobianB(0), zero, zero, zero, zero, 0.0,
                            info, -BT_LARGE_FLOAT, BT_LARGE_FLOAT, false, 1.0, false, v);
    // The joint-space response of a unit impulse on the dof: (M^-1)_jj.
    const double d = data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex + dof];
    const double compliance = 1.0 / armature_;
    row.m_jacDiagABInv = 1.0 / (d + compliance);
    row.m_cfm = compliance * row.m_jacDiagABInv;
    row.m_rhs = 0.0;  // target velocity v*_j: no error before the other rows act
    row.m_rhsPenetration = 0.0;
    row.m_lowerLimit = -BT_LARGE_FLOAT;
    row.m_upperLimit = BT_LARGE_FLOAT;
  }
  void debugDraw(btIDebugDraw*) override {}

 private:
  int island() const {
    if (const btMultiBodyLinkCollider* col = m_bodyA->getBaseCollider()) return col->getIslandTag();
    for (int i = 0; i < m_bodyA->getNumLinks(); ++i) {
      if (m_bodyA->getLink(i).m_collider) return m_bodyA->getLink(i).m_collider->getIslandTag();
    }
    return -1;
  }
  double armature_;
};

// The joint-limit ERP that relaxes a limit violation with MuJoCo's time constant: Bullet removes
// erp * violation per step of h, i.e. a relaxation time h / erp, and MuJoCo's soft limit relaxes
// in solreflimit[0] (0.02 s by default). Bullet has one ERP for all limits: the shortest time
// constant of the limited joints.
double limit_erp(const mjcf::Model& m, double h) {
  double timeconst = 0.0;
  for (const auto& j : m.joints) {
    if (!j.limited || j.solreflimit[0] <= 0.0) continue;
    timeconst = timeconst > 0.0 ? std::min(timeconst, j.solreflimit[0]) : j.solreflimit[0];
  }
  if (timeconst <= 0.0) timeconst = 0.02;  // MuJoCo's default
  return std::min(1.0, h / timeconst);
}

// Inertia tensor (world axes) of principal moments `d` along the columns of `r`.
btMatrix3x3 tensor(const btMatrix3x3& r, const btVector3& d) {
  btMatrix3x3 diag(d.x(), 0, 0, 0, d.y(), 0, 0, 0, d.z());
  return r * diag * r.transpose();
}

}  // namespace

std::string precision_mismatch() {
  if (sizeof(btScalar) == sizeof(double)) {
    // The headers say double; make the library prove it: btBoxShape's constructor is compiled
    // into libBulletCollision, and a single-precision build would misread the extents.
    const btBoxShape probe(btVector3(1.0, 2.0, 3.0));
    const btVector3 e = probe.getHalfExtentsWithMargin();
    if (e.x() == 1.0 && e.y() == 2.0 && e.z() == 3.0) return {};
    return "the Bullet library does not match its headers: the headers use double precision "
           "but the library misreads a btBoxShape; link the *-float64 libraries";
  }
  return "the bullet plugin was built with single-precision Bullet (sizeof(btScalar) = " +
         std::to_string(sizeof(btScalar)) +
         "); it needs the double-precision libraries (*-float64) and BT_USE_DOUBLE_PRECISION";
}

World::World(const mjcf::Model& model, const Options& options, const PhysicsScales& scales)
    : model_(model), options_(options) {
  if (std::string p = precision_mismatch(); !p.empty()) throw std::runtime_error(p);
  if (options_.substeps < 1) throw std::runtime_error("substeps must be at least 1");
  if (options_.friction_combine != "max" && options_.friction_combine != "multiply") {
    throw std::runtime_error("friction_combine must be 'max' or 'multiply', not '" +
                             options_.friction_combine + "'");
  }
  if (options_.armature != "exact" && options_.armature != "inertia" &&
      options_.armature != "ignore") {
    throw std::runtime_error("armature must be 'exact', 'inertia' or 'ignore', not '" +
                             options_.armature + "'");
  }
  for (auto& b : model_.bodies) {
    b.mass *= scales.mass;
    for (double& i : b.inertia) i *= scales.mass;
  }
  for (auto& g : model_.geoms) {
    for (double& f : g.friction) f *= scales.friction;
  }
  for (auto& a : model_.actuators) a.gear *= scales.actuator;
  h_ = model_.option.timestep / options_.substeps;
  build();
}

World::~World() {
  if (world_) {
    for (auto& c : limits_) world_->removeMultiBodyConstraint(c.get());
    for (auto& c : armature_rows_) world_->removeMultiBodyConstraint(c.get());
    for (auto& o : objects_) world_->removeCollisionObject(o.get());
    for (auto& mb : multibodies_) world_->removeMultiBody(mb.get());
  }
}

void World::build() {
  const mjcf::Model& m = model_;
  const int nbody = static_cast<int>(m.bodies.size());
  if (nbody == 0) throw std::runtime_error("the model has no world body");

  // Weld ids (MuJoCo's body_weldid) and the model-frame poses at qpos0.
  weld_.assign(nbody, 0);
  std::vector<btTransform> x(nbody), c(nbody);
  x[0].setIdentity();
  c[0].setIdentity();
  for (int b = 1; b < nbody; ++b) {
    const auto& body = m.bodies[b];
    weld_[b] = body.joint_count > 0 ? b : weld_[body.parent];
    x[b] = x[body.parent] * pose(body.pos, body.quat);
    c[b] = x[b] * pose(body.ipos, body.iquat);
  }

  body_.assign(nbody, BodyMap{});
  root_.assign(nbody, 0);
  for (int b = 1; b < nbody; ++b) {
    root_[b] = m.bodies[b].parent == 0 ? b : root_[m.bodies[b].parent];
  }
  dof_.assign(m.nv, DofMap{});
  for (int b = 0; b < nbody; ++b) {
    body_[b].world = x[b];
    body_[b].com = c[b].getOrigin();
    body_[b].com_in_body = vec(m.bodies[b].ipos);
    body_[b].mass = m.bodies[b].mass;
    body_[b].inertia = vec(m.bodies[b].inertia);
    body_[b].linvel.setZero();
    body_[b].angvel.setZero();
  }
  for (const auto& j : m.joints) {
    if (j.type == JointType::kBall) {
      throw std::runtime_error(where(m, j.line) + "joint '" + j.name +
                               "': ball joints are not supported by the bullet plugin");
    }
  }

  config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                      solver_.get(), config_.get());
  world_->setGravity(vec(m.option.gravity));
  filter_ = std::make_unique<PairFilter>();
  world_->getPairCache()->setOverlapFilterCallback(filter_.get());
  gContactAddedCallback = &contact_added;
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = options_.iterations;
  info.m_erp = options_.erp > 0.0 ? options_.erp : limit_erp(m, h_);
  info.m_erp2 = options_.erp2;
  info.m_frictionERP = options_.friction_erp;
  info.m_globalCfm = options_.cfm;
  info.m_splitImpulse = options_.split_impulse ? 1 : 0;
  info.m_splitImpulsePenetrationThreshold = options_.split_impulse_threshold;
  info.m_linearSlop = options_.linear_slop;

  // Geoms of one body as Bullet shapes; `in_frame` is the body frame in the shape's frame.
  auto make_shape = [&](const mjcf::Geom& g) -> btCollisionShape* {
    std::unique_ptr<btCollisionShape> s;
    const btVector3 size = vec(g.size);
    switch (g.type) {
      case mjcf::GeomType::kSphere:
        s = std::make_unique<btSphereShape>(size.x());
        break;
      case mjcf::GeomType::kCapsule:
        s = std::make_unique<btCapsuleShapeZ>(size.x(), 2.0 * size.y());
        break;
      case mjcf::GeomType::kCylinder: {
        auto cyl = std::make_unique<btCylinderShapeZ>(btVector3(size.x(), size.x(), size.y()));
        cyl->setMargin(std::min<double>(options_.shape_margin, 0.5 * size.x()));
        s = std::move(cyl);
        break;
      }
      case mjcf::GeomType::kBox: {
        auto box = std::make_unique<btBoxShape>(size);
        box->setMargin(std::min<double>(options_.shape_margin, 0.5 * size[size.minAxis()]));
        s = std::move(box);
        break;
      }
      case mjcf::GeomType::kEllipsoid:
        s = std::make_unique<EllipsoidShape>(size);
        break;
      case mjcf::GeomType::kPlane:
        s = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
        break;
    }
    shapes_.push_back(std::move(s));
    return shapes_.back().get();
  };
  auto collider_data = [&](int b) {
    auto d = std::make_unique<ColliderData>();
    d->body = b;
    d->weld = weld_[b];
    d->weld_parent = weld_[b] == 0 ? 0 : weld_[m.bodies[weld_[b]].parent];
    d->multiply_friction = options_.friction_combine == "multiply";
    collider_data_.push_back(std::move(d));
    return collider_data_.back().get();
  };

  // Static geoms (the world and bodies welded to it): one collision object each.
  for (int b = 0; b < nbody; ++b) {
    if (weld_[b] != 0) continue;
    const auto& body = m.bodies[b];
    for (int k = 0; k < body.geom_count; ++k) {
      const auto& g = m.geoms[body.geom_first + k];
      auto obj = std::make_unique<btCollisionObject>();
      obj->setCollisionShape(make_shape(g));
      obj->setWorldTransform(x[b] * pose(g.pos, g.quat));
      obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT |
                             btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
      ColliderData* d = collider_data(b);
      d->contype = g.contype;
      d->conaffinity = g.conaffinity;
      d->friction = {g.friction[0]};
      d->condim = {g.condim};
      obj->setUserPointer(d);
      world_->addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                                 btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
      filters_.emplace_back(btBroadphaseProxy::StaticFilter,
                            btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
      objects_.push_back(std::move(obj));
    }
  }

  // Trees: a body with joints whose parent is static starts one.
  std::vector<int> tree_of(nbody, -1);
  for (int b = 1; b < nbody; ++b) {
    if (weld_[b] == 0) continue;
    const int parent = m.bodies[b].parent;
    if (weld_[parent] == 0) {
      tree_of[b] = static_cast<int>(trees_.size());
      trees_.push_back(Tree{});
    } else {
      tree_of[b] = tree_of[parent];
    }
  }

  const bool use_armature = options_.armature == "inertia";
  for (int t = 0; t < static_cast<int>(trees_.size()); ++t) {
    Tree& tree = trees_[t];
    int root = -1;
    for (int b = 1; b < nbody && root < 0; ++b) {
      if (tree_of[b] == t) root = b;
    }
    const auto& rb = m.bodies[root];
    const bool floating = m.joints[rb.joint_first].type == JointType::kFree;
    if (floating && rb.joint_count != 1) {
      throw std::runtime_error(where(m, rb.line) + "body '" + rb.name +
                               "': a free joint must be the body's only joint");
    }
    // Links: one per joint of every body (one fixed link for a body without joints), except the
    // floating root, which is the base.
    struct LinkPlan {
      int body, joint;  // joint -1: fixed link
      bool carries_mass;
      btTransform frame;  // world frame at qpos0
      btVector3 inertia;  // principal moments
      double mass;
    };
    std::vector<LinkPlan> plan;
    std::vector<int> body_link(nbody, -2);
    for (int b = root; b < nbody; ++b) {
      if (tree_of[b] != t) continue;
      const auto& body = m.bodies[b];
      if (b == root && floating) {
        body_link[b] = -1;
        continue;
      }
      const int k = std::max(body.joint_count, 1);
      const btMatrix3x3 body_inertia = tensor(c[b].getBasis(), vec(body.inertia));
      for (int i = 0; i < k; ++i) {
        const int j = body.joint_count > 0 ? body.joint_first + i : -1;
        for (int jj = 0; j >= 0 && jj < 1; ++jj) {
          if (m.joints[j].type == JointType::kFree) {
            throw std::runtime_error(where(m, m.joints[j].line) + "joint '" + m.joints[j].name +
                                     "': a free joint is only supported on a root body");
          }
        }
        const bool last = i == k - 1;
        btMatrix3x3 inertia = last ? body_inertia : btMatrix3x3(0, 0, 0, 0, 0, 0, 0, 0, 0);
        if (j >= 0 && use_armature && m.joints[j].type == JointType::kHinge &&
            m.joints[j].armature > 0.0) {
          const btVector3 u = (x[b].getBasis() * vec(m.joints[j].axis)).normalized();
          for (int r = 0; r < 3; ++r) {
            for (int s = 0; s < 3; ++s) inertia[r][s] += m.joints[j].armature * u[r] * u[s];
          }
        }
        btMatrix3x3 axes = c[b].getBasis();
        btVector3 moments(0, 0, 0);
        if (!(inertia[0][0] == 0 && inertia[1][1] == 0 && inertia[2][2] == 0)) {
          btMatrix3x3 d = inertia, rot;
          d.diagonalize(rot, 1e-14, 100);
          axes = rot;
          if (axes.determinant() < 0)
            axes.setValue(-axes[0][0], axes[0][1], axes[0][2], -axes[1][0], axes[1][1], axes[1][2],
                          -axes[2][0], axes[2][1], axes[2][2]);
          moments = btVector3(d[0][0], d[1][1], d[2][2]);
          for (int q = 0; q < 3; ++q) moments[q] = std::max<btScalar>(moments[q], 0.0);
        }
        plan.push_back(LinkPlan{b, j, last, btTransform(axes, c[b].getOrigin()), moments,
                                last ? body.mass : 0.0});
      }
      body_link[b] = static_cast<int>(plan.size()) - 1;
    }

    const int nlinks = static_cast<int>(plan.size());
    btTransform base_frame = c[root];
    double base_mass = 0.0;
    btVector3 base_inertia(0, 0, 0);
    if (floating) {
      const auto& fj = m.joints[rb.joint_first];
      if (fj.damping != 0.0 || fj.stiffness != 0.0 || fj.armature != 0.0) {
        throw std::runtime_error(where(m, fj.line) + "joint '" + fj.name +
                                 "': damping, stiffness and armature on a free joint are not "
                                 "supported by the bullet plugin");
      }
      base_mass = rb.mass;
      base_inertia = vec(rb.inertia);
      tree.free_body = root;
      tree.free_qpos = fj.qpos_address;
      tree.free_dof = fj.dof_address;
      for (int d = 0; d < 6; ++d) dof_[fj.dof_address + d].tree = t;
    }
    auto mb = std::make_unique<btMultiBody>(nlinks, base_mass, base_inertia, !floating, false);
    mb->setBaseWorldTransform(base_frame);
    tree.mb = mb.get();
    tree.link_body.assign(nlinks, -1);

    auto frame_of = [&](int link) -> const btTransform& {
      return link < 0 ? base_frame : plan[link].frame;
    };
    std::vector<int> prev_link(nbody, -1);  // per body: its last link so far
    for (int l = 0; l < nlinks; ++l) {
      const LinkPlan& p = plan[l];
      const auto& body = m.bodies[p.body];
      tree.link_body[l] = p.body;
      int parent;
      if (l > 0 && plan[l - 1].body == p.body) {
        parent = l - 1;
      } else {
        const int pb = body.parent;
        parent = (tree_of[pb] == t) ? body_link[pb] : -1;
      }
      const btTransform& wp = frame_of(parent);
      const btTransform& wl = p.frame;
      const btQuaternion parent_to_this = wl.getRotation().inverse() * wp.getRotation();
      const btMatrix3x3 rp_t = wp.getBasis().transpose(), rl_t = wl.getBasis().transpose();
      if (p.joint < 0) {
        mb->setupFixed(l, p.mass, p.inertia, parent, parent_to_this,
                       rp_t * (wl.getOrigin() - wp.getOrigin()), btVector3(0, 0, 0), true);
      } else {
        const auto& j = m.joints[p.joint];
        const btVector3 u = (x[p.body].getBasis() * vec(j.axis)).normalized();
        const btVector3 anchor = x[p.body] * vec(j.pos);
        if (j.type == JointType::kHinge) {
          mb->setupRevolute(l, p.mass, p.inertia, parent, parent_to_this, rl_t * u,
                            rp_t * (anchor - wp.getOrigin()), rl_t * (wl.getOrigin() - anchor),
                            false);
        } else {
          mb->setupPrismatic(l, p.mass, p.inertia, parent, parent_to_this, rl_t * u,
                             rp_t * (wl.getOrigin() - wp.getOrigin()), btVector3(0, 0, 0), false);
        }
        DofMap& d = dof_[j.dof_address];
        d.tree = t;
        d.link = l;
        d.qadr = j.qpos_address;
        d.ref = j.ref;
        d.damping = j.damping;
        d.stiffness = j.stiffness;
        d.springref = j.springref;
        d.slide = j.type == JointType::kSlide;
        if (options_.armature == "exact" && j.armature > 0.0) {
          tree.armature.emplace_back(l, j.armature);
          armature_rows_.push_back(std::make_unique<ArmatureRow>(mb.get(), l, j.armature));
        }
        if (j.limited) {
          auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(
              mb.get(), l, j.range[0] - j.ref, j.range[1] - j.ref);
          limit->setMaxAppliedImpulse(BT_LARGE_FLOAT);
          limits_.push_back(std::move(limit));
        }
      }
    }
    mb->finalizeMultiDof();
    mb->setLinearDamping(0.0);
    mb->setAngularDamping(0.0);
    mb->setMaxCoordinateVelocity(BT_LARGE_FLOAT);
    mb->setMaxAppliedImpulse(BT_LARGE_FLOAT);
    mb->setUseGyroTerm(true);
    mb->setHasSelfCollision(true);
    mb->setCanSleep(false);
    world_->addMultiBody(mb.get());

    // Body frames relative to their links, and one compound collider per body with geoms.
    for (int b = root; b < nbody; ++b) {
      if (tree_of[b] != t) continue;
      const int l = body_link[b];
      const btTransform& wl = frame_of(l);
      BodyMap& bm = body_[b];
      bm.tree = t;
      bm.link = l;
      bm.body_in_link = wl.inverse() * x[b];
      bm.inertial_in_link = wl.getBasis().transpose() * c[b].getBasis();
      const auto& body = m.bodies[b];
      if (body.geom_count == 0) continue;
      auto compound = std::make_unique<btCompoundShape>(false, body.geom_count);
      ColliderData* d = collider_data(b);
      for (int k = 0; k < body.geom_count; ++k) {
        const auto& g = m.geoms[body.geom_first + k];
        if (g.type == mjcf::GeomType::kPlane) {
          throw std::runtime_error(where(m, g.line) + "geom '" + g.name +
                                   "': planes are only supported on static bodies");
        }
        if (k > 0 && (g.contype != d->contype || g.conaffinity != d->conaffinity)) {
          throw std::runtime_error(where(m, g.line) + "geom '" + g.name +
                                   "': the bullet plugin needs the same contype and conaffinity "
                                   "on every geom of one body");
        }
        d->contype = g.contype;
        d->conaffinity = g.conaffinity;
        d->friction.push_back(g.friction[0]);
        d->condim.push_back(g.condim);
        compound->addChildShape(bm.body_in_link * pose(g.pos, g.quat), make_shape(g));
      }
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), l);
      col->setCollisionShape(compound.get());
      shapes_.push_back(std::move(compound));
      col->setWorldTransform(wl);
      col->setUserPointer(d);
      col->setCollisionFlags(col->getCollisionFlags() |
                             btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
      col->setActivationState(DISABLE_DEACTIVATION);
      world_->addCollisionObject(col.get(), btBroadphaseProxy::DefaultFilter,
                                 btBroadphaseProxy::AllFilter);
      filters_.emplace_back(btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
      if (l < 0) {
        mb->setBaseCollider(col.get());
      } else {
        mb->getLink(l).m_collider = col.get();
      }
      objects_.push_back(std::move(col));
    }
    multibodies_.push_back(std::move(mb));
  }
  for (auto& c2 : limits_) world_->addMultiBodyConstraint(c2.get());
  for (auto& c2 : armature_rows_) world_->addMultiBodyConstraint(c2.get());
  for (const auto& a : m.actuators) gear_.push_back(a.gear);
  std::vector<double> q0(m.qpos0), v0(static_cast<std::size_t>(m.nv), 0.0);
  if (static_cast<int>(q0.size()) != m.nq) q0.resize(static_cast<std::size_t>(m.nq), 0.0);
  set_state(q0.data(), v0.data());
}

void World::forget_contacts() {
  // Bullet's collision state carries history: the persistent manifolds (contact points and their
  // warm-start impulses), the overlapping pairs and their collision algorithms, in the order they
  // were found, and the broadphase's dynamic trees and proxy ids (which order the pairs). Removing
  // every collider destroys the pairs, their manifolds and algorithms; with no proxy left
  // resetPool() clears the trees and restarts the ids; adding the colliders back in build order
  // gives the broadphase, pair cache and dispatcher of a freshly built world.
  for (auto it = objects_.rbegin(); it != objects_.rend(); ++it) {
    world_->removeCollisionObject(it->get());
  }
  broadphase_->resetPool(dispatcher_.get());
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    world_->addCollisionObject(objects_[i].get(), filters_[i].first, filters_[i].second);
  }
}

void World::set_state(const double* qpos, const double* qvel) {
  given_qpos_.assign(qpos, qpos + model_.nq);
  given_qvel_.assign(qvel, qvel + model_.nv);
  for (Tree& tree : trees_) {
    btMultiBody* mb = tree.mb;
    if (tree.free_body >= 0) {
      double* q = given_qpos_.data() + tree.free_qpos;
      const double* v = qvel + tree.free_dof;
      // MuJoCo's mju_normalize4: idempotent (a unit quaternion within 1e-15 is left as it is),
      // so a state read back and set again is the same state.
      const double n = std::sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]);
      if (n < kMinVal) {
        q[3] = 1.0;
        q[4] = q[5] = q[6] = 0.0;
      } else if (std::abs(n - 1.0) > kMinVal) {
        for (int k = 3; k < 7; ++k) q[k] /= n;
      }
      const btQuaternion r(q[4], q[5], q[6], q[3]);
      const btTransform xb(r, btVector3(q[0], q[1], q[2]));
      const BodyMap& bm = body_[tree.free_body];
      const btTransform base = xb * bm.body_in_link.inverse();
      mb->setBaseWorldTransform(base);
      const btVector3 omega = xb.getBasis() * btVector3(v[3], v[4], v[5]);
      const btVector3 v_origin(v[0], v[1], v[2]);
      mb->setBaseOmega(omega);
      mb->setBaseVel(v_origin + omega.cross(base.getOrigin() - xb.getOrigin()));
    }
    mb->clearForcesAndTorques();
    mb->clearConstraintForces();
  }
  for (int d = 0; d < static_cast<int>(dof_.size()); ++d) {
    const DofMap& dm = dof_[d];
    if (dm.link < 0) continue;
    btMultiBody* mb = trees_[dm.tree].mb;
    mb->setJointPos(dm.link, qpos[dm.qadr] - dm.ref);
    mb->setJointVel(dm.link, qvel[d]);
  }
  stepped_ = false;
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> origins;
  for (Tree& tree : trees_) tree.mb->updateCollisionObjectWorldTransforms(w2l, origins);
  forget_contacts();  // after the colliders moved: the broadphase is rebuilt from these poses
  update_bodies();
}

void World::get_qpos(double* out) const {
  if (!stepped_) {  // as given to set_state (quaternions normalised), not re-measured
    std::copy(given_qpos_.begin(), given_qpos_.end(), out);
    return;
  }
  for (const Tree& tree : trees_) {
    if (tree.free_body < 0) continue;
    const btTransform xb = tree.mb->getBaseWorldTransform() * body_[tree.free_body].body_in_link;
    const btQuaternion r = xb.getRotation();
    double* q = out + tree.free_qpos;
    q[0] = xb.getOrigin().x();
    q[1] = xb.getOrigin().y();
    q[2] = xb.getOrigin().z();
    q[3] = r.w();
    q[4] = r.x();
    q[5] = r.y();
    q[6] = r.z();
  }
  for (const DofMap& dm : dof_) {
    if (dm.link < 0) continue;
    out[dm.qadr] = trees_[dm.tree].mb->getJointPos(dm.link) + dm.ref;
  }
}

void World::get_qvel(double* out) const {
  if (!stepped_) {
    std::copy(given_qvel_.begin(), given_qvel_.end(), out);
    return;
  }
  for (const Tree& tree : trees_) {
    if (tree.free_body < 0) continue;
    const btMultiBody* mb = tree.mb;
    const btTransform base = mb->getBaseWorldTransform();
    const btTransform xb = base * body_[tree.free_body].body_in_link;
    const btVector3 omega = mb->getBaseOmega();
    const btVector3 v = mb->getBaseVel() + omega.cross(xb.getOrigin() - base.getOrigin());
    const btVector3 w = xb.getBasis().transpose() * omega;
    double* qd = out + tree.free_dof;
    for (int k = 0; k < 3; ++k) {
      qd[k] = v[k];
      qd[3 + k] = w[k];
    }
  }
  for (int d = 0; d < static_cast<int>(dof_.size()); ++d) {
    const DofMap& dm = dof_[d];
    if (dm.link < 0) continue;
    out[d] = trees_[dm.tree].mb->getJointVel(dm.link);
  }
}

void World::actuator_forces(const double* ctrl, double* qfrc) const {
  std::fill(qfrc, qfrc + model_.nv, 0.0);
  for (std::size_t a = 0; a < model_.actuators.size(); ++a) {
    const auto& act = model_.actuators[a];
    if (act.joint < 0) continue;
    double u = ctrl[a];
    if (act.ctrllimited) u = std::clamp(u, act.ctrlrange[0], act.ctrlrange[1]);
    qfrc[model_.joints[static_cast<std::size_t>(act.joint)].dof_address] += gear_[a] * u;
  }
}

void World::apply_forces(const double* ctrl) {
  // Actuators, then the joint springs and dampers, as generalised forces per dof.
  for (std::size_t a = 0; a < model_.actuators.size(); ++a) {
    const auto& act = model_.actuators[a];
    if (act.joint < 0) continue;
    const DofMap& dm = dof_[static_cast<std::size_t>(
        model_.joints[static_cast<std::size_t>(act.joint)].dof_address)];
    if (dm.link < 0) continue;
    double u = ctrl[a];
    if (act.ctrllimited) u = std::clamp(u, act.ctrlrange[0], act.ctrlrange[1]);
    trees_[dm.tree].mb->addJointTorque(dm.link, gear_[a] * u);
  }
  for (const DofMap& dm : dof_) {
    if (dm.link < 0 || (dm.damping == 0.0 && dm.stiffness == 0.0)) continue;
    btMultiBody* mb = trees_[dm.tree].mb;
    const double q = mb->getJointPos(dm.link) + dm.ref;
    const double tau = -dm.damping * mb->getJointVel(dm.link) - dm.stiffness * (q - dm.springref);
    mb->addJointTorque(dm.link, tau);
  }
  // MuJoCo 2.2's inertia-box fluid model (mj_passive): per body, in its inertial frame.
  const double viscosity = model_.option.viscosity, density = model_.option.density;
  if (viscosity > 0.0 || density > 0.0) apply_fluid();
  // Armature last: its correction depends on every other force.
  for (Tree& tree : trees_) {
    if (!tree.armature.empty()) apply_armature(tree);
  }
}

void World::apply_fluid() {
  const double viscosity = model_.option.viscosity, density = model_.option.density;
  update_bodies();
  const double pi = 3.14159265358979323846;
  for (std::size_t b = 1; b < body_.size(); ++b) {
    const BodyMap& bm = body_[b];
    if (bm.tree < 0 || bm.mass < kMinVal) continue;
    const btVector3& in = bm.inertia;
    const double box[3] = {std::sqrt(std::max(kMinVal, in[1] + in[2] - in[0]) / bm.mass * 6.0),
                           std::sqrt(std::max(kMinVal, in[0] + in[2] - in[1]) / bm.mass * 6.0),
                           std::sqrt(std::max(kMinVal, in[0] + in[1] - in[2]) / bm.mass * 6.0)};
    btMultiBody* mb = trees_[static_cast<std::size_t>(bm.tree)].mb;
    const btTransform& wl =
        link_world_[static_cast<std::size_t>(link_offset_[bm.tree] + bm.link + 1)];
    const btMatrix3x3 ri = wl.getBasis() * bm.inertial_in_link;  // inertial frame in world
    const btVector3 w = ri.transpose() * bm.angvel;
    const btVector3 v =
        ri.transpose() * link_vel_[static_cast<std::size_t>(link_offset_[bm.tree] + bm.link + 1)];
    btVector3 torque(0, 0, 0), force(0, 0, 0);
    if (viscosity > 0.0) {
      const double diam = (box[0] + box[1] + box[2]) / 3.0;
      torque = w * (-pi * diam * diam * diam * viscosity);
      force = v * (-3.0 * pi * diam * viscosity);
    }
    if (density > 0.0) {
      for (int k = 0; k < 3; ++k) {
        const int j = (k + 1) % 3, l = (k + 2) % 3;
        force[k] -= 0.5 * density * box[j] * box[l] * std::abs(v[k]) * v[k];
        const double bj2 = box[j] * box[j], bl2 = box[l] * box[l];
        torque[k] -= density * box[k] * (bj2 * bj2 + bl2 * bl2) * std::abs(w[k]) * w[k] / 64.0;
      }
    }
    if (bm.link < 0) {
      mb->addBaseForce(ri * force);
      mb->addBaseTorque(ri * torque);
    } else {
      mb->addLinkForce(bm.link, ri * force);
      mb->addLinkTorque(bm.link, ri * torque);
    }
  }
}

// MuJoCo adds armature a_i to the diagonal of the mass matrix: (M + A) qdd = f. Bullet solves
// M qdd = f. With the correction torque t = -A y, where y solves (I + M^-1 A) y = M^-1 f on the
// armature dofs, Bullet's next step integrates M^-1 (f + t) = y, MuJoCo's acceleration. M^-1 f
// comes from Bullet's articulated-body pass with the current forces (plus gravity, which the world
// adds only inside its step), M^-1 A from one unit-force response per armature dof. Constraint
// impulses (contacts, limits) still see M alone.
void World::apply_armature(Tree& tree) {
  btMultiBody* mb = tree.mb;
  const btVector3 g = world_->getGravity();
  const bool floating = tree.free_body >= 0;
  if (floating) mb->addBaseForce(g * mb->getBaseMass());
  for (int l = 0; l < mb->getNumLinks(); ++l) mb->addLinkForce(l, g * mb->getLinkMass(l));
  mb->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r_, scratch_v_, scratch_m_,
                                                           false, false, false);
  const int ndof = mb->getNumDofs();
  const std::size_t k = tree.armature.size();
  qdd0_.resize(k);
  for (std::size_t i = 0; i < k; ++i) {
    const int off = mb->getLink(tree.armature[i].first).m_dofOffset;
    qdd0_[i] = scratch_r_[ndof + 6 + off];
  }
  if (floating) mb->addBaseForce(-g * mb->getBaseMass());
  for (int l = 0; l < mb->getNumLinks(); ++l) mb->addLinkForce(l, -g * mb->getLinkMass(l));
  // K = I + (M^-1)_SS A_S, row-major k x k.
  unit_force_.assign(static_cast<std::size_t>(6 + ndof), 0.0);
  response_.resize(static_cast<std::size_t>(6 + ndof));
  system_.assign(k * (k + 1), 0.0);
  for (std::size_t c = 0; c < k; ++c) {
    const int off = mb->getLink(tree.armature[c].first).m_dofOffset;
    unit_force_[static_cast<std::size_t>(6 + off)] = 1.0;
    mb->calcAccelerationDeltasMultiDof(unit_force_.data(), response_.data(), scratch_r2_,
                                       scratch_v2_);
    unit_force_[static_cast<std::size_t>(6 + off)] = 0.0;
    for (std::size_t r = 0; r < k; ++r) {
      const int roff = mb->getLink(tree.armature[r].first).m_dofOffset;
      system_[r * (k + 1) + c] =
          response_[static_cast<std::size_t>(6 + roff)] * tree.armature[c].second +
          (r == c ? 1.0 : 0.0);
    }
  }
  for (std::size_t r = 0; r < k; ++r) system_[r * (k + 1) + k] = qdd0_[r];
  // Gaussian elimination with partial pivoting on the augmented matrix [K | qdd0].
  for (std::size_t c = 0; c < k; ++c) {
    std::size_t pivot = c;
    for (std::size_t r = c + 1; r < k; ++r) {
      if (std::abs(system_[r * (k + 1) + c]) > std::abs(system_[pivot * (k + 1) + c])) pivot = r;
    }
    if (pivot != c) {
      for (std::size_t q = 0; q <= k; ++q) {
        std::swap(system_[c * (k + 1) + q], system_[pivot * (k + 1) + q]);
      }
    }
    const double d = system_[c * (k + 1) + c];
    for (std::size_t r = c + 1; r < k; ++r) {
      const double f = system_[r * (k + 1) + c] / d;
      if (f == 0.0) continue;
      for (std::size_t q = c; q <= k; ++q) system_[r * (k + 1) + q] -= f * system_[c * (k + 1) + q];
    }
  }
  for (std::size_t i = k; i-- > 0;) {
    double y = system_[i * (k + 1) + k];
    for (std::size_t q = i + 1; q < k; ++q)
      y -= system_[i * (k + 1) + q] * system_[q * (k + 1) + k];
    system_[i * (k + 1) + k] = y / system_[i * (k + 1) + i];
  }
  for (std::size_t i = 0; i < k; ++i) {
    mb->addJointTorque(tree.armature[i].first, -tree.armature[i].second * system_[i * (k + 1) + k]);
  }
}

void World::update_bodies() {
  link_offset_.resize(trees_.size());
  std::size_t total = 0;
  for (std::size_t t = 0; t < trees_.size(); ++t) {
    link_offset_[t] = static_cast<int>(total);
    total += static_cast<std::size_t>(trees_[t].mb->getNumLinks()) + 1;
  }
  link_world_.resize(total);
  link_vel_.resize(total);
  omega_.resize(total);
  vel_.resize(total);
  for (std::size_t t = 0; t < trees_.size(); ++t) {
    const btMultiBody* mb = trees_[t].mb;
    const std::size_t o = static_cast<std::size_t>(link_offset_[t]);
    const int n = mb->getNumLinks();
    // Poses: Bullet's forward kinematics (world-to-local rotations and COM origins).
    std::vector<btQuaternion>& w2l = w2l_;
    w2l.resize(static_cast<std::size_t>(n) + 1);
    w2l[0] = mb->getWorldToBaseRot();
    link_world_[o] = btTransform(w2l[0].inverse(), mb->getBasePos());
    for (int k = 0; k < n; ++k) {
      const int parent = mb->getParent(k);
      const std::size_t i = static_cast<std::size_t>(k) + 1,
                        p = static_cast<std::size_t>(parent + 1);
      w2l[i] = mb->getParentToLocalRot(k) * w2l[p];
      const btQuaternion l2w = w2l[i].inverse();
      link_world_[o + i] =
          btTransform(l2w, link_world_[o + p].getOrigin() + quatRotate(l2w, mb->getRVector(k)));
    }
    // Velocities: local spatial velocities of the link COMs, rotated to the world.
    mb->compTreeLinkVelocities(&omega_[o], &vel_[o]);
    for (int k = 0; k <= n; ++k) {
      const std::size_t i = o + static_cast<std::size_t>(k);
      const btMatrix3x3& r = link_world_[i].getBasis();
      omega_[i] = r * omega_[i];
      link_vel_[i] = r * vel_[i];
    }
  }
  for (std::size_t b = 1; b < body_.size(); ++b) {
    BodyMap& bm = body_[b];
    if (bm.tree < 0) continue;
    const std::size_t i = static_cast<std::size_t>(link_offset_[bm.tree] + bm.link + 1);
    const btTransform& wl = link_world_[i];
    bm.world = wl * bm.body_in_link;
    bm.com = wl * (bm.body_in_link * bm.com_in_body);
    bm.angvel = omega_[i];
    const btVector3 v_com = link_vel_[i] + omega_[i].cross(bm.com - wl.getOrigin());
    bm.linvel = v_com + omega_[i].cross(bm.world.getOrigin() - bm.com);
  }
}

bool World::state_finite() const {
  for (const Tree& tree : trees_) {
    const btMultiBody* mb = tree.mb;
    const btVector3 p = mb->getBasePos(), v = mb->getBaseVel(), w = mb->getBaseOmega();
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k]) || !std::isfinite(v[k]) || !std::isfinite(w[k])) return false;
    }
    const btQuaternion r = mb->getWorldToBaseRot();
    if (!std::isfinite(r.x()) || !std::isfinite(r.y()) || !std::isfinite(r.z()) ||
        !std::isfinite(r.w())) {
      return false;
    }
    for (int k = 0; k < mb->getNumLinks(); ++k) {
      if (mb->getLink(k).m_jointType == btMultibodyLink::eFixed) continue;
      if (!std::isfinite(mb->getJointPos(k)) || !std::isfinite(mb->getJointVel(k))) return false;
    }
  }
  return true;
}

void World::subtree_com(double* out) const {
  const auto n = body_.size();
  std::vector<double> mass(n, 0.0);
  std::vector<btVector3> moment(n, btVector3(0, 0, 0));
  for (std::size_t b = 0; b < n; ++b) {
    mass[b] = body_[b].mass;
    moment[b] = body_[b].com * body_[b].mass;
  }
  for (std::size_t b = n - 1; b > 0; --b) {
    const auto p = static_cast<std::size_t>(model_.bodies[b].parent);
    mass[p] += mass[b];
    moment[p] += moment[b];
  }
  for (std::size_t b = 0; b < n; ++b) {
    const btVector3 c = mass[b] < kMinVal ? body_[b].com : moment[b] / mass[b];
    for (int k = 0; k < 3; ++k) out[3 * b + static_cast<std::size_t>(k)] = c[k];
  }
}

void World::contact_forces(double* out) const {
  const auto n = body_.size();
  std::fill(out, out + 6 * n, 0.0);
  std::vector<double> com(3 * n);
  subtree_com(com.data());
  auto root_com = [&](int b) {
    const double* c = com.data() + 3 * static_cast<std::size_t>(root_[static_cast<std::size_t>(b)]);
    return btVector3(c[0], c[1], c[2]);
  };
  auto add = [&](int b, const btVector3& point, const btVector3& f) {
    if (b <= 0) return;
    const btVector3 torque = (point - root_com(b)).cross(f);
    double* row = out + 6 * static_cast<std::size_t>(b);
    for (int k = 0; k < 3; ++k) {
      row[k] += torque[k];
      row[3 + k] += f[k];
    }
  };
  for (int i = 0; i < dispatcher_->getNumManifolds(); ++i) {
    const btPersistentManifold* pm =
        const_cast<btCollisionDispatcher*>(dispatcher_.get())->getManifoldByIndexInternal(i);
    const auto* d0 = static_cast<const ColliderData*>(pm->getBody0()->getUserPointer());
    const auto* d1 = static_cast<const ColliderData*>(pm->getBody1()->getUserPointer());
    if (!d0 || !d1) continue;
    for (int k = 0; k < pm->getNumContacts(); ++k) {
      const btManifoldPoint& cp = pm->getContactPoint(k);
      const btVector3 impulse = cp.m_normalWorldOnB * cp.m_appliedImpulse +
                                cp.m_lateralFrictionDir1 * cp.m_appliedImpulseLateral1 +
                                cp.m_lateralFrictionDir2 * cp.m_appliedImpulseLateral2;
      if (impulse.isZero()) continue;
      const btVector3 f = impulse / h_;  // on body 0
      const btVector3 point = 0.5 * (cp.getPositionWorldOnA() + cp.getPositionWorldOnB());
      add(d0->body, point, f);
      add(d1->body, point, -f);
    }
  }
}

void World::com_inertia(double* out) const {
  const auto n = body_.size();
  std::vector<double> com(3 * n);
  subtree_com(com.data());
  for (std::size_t b = 0; b < n; ++b) {
    double* r = out + 10 * b;
    std::fill(r, r + 10, 0.0);
    if (b == 0) continue;
    const BodyMap& bm = body_[b];
    const std::size_t root = static_cast<std::size_t>(root_[b]);
    const btVector3 c(com[3 * root], com[3 * root + 1], com[3 * root + 2]);
    const btVector3 d = bm.com - c;
    const double m = bm.mass;
    btMatrix3x3 rot = bm.world.getBasis() * btMatrix3x3(pose_quat(b));
    const btMatrix3x3 i =
        rot * btMatrix3x3(bm.inertia.x(), 0, 0, 0, bm.inertia.y(), 0, 0, 0, bm.inertia.z()) *
        rot.transpose();
    r[0] = i[0][0] + m * (d.y() * d.y() + d.z() * d.z());
    r[1] = i[1][1] + m * (d.x() * d.x() + d.z() * d.z());
    r[2] = i[2][2] + m * (d.x() * d.x() + d.y() * d.y());
    r[3] = i[0][1] - m * d.x() * d.y();
    r[4] = i[0][2] - m * d.x() * d.z();
    r[5] = i[1][2] - m * d.y() * d.z();
    r[6] = m * d.x();
    r[7] = m * d.y();
    r[8] = m * d.z();
    r[9] = m;
  }
}

void World::com_velocity(double* out) const {
  const auto n = body_.size();
  std::vector<double> com(3 * n);
  subtree_com(com.data());
  for (std::size_t b = 0; b < n; ++b) {
    double* r = out + 6 * b;
    std::fill(r, r + 6, 0.0);
    if (b == 0) continue;
    const BodyMap& bm = body_[b];
    const std::size_t root = static_cast<std::size_t>(root_[b]);
    const btVector3 c(com[3 * root], com[3 * root + 1], com[3 * root + 2]);
    const btVector3 v = bm.linvel + bm.angvel.cross(c - bm.world.getOrigin());
    for (int k = 0; k < 3; ++k) {
      r[k] = bm.angvel[k];
      r[3 + k] = v[k];
    }
  }
}

void World::constraint_forces(double* out) const {
  std::fill(out, out + model_.nv, 0.0);
  if (!stepped_) return;  // after a reset: no constraint force yet (as MuJoCo after mj_forward)
  // Generalised forces in each multibody's own layout (6 base + joint dofs).
  std::vector<std::vector<double>> g(trees_.size());
  for (std::size_t t = 0; t < trees_.size(); ++t) {
    g[t].assign(static_cast<std::size_t>(6 + trees_[t].mb->getNumDofs()), 0.0);
  }
  auto tree_of = [&](const btMultiBody* mb) {
    for (std::size_t t = 0; t < trees_.size(); ++t) {
      if (trees_[t].mb == mb) return static_cast<int>(t);
    }
    return -1;
  };
  for (const auto& c : limits_) {
    auto* limit = const_cast<btMultiBodyConstraint*>(c.get());
    const int t = tree_of(limit->getMultiBodyA());
    if (t < 0) continue;
    const std::size_t n = g[static_cast<std::size_t>(t)].size();
    for (int r = 0; r < limit->getNumRows(); ++r) {
      const double imp = limit->getAppliedImpulse(r) / h_;
      if (imp == 0.0) continue;
      const btScalar* ja = limit->jacobianA(r);
      for (std::size_t i = 0; i < n; ++i) g[static_cast<std::size_t>(t)][i] += ja[i] * imp;
      if (limit->getMultiBodyB() == limit->getMultiBodyA()) {
        const btScalar* jb = limit->jacobianB(r);
        for (std::size_t i = 0; i < n; ++i) g[static_cast<std::size_t>(t)][i] += jb[i] * imp;
      }
    }
  }
  btAlignedObjectArray<btScalar> sr;
  btAlignedObjectArray<btVector3> sv;
  btAlignedObjectArray<btMatrix3x3> sm;
  std::vector<btScalar> jac;
  auto add_contact = [&](const btCollisionObject* obj, const btVector3& point, const btVector3& f) {
    const btMultiBodyLinkCollider* col = btMultiBodyLinkCollider::upcast(obj);
    if (!col) return;
    const int t = tree_of(col->m_multiBody);
    if (t < 0) return;
    const btScalar mag = f.length();
    if (mag == 0.0) return;
    auto& gt = g[static_cast<std::size_t>(t)];
    jac.assign(gt.size(), 0.0);
    col->m_multiBody->fillContactJacobianMultiDof(col->m_link, point, f / mag, jac.data(), sr, sv,
                                                  sm);
    for (std::size_t i = 0; i < gt.size(); ++i) gt[i] += jac[i] * mag;
  };
  for (int i = 0; i < dispatcher_->getNumManifolds(); ++i) {
    const btPersistentManifold* pm =
        const_cast<btCollisionDispatcher*>(dispatcher_.get())->getManifoldByIndexInternal(i);
    for (int k = 0; k < pm->getNumContacts(); ++k) {
      const btManifoldPoint& cp = pm->getContactPoint(k);
      const btVector3 f = (cp.m_normalWorldOnB * cp.m_appliedImpulse +
                           cp.m_lateralFrictionDir1 * cp.m_appliedImpulseLateral1 +
                           cp.m_lateralFrictionDir2 * cp.m_appliedImpulseLateral2) /
                          h_;
      if (f.isZero()) continue;
      add_contact(pm->getBody0(), cp.getPositionWorldOnA(), f);
      add_contact(pm->getBody1(), cp.getPositionWorldOnB(), -f);
    }
  }
  // To MuJoCo's dofs: joints one to one; a floating base [torque about the COM; force] (world)
  // becomes the free joint's (force; body-local torque about the body origin).
  for (std::size_t d = 0; d < dof_.size(); ++d) {
    const DofMap& dm = dof_[d];
    if (dm.link < 0) continue;
    const btMultiBody* mb = trees_[static_cast<std::size_t>(dm.tree)].mb;
    out[d] = g[static_cast<std::size_t>(dm.tree)]
              [static_cast<std::size_t>(6 + mb->getLink(dm.link).m_dofOffset)];
  }
  for (std::size_t t = 0; t < trees_.size(); ++t) {
    const Tree& tree = trees_[t];
    if (tree.free_body < 0) continue;
    const btTransform base = tree.mb->getBaseWorldTransform();
    const btTransform xb = base * body_[static_cast<std::size_t>(tree.free_body)].body_in_link;
    const btVector3 torque(g[t][0], g[t][1], g[t][2]), force(g[t][3], g[t][4], g[t][5]);
    const btVector3 local =
        xb.getBasis().transpose() * (torque + (base.getOrigin() - xb.getOrigin()).cross(force));
    double* q = out + tree.free_dof;
    for (int k = 0; k < 3; ++k) {
      q[k] = force[k];
      q[3 + k] = local[k];
    }
  }
}

}  // namespace onsac::bullet
