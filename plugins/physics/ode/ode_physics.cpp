#include "ode_physics.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <tuple>

namespace onsac::ode {
namespace {

static_assert(sizeof(dReal) == sizeof(double),
              "the ode plugin must be compiled against ODE's double-precision headers");

constexpr double kInf = std::numeric_limits<double>::infinity();

// The optional quantities: the SDK's order and names are this plugin's ids.
using enum quantities::Id;

// ODE reports LCP trouble through its message handler; the state check in step() decides.
void quiet_message(int, const char*, va_list) {}

void ensure_thread_data() {
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

V3 v3(const dReal* p) { return {p[0], p[1], p[2]}; }

double clamp_ctrl(const mjcf::Actuator& a, double u) {
  if (!std::isfinite(u)) return u;
  return a.ctrllimited ? std::clamp(u, a.ctrlrange[0], a.ctrlrange[1]) : u;
}

}  // namespace

std::string precision_problem(bool double_precision) {
  if (double_precision) return {};
  return "the ODE library is not built in double precision (dCheckConfiguration("
         "\"ODE_double_precision\") is 0); the ode plugin needs libode built with "
         "--enable-double-precision (Debian's libode8 is)";
}

void ensure_ode_initialised() {
  static std::once_flag once;
  static std::string problem;
  std::call_once(once, [] {
    problem = precision_problem(dCheckConfiguration("ODE_double_precision") != 0);
    if (!problem.empty()) return;
    // Once per process, never closed: the host never unloads engine plugins.
    dInitODE2(0);
    dSetMessageHandler(&quiet_message);
  });
  if (!problem.empty()) throw std::runtime_error(problem);
  ensure_thread_data();
}

// ---- internal records ----

struct OdePhysics::Link {
  dxBody* body = nullptr;
  int root_body = -1;  // the MJCF body whose frame orientation the link has; -1 for a dummy
  bool dummy = false;
  double mass = 0.0;  // loaded (unscaled) mass
  M3 inertia{};       // about the link origin (its centre of mass), link axes
};

struct OdePhysics::BodyMap {
  int link = -1;             // -1: welded to the world (static)
  Pose in_root;              // body frame in its link's root-body frame (construction only)
  Pose in_link;              // body frame in link coordinates; static bodies: the world pose
  std::vector<int> dummies;  // dummy links of its stacked joints (joint_count - 1)
};

struct OdePhysics::JointMap {
  int parent_link = -1;  // -1: the world (in_off is then a world pose)
  int child_link = -1;
  Pose in_off;               // the frame before the joint, in parent link coordinates
  Pose out_off;              // the frame after the joint, in child link coordinates
  dxJoint* joint = nullptr;  // hinge or slider (none for a free joint)
  dxJoint* row = nullptr;    // armature / implicit-damping motor row (AMotor / LMotor)
  double row_armature = 0.0, row_damping = 0.0;
  double actuation = 0.0;  // gear * clamp(ctrl) * scale, summed over the joint's actuators
  bool stop = false;       // limited: ODE stops at [stop_lo, stop_hi] (ODE's joint value)
  double stop_lo = 0.0, stop_hi = 0.0;
};

struct OdePhysics::GeomMap {
  dxGeom* geom = nullptr;
  int body = -1;
};

struct OdePhysics::Collider {
  OdePhysics* self = nullptr;
  std::vector<dContact> buffer;
  std::vector<dJointFeedback> feedback;
  struct Record {
    int first_body, second_body;  // MJCF bodies: feedback f1 acts on the first, f2 on the second
    V3 pos;
  };
  std::vector<Record> records;
  bool with_feedback = false;
  int count = 0;

  static void near(void* data, dGeomID o1, dGeomID o2) {
    static_cast<Collider*>(data)->pair(o1, o2);
  }
  void pair(dGeomID o1, dGeomID o2);
};

// ---- construction ----

OdePhysics::OdePhysics(const std::string& mjcf_path, const Options& options)
    : OdePhysics(mjcf::load(mjcf_path), options) {}

OdePhysics::OdePhysics(mjcf::Model model, const Options& options)
    : model_(std::move(model)), options_(options) {
  ensure_ode_initialised();
  if (options_.substeps < 1) throw std::invalid_argument("substeps must be at least 1");
  if (options_.solver != "step" && options_.solver != "quickstep")
    throw std::invalid_argument("solver must be 'step' or 'quickstep', not '" + options_.solver +
                                "'");
  for (const auto& [value, name, choices] :
       {std::tuple{options_.contact_softness, "contact_softness", "impedance|solref|fixed"},
        std::tuple{options_.limit_softness, "limit_softness", "impedance|solref|fixed"},
        std::tuple{options_.friction_combine, "friction_combine", "max|min|mean|product"},
        std::tuple{options_.armature, "armature", "row|inertia|off"},
        std::tuple{options_.damping, "damping", "implicit|explicit"}}) {
    const std::string_view c(choices);
    bool ok = false;
    for (std::size_t s = 0; s <= c.size();) {
      const std::size_t e = std::min(c.find('|', s), c.size());
      ok = ok || c.substr(s, e - s) == value;
      s = e + 1;
    }
    if (!ok) throw std::invalid_argument(std::string(name) + " must be one of " + choices);
  }
  if (!(options_.dummy_mass > 0.0)) throw std::invalid_argument("dummy_mass must be positive");
  if (options_.max_contacts < 1) throw std::invalid_argument("max_contacts must be at least 1");
  explicit_damping_ = options_.damping == "explicit";
  solref_contacts_ = options_.contact_softness == "solref";
  impedance_limits_ = options_.limit_softness == "impedance";
  impedance_contacts_ = options_.contact_softness == "impedance";
  quickstep_ = options_.solver == "quickstep";
  const std::string_view fc = options_.friction_combine;
  friction_mode_ = fc == "max" ? 0 : fc == "min" ? 1 : fc == "mean" ? 2 : 3;
  try {
    build();
  } catch (...) {
    if (contacts_) dJointGroupDestroy(contacts_);
    if (space_) dSpaceDestroy(space_);
    if (world_) dWorldDestroy(world_);
    throw;
  }
}

OdePhysics::~OdePhysics() {
  dJointGroupDestroy(contacts_);
  dSpaceDestroy(space_);  // destroys the geoms (cleanup mode on)
  dWorldDestroy(world_);  // destroys bodies and joints
}

int OdePhysics::ode_body_count() const noexcept { return static_cast<int>(links_.size()); }

int OdePhysics::dummy_body_count() const noexcept {
  return static_cast<int>(
      std::count_if(links_.begin(), links_.end(), [](const Link& l) { return l.dummy; }));
}

void OdePhysics::build() {
  const auto& m = model_;
  if (m.bodies.empty()) throw std::runtime_error("the model has no world body");
  info_.nq = m.nq;
  info_.nv = m.nv;
  info_.nu = static_cast<std::int32_t>(m.actuators.size());
  info_.nbody = static_cast<std::int32_t>(m.bodies.size());
  info_.njoint = static_cast<std::int32_t>(m.joints.size());
  info_.nsite = static_cast<std::int32_t>(m.sites.size());
  info_.ntendon = static_cast<std::int32_t>(m.tendons.size());
  info_.timestep = m.option.timestep;
  for (int i = 0; i < 3; ++i) info_.gravity[i] = m.option.gravity[static_cast<std::size_t>(i)];
  h_ = m.option.timestep / options_.substeps;

  world_ = dWorldCreate();
  dWorldSetGravity(world_, m.option.gravity[0], m.option.gravity[1], m.option.gravity[2]);
  dWorldSetERP(world_, options_.erp);
  dWorldSetCFM(world_, options_.cfm);
  dWorldSetQuickStepNumIterations(world_, options_.quickstep_iterations);
  dWorldSetQuickStepW(world_, options_.quickstep_sor);
  dWorldSetAutoDisableFlag(world_, 0);
  dWorldSetContactSurfaceLayer(world_, 0.0);
  // A simple space: pairs in insertion order (a hash space orders them by address, which makes
  // two identical worlds diverge), and the task models have at most 20 colliding geoms.
  space_ = dSimpleSpaceCreate(nullptr);
  dSpaceSetCleanup(space_, 1);
  contacts_ = dJointGroupCreate(0);

  ctrl_.assign(m.actuators.size(), 0.0);
  q_ = m.qpos0;
  q_.resize(static_cast<std::size_t>(m.nq), 0.0);
  qd_.assign(static_cast<std::size_t>(m.nv), 0.0);
  cfrc_ext_.assign(6 * m.bodies.size(), 0.0);
  qfrc_constraint_.assign(static_cast<std::size_t>(m.nv), 0.0);
  joint_feedback_ = std::make_unique<dJointFeedback[]>(m.joints.size());

  build_links();
  build_joints();
  // Bodies exist with their masses: place them at the reference pose, where joints are created
  // (ODE measures hinge angles and slider positions from the pose at creation, = MuJoCo's ref).
  place(q_.data(), qd_.data());
  build_geoms();
  compute_invweight0();
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& J = m.joints[j];
    JointMap& jm = joints_[j];
    if (J.type == JointType::kFree) continue;
    const Pose in_world =
        jm.parent_link < 0 ? jm.in_off : compose(link_pose(jm.parent_link), jm.in_off);
    const V3 axis = rotate(in_world.q, J.axis);
    const V3 anchor = xform(in_world, J.pos);
    dBodyID child = links_[static_cast<std::size_t>(jm.child_link)].body;
    dBodyID parent =
        jm.parent_link < 0 ? nullptr : links_[static_cast<std::size_t>(jm.parent_link)].body;
    const bool hinge = J.type == JointType::kHinge;
    jm.joint = hinge ? dJointCreateHinge(world_, nullptr) : dJointCreateSlider(world_, nullptr);
    dJointAttach(jm.joint, child, parent);
    if (hinge) {
      dJointSetHingeAnchor(jm.joint, anchor[0], anchor[1], anchor[2]);
      dJointSetHingeAxis(jm.joint, axis[0], axis[1], axis[2]);
    } else {
      dJointSetSliderAxis(jm.joint, axis[0], axis[1], axis[2]);
    }
    const auto set = [&](int param, double v) {
      hinge ? dJointSetHingeParam(jm.joint, param, v) : dJointSetSliderParam(jm.joint, param, v);
    };
    if (J.limited) {
      // MuJoCo's limit is active from `margin` inside the range and pushes back to that point.
      double lo = J.range[0] + J.margin - J.ref, hi = J.range[1] - J.margin - J.ref;
      if (hinge) {
        constexpr double kPi = 3.14159265358979323846;
        lo = std::max(lo, -kPi);
        hi = std::min(hi, kPi);
      }
      set(dParamLoStop, lo);
      set(dParamHiStop, hi);
      jm.stop = true;
      jm.stop_lo = lo;
      jm.stop_hi = hi;
      double erp = options_.limit_erp, cfm = options_.limit_cfm;
      if (options_.limit_softness == "solref") {
        // MuJoCo's limit as a spring-damper per unit of the joint's inertia at the reference
        // pose (the diagonal of M: subtree inertia about the axis plus armature).
        const double tc = std::max(J.solreflimit[0], 2.0 * m.option.timestep);
        const double dr = J.solreflimit[1], dmax = J.solimplimit[1];
        const double k = 1.0 / (dmax * tc * tc * dr * dr), b = 2.0 / tc;
        erp = h_ * k / (h_ * k + b);
        cfm = 1.0 / (joint_inertia(static_cast<int>(j), axis, anchor) * (h_ * k + b));
      }
      set(dParamStopERP, erp);
      set(dParamStopCFM, cfm);
      dJointSetFeedback(jm.joint, &joint_feedback_[j]);
      set(dParamBounce, 0.0);
    }
    // Armature and damping as one implicit motor row: lambda = (a/h) (qd_n - qd_n+1) - d qd_n+1.
    jm.row_armature = options_.armature == "row" ? J.armature : 0.0;
    jm.row_damping = options_.damping == "implicit" ? J.damping : 0.0;
    if (jm.row_armature > 0.0 || jm.row_damping > 0.0) {
      if (hinge) {
        jm.row = dJointCreateAMotor(world_, nullptr);
        dJointAttach(jm.row, child, parent);
        dJointSetAMotorMode(jm.row, dAMotorUser);
        dJointSetAMotorNumAxes(jm.row, 1);
        dJointSetAMotorAxis(jm.row, 0, 1, axis[0], axis[1], axis[2]);
        dJointSetAMotorParam(jm.row, dParamFMax, dInfinity);
      } else {
        jm.row = dJointCreateLMotor(world_, nullptr);
        dJointAttach(jm.row, child, parent);
        dJointSetLMotorNumAxes(jm.row, 1);
        dJointSetLMotorAxis(jm.row, 0, 1, axis[0], axis[1], axis[2]);
        dJointSetLMotorParam(jm.row, dParamFMax, dInfinity);
      }
    }
  }
  collider_ = std::make_unique<Collider>();
  collider_->self = this;
  collider_->buffer.resize(static_cast<std::size_t>(options_.max_contacts));
  const std::size_t ng = geoms_.size();
  // Up to 4 ODE contacts per contact point (impedance: the pyramid's edges).
  collider_->feedback.resize(4 * ng * ng * static_cast<std::size_t>(options_.max_contacts) + 1);
  reset(q_.data(), qd_.data());
}

void OdePhysics::build_links() {
  const auto& m = model_;
  const std::size_t nb = m.bodies.size();
  bodies_.assign(nb, BodyMap{});
  weld_.assign(nb, 0);
  root_.assign(nb, 0);
  for (std::size_t b = 1; b < nb; ++b) {
    const auto& B = m.bodies[b];
    if (B.parent < 0 || static_cast<std::size_t>(B.parent) >= b)
      throw std::runtime_error("body " + std::to_string(b) + " comes before its parent");
    const auto parent = static_cast<std::size_t>(B.parent);
    weld_[b] = B.joint_count > 0 ? static_cast<int>(b) : weld_[parent];
    root_[b] = B.parent == 0 ? static_cast<int>(b) : root_[parent];
    BodyMap& bm = bodies_[b];
    const Pose local{B.pos, B.quat};
    if (B.joint_count > 0) {
      for (int k = 0; k < B.joint_count; ++k) {
        const auto& J = m.joints[static_cast<std::size_t>(B.joint_first + k)];
        if (J.type == JointType::kBall)
          throw std::runtime_error("body '" + B.name + "': ball joints are not supported by ode");
        if (J.type == JointType::kFree && (B.joint_count != 1 || B.parent != 0))
          throw std::runtime_error("body '" + B.name +
                                   "': a free joint must be the only joint of a top-level body");
      }
      for (int k = 0; k + 1 < B.joint_count; ++k) {
        Link d;
        d.dummy = true;
        bm.dummies.push_back(static_cast<int>(links_.size()));
        links_.push_back(d);
      }
      Link l;
      l.root_body = static_cast<int>(b);
      bm.link = static_cast<int>(links_.size());
      links_.push_back(l);
      bm.in_root = Pose{};
    } else if (weld_[b] == 0) {
      bm.link = -1;  // static: in_link holds the world pose
      bm.in_link = compose(B.parent == 0 ? Pose{} : bodies_[parent].in_link, local);
    } else {
      bm.link = bodies_[parent].link;
      bm.in_root = compose(bodies_[parent].in_root, local);
    }
  }
  // Masses: each link holds its root body and the jointless bodies welded to it.
  std::vector<V3> com_sum(links_.size(), V3{0, 0, 0});
  for (std::size_t b = 1; b < nb; ++b) {
    if (bodies_[b].link < 0) continue;
    const auto& B = m.bodies[b];
    Link& l = links_[static_cast<std::size_t>(bodies_[b].link)];
    l.mass += B.mass;
    com_sum[static_cast<std::size_t>(bodies_[b].link)] =
        add(com_sum[static_cast<std::size_t>(bodies_[b].link)],
            scale(xform(bodies_[b].in_root, B.ipos), B.mass));
  }
  std::vector<V3> com(links_.size(), V3{0, 0, 0});
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (!links_[i].dummy && links_[i].mass > 0.0) com[i] = scale(com_sum[i], 1.0 / links_[i].mass);
  }
  for (std::size_t b = 1; b < nb; ++b) {
    if (bodies_[b].link < 0) continue;
    const auto li = static_cast<std::size_t>(bodies_[b].link);
    const auto& B = m.bodies[b];
    bodies_[b].in_link = Pose{sub(bodies_[b].in_root.p, com[li]), bodies_[b].in_root.q};
    // R diag(I) R^T + m (|d|^2 1 - d d^T), about the link's centre of mass, link axes.
    const M3 R = qmat(qmul(bodies_[b].in_root.q, B.iquat));
    const M3 D{B.inertia[0], 0, 0, 0, B.inertia[1], 0, 0, 0, B.inertia[2]};
    const M3 rot = mmul(mmul(R, D), mtrans(R));
    const V3 d = sub(xform(bodies_[b].in_root, B.ipos), com[li]);
    const double dd = dot(d, d);
    Link& l = links_[li];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        l.inertia[static_cast<std::size_t>(3 * r + c)] +=
            rot[static_cast<std::size_t>(3 * r + c)] +
            B.mass * ((r == c ? dd : 0.0) -
                      d[static_cast<std::size_t>(r)] * d[static_cast<std::size_t>(c)]);
  }
  // Dummies: a small fraction of the mass of the body whose joints they split, a tiny isotropic
  // inertia, and no weight (gravity off), so only their inertia differs from MuJoCo.
  for (std::size_t b = 1; b < nb; ++b) {
    for (int d : bodies_[b].dummies) {
      Link& l = links_[static_cast<std::size_t>(d)];
      const double mb = std::max(links_[static_cast<std::size_t>(bodies_[b].link)].mass, 1e-6);
      l.mass = options_.dummy_mass * mb;
      const double i = l.mass * 1e-4;
      l.inertia = M3{i, 0, 0, 0, i, 0, 0, 0, i};
    }
  }
  // Kinematic-tree masses (for the contact softness).
  tree_mass_.assign(nb, 0.0);
  std::vector<double> per_root(nb, 0.0);
  for (std::size_t b = 1; b < nb; ++b)
    per_root[static_cast<std::size_t>(root_[b])] += m.bodies[b].mass;
  for (std::size_t b = 1; b < nb; ++b) tree_mass_[b] = per_root[static_cast<std::size_t>(root_[b])];

  for (Link& l : links_) {
    l.body = dBodyCreate(world_);
    if (l.dummy) dBodySetGravityMode(l.body, 0);
  }
}

void OdePhysics::build_joints() {
  const auto& m = model_;
  joints_.assign(m.joints.size(), JointMap{});
  for (std::size_t b = 1; b < m.bodies.size(); ++b) {
    const auto& B = m.bodies[b];
    if (B.joint_count == 0) continue;
    const BodyMap& bm = bodies_[b];
    const BodyMap& pm = bodies_[static_cast<std::size_t>(B.parent)];
    int parent_link = B.parent == 0 ? -1 : pm.link;
    Pose in_off = compose(B.parent == 0 ? Pose{} : pm.in_link, Pose{B.pos, B.quat});
    for (int k = 0; k < B.joint_count; ++k) {
      const auto j = static_cast<std::size_t>(B.joint_first + k);
      JointMap& jm = joints_[j];
      jm.parent_link = parent_link;
      jm.in_off = in_off;
      if (k + 1 < B.joint_count) {
        // The dummy's origin sits on this joint's anchor; its axes are the body's.
        jm.child_link = bm.dummies[static_cast<std::size_t>(k)];
        jm.out_off = Pose{scale(m.joints[j].pos, -1.0), Q4{1, 0, 0, 0}};
      } else {
        jm.child_link = bm.link;
        jm.out_off = bm.in_link;
      }
      parent_link = jm.child_link;
      in_off = jm.out_off;
      // Armature folded into the child's inertia about the joint axis (option armature=inertia).
      if (options_.armature == "inertia" && m.joints[j].type == JointType::kHinge &&
          m.joints[j].armature > 0.0) {
        Link& l = links_[static_cast<std::size_t>(jm.child_link)];
        const V3 n = rotate(jm.out_off.q, m.joints[j].axis);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            l.inertia[static_cast<std::size_t>(3 * r + c)] += m.joints[j].armature *
                                                              n[static_cast<std::size_t>(r)] *
                                                              n[static_cast<std::size_t>(c)];
      }
    }
  }
  apply_masses();
}

void OdePhysics::apply_masses() {
  const double s = applied_.mass;
  for (const Link& l : links_) {
    dMass dm;
    const double mass = std::max(l.mass, 1e-9) * s;
    const M3& I = l.inertia;
    dMassSetParameters(&dm, mass, 0.0, 0.0, 0.0, I[0] * s, I[4] * s, I[8] * s, I[1] * s, I[2] * s,
                       I[5] * s);
    dBodySetMass(l.body, &dm);
  }
}

void OdePhysics::build_geoms() {
  const auto& m = model_;
  const std::size_t ng = m.geoms.size();
  auto can_pair = [&](std::size_t a, std::size_t b) {
    return (m.geoms[a].contype & m.geoms[b].conaffinity) != 0 ||
           (m.geoms[b].contype & m.geoms[a].conaffinity) != 0;
  };
  for (std::size_t g = 0; g < ng; ++g) {
    const auto& G = m.geoms[g];
    bool collides = false;
    for (std::size_t o = 0; o < ng && !collides; ++o) {
      if (o != g && weld_[static_cast<std::size_t>(m.geoms[o].body)] !=
                        weld_[static_cast<std::size_t>(G.body)])
        collides = can_pair(g, o);
    }
    if (!collides) continue;
    const BodyMap& bm = bodies_[static_cast<std::size_t>(G.body)];
    const double mg = options_.contact_margin ? G.margin : 0.0;
    const Pose local{G.pos, G.quat};
    dGeomID geom = nullptr;
    Q4 extra{1, 0, 0, 0};  // ellipsoid approximation: capsule axis onto the longest radius
    switch (G.type) {
      case mjcf::GeomType::kPlane: {
        if (bm.link >= 0)
          throw std::runtime_error("geom " + std::to_string(g) +
                                   ": a plane must be static (world-welded) in ode");
        const Pose w = compose(bm.in_link, local);
        const V3 n = rotate(w.q, V3{0, 0, 1});
        geom = dCreatePlane(space_, n[0], n[1], n[2], dot(n, w.p));
        break;
      }
      case mjcf::GeomType::kSphere:
        geom = dCreateSphere(space_, G.size[0] + mg);
        break;
      case mjcf::GeomType::kCapsule:
        geom = dCreateCapsule(space_, G.size[0] + mg, 2.0 * G.size[1]);
        break;
      case mjcf::GeomType::kCylinder:
        geom = dCreateCylinder(space_, G.size[0] + mg, 2.0 * (G.size[1] + mg));
        break;
      case mjcf::GeomType::kBox:
        geom = dCreateBox(space_, 2.0 * (G.size[0] + mg), 2.0 * (G.size[1] + mg),
                          2.0 * (G.size[2] + mg));
        break;
      case mjcf::GeomType::kEllipsoid: {
        const auto& s = G.size;
        const int longest = s[0] >= s[1] && s[0] >= s[2] ? 0 : (s[1] >= s[2] ? 1 : 2);
        const double r = 0.5 * (s[0] + s[1] + s[2] - s[static_cast<std::size_t>(longest)]);
        const double half = std::max(0.0, s[static_cast<std::size_t>(longest)] - r);
        if (longest == 0) extra = qaxis(V3{0, 1, 0}, 1.5707963267948966);
        if (longest == 1) extra = qaxis(V3{1, 0, 0}, 1.5707963267948966);
        geom = dCreateCapsule(space_, r + mg, 2.0 * half);
        break;
      }
    }
    dGeomSetData(geom, reinterpret_cast<void*>(static_cast<std::intptr_t>(geoms_.size())));
    if (G.type != mjcf::GeomType::kPlane) {
      const Pose in = compose(compose(bm.in_link, local), Pose{V3{0, 0, 0}, extra});
      dQuaternion q{in.q[0], in.q[1], in.q[2], in.q[3]};
      if (bm.link < 0) {
        dGeomSetPosition(geom, in.p[0], in.p[1], in.p[2]);
        dGeomSetQuaternion(geom, q);
      } else {
        dGeomSetBody(geom, links_[static_cast<std::size_t>(bm.link)].body);
        dGeomSetOffsetPosition(geom, in.p[0], in.p[1], in.p[2]);
        dGeomSetOffsetQuaternion(geom, q);
      }
    }
    geoms_.push_back(GeomMap{geom, static_cast<int>(g)});
  }
}

// ---- kinematics ----

Pose OdePhysics::link_pose(int link) const noexcept {
  const dBodyID b = links_[static_cast<std::size_t>(link)].body;
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  return Pose{{p[0], p[1], p[2]}, {q[0], q[1], q[2], q[3]}};
}

Motion OdePhysics::link_motion(int link) const noexcept {
  const dBodyID b = links_[static_cast<std::size_t>(link)].body;
  const V3 w = v3(dBodyGetAngularVel(b));
  const V3 v = v3(dBodyGetLinearVel(b));
  return Motion{w, sub(v, cross(w, v3(dBodyGetPosition(b))))};
}

Pose OdePhysics::body_pose(int body) const noexcept {
  if (body <= 0) return Pose{};
  const BodyMap& bm = bodies_[static_cast<std::size_t>(body)];
  if (bm.link < 0) return bm.in_link;
  return compose(link_pose(bm.link), bm.in_link);
}

Motion OdePhysics::body_motion(int body) const noexcept {
  if (body <= 0) return Motion{};
  const BodyMap& bm = bodies_[static_cast<std::size_t>(body)];
  return bm.link < 0 ? Motion{} : link_motion(bm.link);
}

// Forward kinematics of the tree (MuJoCo's mj_kinematics: joints applied in order, hinges about
// their anchors, offsets from the reference values) and velocity propagation; writes every ODE
// body's pose and velocity.
void OdePhysics::place(const double* qpos, const double* qvel) {
  const auto& m = model_;
  const std::size_t nb = m.bodies.size();
  std::vector<Pose> X(nb);
  std::vector<Motion> V(nb);
  auto set_link = [&](int link, const Pose& frame, const Pose& frame_in_link, const Motion& mo) {
    const Pose xl = compose(frame, inverse(frame_in_link));
    const dBodyID b = links_[static_cast<std::size_t>(link)].body;
    dBodySetPosition(b, xl.p[0], xl.p[1], xl.p[2]);
    const Q4 qn = qnormalize(xl.q);
    dQuaternion q{qn[0], qn[1], qn[2], qn[3]};
    dBodySetQuaternion(b, q);
    const V3 v = point_velocity(mo, xl.p);
    dBodySetLinearVel(b, v[0], v[1], v[2]);
    dBodySetAngularVel(b, mo.w[0], mo.w[1], mo.w[2]);
    dBodySetForce(b, 0, 0, 0);
    dBodySetTorque(b, 0, 0, 0);
  };
  for (std::size_t b = 1; b < nb; ++b) {
    const auto& B = m.bodies[b];
    const auto parent = static_cast<std::size_t>(B.parent);
    Pose F = compose(X[parent], Pose{B.pos, B.quat});
    Motion M = V[parent];
    for (int k = 0; k < B.joint_count; ++k) {
      const auto j = static_cast<std::size_t>(B.joint_first + k);
      const auto& J = m.joints[j];
      const double* q = qpos + J.qpos_address;
      const double* qd = qvel + J.dof_address;
      if (J.type == JointType::kFree) {
        F = Pose{{q[0], q[1], q[2]}, qnormalize(Q4{q[3], q[4], q[5], q[6]})};
        M.w = rotate(F.q, V3{qd[3], qd[4], qd[5]});
        M.v0 = sub(V3{qd[0], qd[1], qd[2]}, cross(M.w, F.p));
        continue;
      }
      const V3 n = rotate(F.q, J.axis);
      const V3 anchor = xform(F, J.pos);
      if (J.type == JointType::kHinge) {
        F.q = qmul(F.q, qaxis(J.axis, q[0] - J.ref));
        F.p = sub(anchor, rotate(F.q, J.pos));
        M.w = add(M.w, scale(n, qd[0]));
        M.v0 = add(M.v0, scale(cross(anchor, n), qd[0]));
      } else {
        F.p = add(F.p, scale(n, q[0] - J.ref));
        M.v0 = add(M.v0, scale(n, qd[0]));
      }
      if (k + 1 < B.joint_count) set_link(joints_[j].child_link, F, joints_[j].out_off, M);
    }
    X[b] = F;
    V[b] = M;
    if (B.joint_count > 0) set_link(bodies_[b].link, F, bodies_[b].in_link, M);
  }
}

// Generalised coordinates from the ODE state. Hinge angles are continuous: each reading moves
// the previous value by the wrapped difference, so angles beyond +-pi are kept.
void OdePhysics::read_joints() {
  const auto& m = model_;
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& J = m.joints[j];
    const JointMap& jm = joints_[j];
    double* q = q_.data() + J.qpos_address;
    double* qd = qd_.data() + J.dof_address;
    if (J.type == JointType::kFree) {
      const Pose X = body_pose(J.body);
      const Motion mo = body_motion(J.body);
      const V3 v = point_velocity(mo, X.p);
      const V3 wl = rotate_inv(X.q, mo.w);
      const Q4 qn = qnormalize(X.q);
      q[0] = X.p[0], q[1] = X.p[1], q[2] = X.p[2];
      q[3] = qn[0], q[4] = qn[1], q[5] = qn[2], q[6] = qn[3];
      qd[0] = v[0], qd[1] = v[1], qd[2] = v[2], qd[3] = wl[0], qd[4] = wl[1], qd[5] = wl[2];
      continue;
    }
    const Pose in = jm.parent_link < 0 ? jm.in_off : compose(link_pose(jm.parent_link), jm.in_off);
    const Pose out = compose(link_pose(jm.child_link), jm.out_off);
    const Motion mp = jm.parent_link < 0 ? Motion{} : link_motion(jm.parent_link);
    const Motion mc = link_motion(jm.child_link);
    const Pose rel = compose(inverse(in), out);
    const V3 n = rotate(in.q, J.axis);
    if (J.type == JointType::kHinge) {
      const double s = rel.q[1] * J.axis[0] + rel.q[2] * J.axis[1] + rel.q[3] * J.axis[2];
      const double measured = J.ref + wrap_pi(2.0 * std::atan2(s, rel.q[0]));
      q[0] += wrap_pi(measured - q[0]);
      qd[0] = dot(n, sub(mc.w, mp.w));
    } else {
      q[0] = J.ref + dot(rel.p, J.axis);
      qd[0] = dot(n, sub(point_velocity(mc, out.p), point_velocity(mp, out.p)));
    }
  }
}

// ---- state ----

void OdePhysics::reset(const double* qpos, const double* qvel) noexcept {
  ensure_thread_data();
  quickstep_seed_ = 0;
  if (pending_.mass != applied_.mass || pending_.friction != applied_.friction ||
      pending_.actuator != applied_.actuator) {
    const bool mass_changed = pending_.mass != applied_.mass;
    applied_ = pending_;
    if (mass_changed) {
      apply_masses();
      compute_invweight0();  // MuJoCo's plugin re-runs mj_setConst after scaling
    }
  }
  dJointGroupEmpty(contacts_);
  time_ = 0.0;
  std::fill(ctrl_.begin(), ctrl_.end(), 0.0);
  std::fill(cfrc_ext_.begin(), cfrc_ext_.end(), 0.0);
  std::fill(qfrc_constraint_.begin(), qfrc_constraint_.end(), 0.0);
  last_contacts_ = 0;
  place(qpos, qvel);
  // The state reads back as given (MuJoCo: only free-joint quaternions are normalised), not as
  // re-measured from the bodies, which would differ in the last bits.
  std::copy_n(qpos, q_.size(), q_.begin());
  std::copy_n(qvel, qd_.size(), qd_.begin());
  for (const auto& J : model_.joints) {
    if (J.type != JointType::kFree) continue;
    double* q = q_.data() + J.qpos_address + 3;
    const Q4 n = qnormalize(Q4{q[0], q[1], q[2], q[3]});
    std::copy(n.begin(), n.end(), q);
  }
}

void OdePhysics::set_controls(const double* ctrl) noexcept {
  std::copy_n(ctrl, ctrl_.size(), ctrl_.begin());
}
void OdePhysics::controls(double* out) const noexcept {
  std::copy(ctrl_.begin(), ctrl_.end(), out);
}

bool OdePhysics::step(std::int32_t substeps) noexcept {
  ensure_thread_data();
  for (JointMap& jm : joints_) jm.actuation = 0.0;
  for (std::size_t a = 0; a < model_.actuators.size(); ++a) {
    const auto& A = model_.actuators[a];
    if (A.joint < 0) continue;
    joints_[static_cast<std::size_t>(A.joint)].actuation +=
        applied_.actuator * A.gear * clamp_ctrl(A, ctrl_[a]);
  }
  const int n = substeps * options_.substeps;
  for (int s = 0; s < n; ++s) {
    collider_->with_feedback = (want_cfrc_ || want_qfrc_constraint_) && s + 1 == n;
    ode_step();
  }
  time_ += substeps * model_.option.timestep;
  for (double v : q_)
    if (!std::isfinite(v)) return false;
  for (double v : qd_)
    if (!std::isfinite(v)) return false;
  return true;
}

void OdePhysics::ode_step() {
  const auto& m = model_;
  // Joint torques: motors, springs, and damping when explicit.
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& J = m.joints[j];
    JointMap& jm = joints_[j];
    if (!jm.joint) continue;
    const double q = q_[static_cast<std::size_t>(J.qpos_address)];
    const double qd = qd_[static_cast<std::size_t>(J.dof_address)];
    double tau = jm.actuation - J.stiffness * (q - J.springref);
    if (explicit_damping_) tau -= J.damping * qd;
    if (tau != 0.0) {
      J.type == JointType::kHinge ? dJointAddHingeTorque(jm.joint, tau)
                                  : dJointAddSliderForce(jm.joint, tau);
    }
    if (jm.stop && impedance_limits_) set_stop_impedance(static_cast<int>(j));
    if (jm.row) {
      const double k = jm.row_armature / h_ + jm.row_damping;
      const double cfm = 1.0 / k, vel = jm.row_armature / h_ * qd * cfm;
      if (J.type == JointType::kHinge) {
        dJointSetAMotorParam(jm.row, dParamVel, vel);
        dJointSetAMotorParam(jm.row, dParamCFM, cfm);
      } else {
        dJointSetLMotorParam(jm.row, dParamVel, vel);
        dJointSetLMotorParam(jm.row, dParamCFM, cfm);
      }
    }
  }
  // MuJoCo's inertia-box fluid model (engine_passive.c), per body, at its centre of mass.
  const double viscosity = m.option.viscosity, density = m.option.density;
  if (viscosity > 0.0 || density > 0.0) {
    constexpr double kPi = 3.14159265358979323846;
    for (std::size_t b = 1; b < m.bodies.size(); ++b) {
      const auto& B = m.bodies[b];
      if (bodies_[b].link < 0 || B.mass < 1e-15) continue;
      const auto& I = B.inertia;
      V3 box;
      for (std::size_t i = 0; i < 3; ++i)
        box[i] = std::sqrt(std::max(1e-15, I[(i + 1) % 3] + I[(i + 2) % 3] - I[i]) / B.mass * 6.0);
      const Pose X = body_pose(static_cast<int>(b));
      const Motion mo = body_motion(static_cast<int>(b));
      const V3 xipos = xform(X, B.ipos);
      const Q4 qi = qmul(X.q, B.iquat);
      const V3 w = rotate_inv(qi, mo.w);
      const V3 v = rotate_inv(qi, point_velocity(mo, xipos));
      V3 torque{0, 0, 0}, force{0, 0, 0};
      if (viscosity > 0.0) {
        const double diam = (box[0] + box[1] + box[2]) / 3.0;
        torque = scale(w, -kPi * diam * diam * diam * viscosity);
        force = scale(v, -3.0 * kPi * diam * viscosity);
      }
      if (density > 0.0) {
        for (std::size_t i = 0; i < 3; ++i) {
          const std::size_t a = (i + 1) % 3, c = (i + 2) % 3;
          force[i] -= 0.5 * density * box[a] * box[c] * std::abs(v[i]) * v[i];
          const double b4 = box[a] * box[a] * box[a] * box[a] + box[c] * box[c] * box[c] * box[c];
          torque[i] -= density * box[i] * b4 * std::abs(w[i]) * w[i] / 64.0;
        }
      }
      const V3 fw = rotate(qi, force), tw = rotate(qi, torque);
      const dBodyID body = links_[static_cast<std::size_t>(bodies_[b].link)].body;
      dBodyAddForceAtPos(body, fw[0], fw[1], fw[2], xipos[0], xipos[1], xipos[2]);
      dBodyAddTorque(body, tw[0], tw[1], tw[2]);
    }
  }
  collide();
  if (quickstep_) {
    static std::mutex rand_mutex;  // ODE's generator is one global, shared by every world
    const std::lock_guard<std::mutex> lock(rand_mutex);
    dRandSetSeed(quickstep_seed_);
    dWorldQuickStep(world_, h_);
    quickstep_seed_ = dRandGetSeed();
  } else {
    dWorldStep(world_, h_);
  }
  if (collider_->with_feedback) {
    if (want_cfrc_) accumulate_cfrc_ext();
    if (want_qfrc_constraint_) accumulate_qfrc_constraint();
  }
  dJointGroupEmpty(contacts_);
  read_joints();
}

double OdePhysics::joint_inertia(int joint, const V3& axis, const V3& anchor) const noexcept {
  const auto& m = model_;
  const auto& J = m.joints[static_cast<std::size_t>(joint)];
  double inertia = J.armature;
  for (std::size_t c = 1; c < m.bodies.size(); ++c) {
    int a = static_cast<int>(c);
    while (a > 0 && a != J.body) a = m.bodies[static_cast<std::size_t>(a)].parent;
    if (a != J.body) continue;
    const auto& B = m.bodies[c];
    if (J.type == JointType::kSlide) {
      inertia += B.mass;
      continue;
    }
    const Pose X = body_pose(static_cast<int>(c));
    const V3 r = sub(xform(X, B.ipos), anchor);
    const V3 nl = rotate_inv(qmul(X.q, B.iquat), axis);
    inertia += B.mass * (dot(r, r) - dot(r, axis) * dot(r, axis)) + B.inertia[0] * nl[0] * nl[0] +
               B.inertia[1] * nl[1] * nl[1] + B.inertia[2] * nl[2] * nl[2];
  }
  return std::max(inertia, 1e-12);
}

// MuJoCo's dof_invweight0 (mj_setConst): the diagonal of M^-1 at qpos0, M from the composite
// inertia of the model's bodies (no dummies) plus the armature on the diagonal.
void OdePhysics::compute_invweight0() {
  const auto& m = model_;
  const std::size_t nb = m.bodies.size(), nv = static_cast<std::size_t>(m.nv);
  // Motion subspace of every dof at qpos0 (world frame: angular, velocity of the world origin).
  std::vector<Motion> S(nv);
  std::vector<int> dof_body(nv, 0);
  std::vector<Pose> X(nb);
  for (std::size_t b = 1; b < nb; ++b) {
    const auto& B = m.bodies[b];
    Pose F = compose(X[static_cast<std::size_t>(B.parent)], Pose{B.pos, B.quat});
    for (int k = 0; k < B.joint_count; ++k) {
      const auto& J = m.joints[static_cast<std::size_t>(B.joint_first + k)];
      const double* q = m.qpos0.data() + J.qpos_address;
      const auto dof = static_cast<std::size_t>(J.dof_address);
      if (J.type == JointType::kFree) {
        F = Pose{{q[0], q[1], q[2]}, qnormalize(Q4{q[3], q[4], q[5], q[6]})};
        for (std::size_t i = 0; i < 3; ++i) {
          V3 e{0, 0, 0};
          e[i] = 1.0;
          S[dof + i] = Motion{V3{0, 0, 0}, e};
          const V3 w = rotate(F.q, e);
          S[dof + 3 + i] = Motion{w, cross(F.p, w)};
          dof_body[dof + i] = dof_body[dof + 3 + i] = static_cast<int>(b);
        }
        continue;
      }
      const V3 n = rotate(F.q, J.axis);
      const V3 anchor = xform(F, J.pos);
      S[dof] = J.type == JointType::kHinge ? Motion{n, cross(anchor, n)} : Motion{V3{0, 0, 0}, n};
      dof_body[dof] = static_cast<int>(b);
    }
    X[b] = F;
  }
  auto descends = [&](int b, int a) {  // b in the subtree of a
    while (b > 0 && b != a) b = m.bodies[static_cast<std::size_t>(b)].parent;
    return b == a;
  };
  std::vector<double> M(nv * nv, 0.0);
  for (std::size_t b = 1; b < nb; ++b) {
    const auto& B = m.bodies[b];
    const double mass = B.mass * applied_.mass;
    const V3 c = xform(X[b], B.ipos);
    const M3 R = qmat(qmul(X[b].q, B.iquat));
    const M3 D{B.inertia[0] * applied_.mass, 0, 0, 0, B.inertia[1] * applied_.mass, 0, 0, 0,
               B.inertia[2] * applied_.mass};
    const M3 I = mmul(mmul(R, D), mtrans(R));
    for (std::size_t i = 0; i < nv; ++i) {
      if (!descends(static_cast<int>(b), dof_body[i])) continue;
      const V3 vi = point_velocity(S[i], c);
      for (std::size_t j = 0; j < nv; ++j) {
        if (!descends(static_cast<int>(b), dof_body[j])) continue;
        M[i * nv + j] += mass * dot(vi, point_velocity(S[j], c)) + dot(S[i].w, mvec(I, S[j].w));
      }
    }
  }
  for (const auto& J : m.joints) {
    const int n = J.type == JointType::kFree ? 6 : 1;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(J.dof_address + k);
      M[i * nv + i] += J.armature;
    }
  }
  // Gauss-Jordan inverse (M is symmetric positive definite, nv <= a few dozen).
  std::vector<double> inv(nv * nv, 0.0);
  for (std::size_t i = 0; i < nv; ++i) inv[i * nv + i] = 1.0;
  for (std::size_t c = 0; c < nv; ++c) {
    const double p = M[c * nv + c];
    if (!(std::fabs(p) > 1e-300)) break;
    for (std::size_t k = 0; k < nv; ++k) {
      M[c * nv + k] /= p;
      inv[c * nv + k] /= p;
    }
    for (std::size_t r = 0; r < nv; ++r) {
      if (r == c) continue;
      const double f = M[r * nv + c];
      if (f == 0.0) continue;
      for (std::size_t k = 0; k < nv; ++k) {
        M[r * nv + k] -= f * M[c * nv + k];
        inv[r * nv + k] -= f * inv[c * nv + k];
      }
    }
  }
  invweight0_.assign(nv, 0.0);
  for (std::size_t i = 0; i < nv; ++i) invweight0_[i] = inv[i * nv + i];
  // body_invweight0 (translational): trace(J M^-1 J^T) / 3, J the Jacobian of the body's COM.
  body_invweight0_.assign(nb, 0.0);
  std::vector<V3> Jc(nv);
  for (std::size_t b = 1; b < nb; ++b) {
    const V3 c = xform(X[b], m.bodies[b].ipos);
    bool moves = false;
    for (std::size_t i = 0; i < nv; ++i) {
      const bool on = descends(static_cast<int>(b), dof_body[i]);
      Jc[i] = on ? point_velocity(S[i], c) : V3{0, 0, 0};
      moves = moves || on;
    }
    if (!moves) continue;
    double tr = 0.0;
    for (std::size_t i = 0; i < nv; ++i)
      for (std::size_t j = 0; j < nv; ++j) tr += dot(Jc[i], Jc[j]) * inv[i * nv + j];
    body_invweight0_[b] = tr / 3.0;
  }
}

const std::vector<double>& OdePhysics::invweight0() const noexcept { return invweight0_; }
const std::vector<double>& OdePhysics::body_invweight0() const noexcept { return body_invweight0_; }

// MuJoCo's soft joint limit (engine_core_constraint.c) as this step's ODE stop row. MuJoCo's row
// force is f = (K d r + B v + a0) / (A + R), r the violation beyond the margin, v its rate, a0
// the unconstrained acceleration into the limit, d = solimp impedance at r, K = 1/(dmax^2 tc^2
// dr^2), B = 2/(dmax tc), R = (1 - d)/d invweight0; ODE's stop row is f = (ERP r/h^2 + v/h + a0)
// / (A + CFM/h). So CFM = h R and ERP = h^2 (K d r + (B - 1/h) v) / r: the same row, f >= 0 in
// both. Only the active side matters (ODE ignores the parameters inside the range).
void OdePhysics::set_stop_impedance(int joint) {
  const auto& J = model_.joints[static_cast<std::size_t>(joint)];
  const JointMap& jm = joints_[static_cast<std::size_t>(joint)];
  const bool hinge = J.type == JointType::kHinge;
  const double pos = hinge ? dJointGetHingeAngle(jm.joint) : dJointGetSliderPosition(jm.joint);
  const double rate =
      hinge ? dJointGetHingeAngleRate(jm.joint) : dJointGetSliderPositionRate(jm.joint);
  double r = 0.0, v = 0.0;
  if (pos >= jm.stop_hi) {
    r = pos - jm.stop_hi, v = rate;
  } else if (pos <= jm.stop_lo) {
    r = jm.stop_lo - pos, v = -rate;
  } else {
    return;
  }
  constexpr double kMinImp = 0.0001, kMaxImp = 0.9999;  // mjMINIMP, mjMAXIMP
  const double d0 = std::clamp(J.solimplimit[0], kMinImp, kMaxImp);
  const double dmax = std::clamp(J.solimplimit[1], kMinImp, kMaxImp);
  const double width = J.solimplimit[2];
  double d = 0.5 * (d0 + dmax);
  if (d0 != dmax && width > 1e-15) {
    // getimpedance with MuJoCo's default midpoint 0.5 and power 2.
    const double x = std::min(1.0, r / width);
    const double y = x <= 0.5 ? 2.0 * x * x : 1.0 - 2.0 * (1.0 - x) * (1.0 - x);
    d = d0 + y * (dmax - d0);
  }
  const double tc = std::max(J.solreflimit[0], 2.0 * model_.option.timestep);
  const double dr = J.solreflimit[1];
  const double K = 1.0 / (dmax * dmax * tc * tc * dr * dr), B = 2.0 / (dmax * tc);
  const double R =
      std::max(1e-15, (1.0 - d) / d * invweight0_[static_cast<std::size_t>(J.dof_address)]);
  const double erp = h_ * h_ * (K * d * r + (B - 1.0 / h_) * v) / std::max(r, 1e-12);
  if (hinge) {
    dJointSetHingeParam(jm.joint, dParamStopERP, erp);
    dJointSetHingeParam(jm.joint, dParamStopCFM, h_ * R);
  } else {
    dJointSetSliderParam(jm.joint, dParamStopERP, erp);
    dJointSetSliderParam(jm.joint, dParamStopCFM, h_ * R);
  }
}

double OdePhysics::contact_mass(int body) const noexcept {
  if (weld_[static_cast<std::size_t>(body)] == 0) return kInf;
  return tree_mass_[static_cast<std::size_t>(body)] * applied_.mass;
}

void OdePhysics::collide() {
  collider_->count = 0;
  collider_->records.clear();
  dSpaceCollide(space_, collider_.get(), &Collider::near);
  last_contacts_ = collider_->count;
}

void OdePhysics::Collider::pair(dGeomID o1, dGeomID o2) {
  const OdePhysics& s = *self;
  const auto& m = s.model_;
  const auto i1 = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(dGeomGetData(o1)));
  const auto i2 = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(dGeomGetData(o2)));
  const auto& g1 = m.geoms[static_cast<std::size_t>(s.geoms_[i1].body)];
  const auto& g2 = m.geoms[static_cast<std::size_t>(s.geoms_[i2].body)];
  // MuJoCo's filters: same weld body, parent-child weld bodies (not the world), contype/affinity.
  const int w1 = s.weld_[static_cast<std::size_t>(g1.body)];
  const int w2 = s.weld_[static_cast<std::size_t>(g2.body)];
  if (w1 == w2) return;
  if (w1 != 0 && w2 != 0) {
    const int p1 = s.weld_[static_cast<std::size_t>(m.bodies[static_cast<std::size_t>(w1)].parent)];
    const int p2 = s.weld_[static_cast<std::size_t>(m.bodies[static_cast<std::size_t>(w2)].parent)];
    if (w1 == p2 || w2 == p1) return;
  }
  if ((g1.contype & g2.conaffinity) == 0 && (g2.contype & g1.conaffinity) == 0) return;
  const int n =
      dCollide(o1, o2, static_cast<int>(buffer.size()), &buffer[0].geom, sizeof(dContact));
  if (n <= 0) return;
  const auto& o = s.options_;
  double mu = 0.0;
  if (std::max(g1.condim, g2.condim) > 1) {
    const double f1 = g1.friction[0], f2 = g2.friction[0];
    switch (s.friction_mode_) {
      case 0:
        mu = std::max(f1, f2);
        break;
      case 1:
        mu = std::min(f1, f2);
        break;
      case 2:
        mu = 0.5 * (f1 + f2);
        break;
      default:
        mu = f1 * f2;
    }
    mu *= s.applied_.friction;
  }
  double erp = o.contact_erp, cfm = o.contact_cfm;
  if (s.solref_contacts_) {
    const double tc = std::max(0.5 * (g1.solref[0] + g2.solref[0]), 2.0 * m.option.timestep);
    const double dr = 0.5 * (g1.solref[1] + g2.solref[1]);
    const double dmax = 0.5 * (g1.solimp[1] + g2.solimp[1]);
    const double k = 1.0 / (dmax * tc * tc * dr * dr), b = 2.0 / tc;
    const double m1 = s.contact_mass(g1.body), m2 = s.contact_mass(g2.body);
    const double meff =
        1.0 / ((std::isinf(m1) ? 0.0 : 1.0 / m1) + (std::isinf(m2) ? 0.0 : 1.0 / m2));
    erp = s.h_ * k / (s.h_ * k + b);
    cfm = 1.0 / (meff * (s.h_ * k + b));
  }
  dBodyID b1 = dGeomGetBody(o1), b2 = dGeomGetBody(o2);
  // contact_softness = impedance: MuJoCo's soft contact with its pyramidal friction cone, row for
  // row (engine_core_constraint.c). A contact of friction mu has the 4 edge rows n +- mu t1,
  // n +- mu t2 (frictionless: the normal alone), each with force f >= 0 = (K d r + B v + a0) /
  // (A + R) (v the edge's approach speed, a0 its unconstrained acceleration, d the solimp
  // impedance at the penetration r, K = 1/(dmax^2 tc^2 dr^2), B = 2/(dmax tc), R = (1 - d)/d *
  // MuJoCo's diagApprox: tran = body_invweight0 of both weld bodies, times 2 mu^2 (1 + mu^2)
  // for an edge). Each row becomes one frictionless ODE contact along the unit edge N = edge/s,
  // s = |edge|, whose row is (ERP r/h^2 + motionN/h + v'/h + a0') / (A' + CFM/h) with A' = A/s^2
  // and v', a0' = v/s, a0/s: ERP = h^2 K d/s, CFM = h R/s^2, motionN = (h B - 1) v'.
  double K = 0.0, B = 0.0, d0 = 0.0, dmax = 0.0, width = 0.0, tran = 0.0;
  if (s.impedance_contacts_) {
    constexpr double kMinImp = 0.0001, kMaxImp = 0.9999;  // mjMINIMP, mjMAXIMP
    d0 = std::clamp(0.5 * (g1.solimp[0] + g2.solimp[0]), kMinImp, kMaxImp);
    dmax = std::clamp(0.5 * (g1.solimp[1] + g2.solimp[1]), kMinImp, kMaxImp);
    width = 0.5 * (g1.solimp[2] + g2.solimp[2]);
    const double tc = std::max(0.5 * (g1.solref[0] + g2.solref[0]), 2.0 * m.option.timestep);
    const double dr = 0.5 * (g1.solref[1] + g2.solref[1]);
    K = 1.0 / (dmax * dmax * tc * tc * dr * dr);
    B = 2.0 / (dmax * tc);
    tran = s.body_invweight0_[static_cast<std::size_t>(w1)] +
           s.body_invweight0_[static_cast<std::size_t>(w2)];
  }
  auto add_joint = [&](dContact& ct) {
    dJointID j = dJointCreateContact(s.world_, s.contacts_, &ct);
    dJointAttach(j, b1, b2);
    if (with_feedback && static_cast<std::size_t>(count) < feedback.size()) {
      dJointSetFeedback(j, &feedback[static_cast<std::size_t>(count)]);
      // dJointAttach puts a non-null body first: f1 acts on it.
      const bool swapped = b1 == nullptr;
      records.push_back(Record{swapped ? g2.body : g1.body, swapped ? g1.body : g2.body,
                               V3{ct.geom.pos[0], ct.geom.pos[1], ct.geom.pos[2]}});
    }
    ++count;
  };
  for (int c = 0; c < n; ++c) {
    dContact& ct = buffer[static_cast<std::size_t>(c)];
    if (!s.impedance_contacts_) {
      ct.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      ct.surface.mu = mu;
      ct.surface.soft_erp = erp;
      ct.surface.soft_cfm = cfm;
      add_joint(ct);
      continue;
    }
    const double r = std::max(0.0, ct.geom.depth);
    double d = 0.5 * (d0 + dmax);
    if (d0 != dmax && width > 1e-15) {
      const double x = std::min(1.0, r / width);
      const double y = x <= 0.5 ? 2.0 * x * x : 1.0 - 2.0 * (1.0 - x) * (1.0 - x);
      d = d0 + y * (dmax - d0);
    }
    dVector3 va{0, 0, 0}, vb{0, 0, 0};
    if (b1) dBodyGetPointVel(b1, ct.geom.pos[0], ct.geom.pos[1], ct.geom.pos[2], va);
    if (b2) dBodyGetPointVel(b2, ct.geom.pos[0], ct.geom.pos[1], ct.geom.pos[2], vb);
    const V3 vrel{va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]};  // body 1 relative to body 2
    const V3 nrm = v3(ct.geom.normal);                           // moving body 1 along it separates
    // MuJoCo's contact frame for a plane normal (0, 0, 1) has tangents x and y.
    const V3 ref = std::fabs(nrm[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
    V3 u = sub(ref, scale(nrm, dot(ref, nrm)));
    u = scale(u, 1.0 / std::sqrt(dot(u, u)));
    const V3 w = cross(nrm, u);
    V3 edges[4];
    int count_edges = 0;
    double diag = tran;
    if (mu > 0.0) {
      edges[0] = add(nrm, scale(u, mu));
      edges[1] = sub(nrm, scale(u, mu));
      edges[2] = add(nrm, scale(w, mu));
      edges[3] = sub(nrm, scale(w, mu));
      count_edges = 4;
      diag = 2.0 * mu * mu * (1.0 + mu * mu) * tran;
    } else {
      edges[0] = nrm;
      count_edges = 1;
    }
    const double R = std::max(1e-15, (1.0 - d) / d * diag);
    for (int e = 0; e < count_edges; ++e) {
      const double len = std::sqrt(dot(edges[e], edges[e]));
      const V3 N = scale(edges[e], 1.0 / len);
      dContact edge = ct;
      edge.geom.normal[0] = N[0];
      edge.geom.normal[1] = N[1];
      edge.geom.normal[2] = N[2];
      edge.surface.mode = dContactSoftERP | dContactSoftCFM | dContactMotionN;
      edge.surface.mu = 0.0;
      edge.surface.soft_erp = s.h_ * s.h_ * K * d / len;
      edge.surface.soft_cfm = s.h_ * R / (len * len);
      edge.surface.motionN = (s.h_ * B - 1.0) * -dot(vrel, N);
      add_joint(edge);
    }
  }
}

void OdePhysics::accumulate_cfrc_ext() {
  std::fill(cfrc_ext_.begin(), cfrc_ext_.end(), 0.0);
  std::vector<double> com(3 * model_.bodies.size());
  subtree_com(com.data());
  auto add_force = [&](int body, const V3& f, const V3& pos) {
    if (body <= 0) return;
    const auto r = static_cast<std::size_t>(root_[static_cast<std::size_t>(body)]);
    const V3 c{com[3 * r], com[3 * r + 1], com[3 * r + 2]};
    const V3 t = cross(sub(pos, c), f);
    double* out = cfrc_ext_.data() + 6 * body;
    for (std::size_t i = 0; i < 3; ++i) {
      out[i] += t[i];
      out[3 + i] += f[i];
    }
  };
  for (std::size_t i = 0; i < collider_->records.size(); ++i) {
    const auto& r = collider_->records[i];
    const dJointFeedback& fb = collider_->feedback[i];
    const V3 f1 = v3(fb.f1);
    add_force(r.first_body, f1, r.pos);
    add_force(r.second_body, scale(f1, -1.0), r.pos);
  }
}

// MuJoCo's qfrc_constraint = J^T f over limits and contacts: each stop's force along its axis
// (the hinge's or slider's own rows act across the axis), and each contact force projected onto
// every joint between its body and the world.
void OdePhysics::accumulate_qfrc_constraint() {
  const auto& m = model_;
  std::fill(qfrc_constraint_.begin(), qfrc_constraint_.end(), 0.0);
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& J = m.joints[j];
    const JointMap& jm = joints_[j];
    if (!J.limited || !jm.joint) continue;
    const dJointFeedback& fb = joint_feedback_[j];
    dVector3 axis;
    double g = 0.0;
    if (J.type == JointType::kHinge) {
      dVector3 anchor;
      dJointGetHingeAxis(jm.joint, axis);
      dJointGetHingeAnchor(jm.joint, anchor);
      const V3 com = v3(dBodyGetPosition(links_[static_cast<std::size_t>(jm.child_link)].body));
      const V3 t = sub(v3(fb.t1), cross(sub(v3(anchor), com), v3(fb.f1)));
      g = dot(t, v3(axis));
    } else {
      dJointGetSliderAxis(jm.joint, axis);
      g = dot(v3(fb.f1), v3(axis));
    }
    qfrc_constraint_[static_cast<std::size_t>(J.dof_address)] += g;
  }
  auto project = [&](int body, const V3& f, const V3& p) {
    for (int b = body; b > 0; b = m.bodies[static_cast<std::size_t>(b)].parent) {
      const auto& B = m.bodies[static_cast<std::size_t>(b)];
      for (int k = 0; k < B.joint_count; ++k) {
        const auto j = static_cast<std::size_t>(B.joint_first + k);
        const auto& J = m.joints[j];
        const JointMap& jm = joints_[j];
        double* out = qfrc_constraint_.data() + J.dof_address;
        if (J.type == JointType::kFree) {
          const Pose X = body_pose(b);
          const V3 t = rotate_inv(X.q, cross(sub(p, X.p), f));
          for (std::size_t i = 0; i < 3; ++i) out[i] += f[i], out[3 + i] += t[i];
          continue;
        }
        const Pose in =
            jm.parent_link < 0 ? jm.in_off : compose(link_pose(jm.parent_link), jm.in_off);
        const V3 n = rotate(in.q, J.axis);
        out[0] +=
            J.type == JointType::kHinge ? dot(n, cross(sub(p, xform(in, J.pos)), f)) : dot(n, f);
      }
    }
  };
  for (std::size_t i = 0; i < collider_->records.size(); ++i) {
    const auto& r = collider_->records[i];
    const V3 f1 = v3(collider_->feedback[i].f1);
    if (weld_[static_cast<std::size_t>(r.first_body)] != 0) project(r.first_body, f1, r.pos);
    if (r.second_body > 0 && weld_[static_cast<std::size_t>(r.second_body)] != 0)
      project(r.second_body, scale(f1, -1.0), r.pos);
  }
}

void OdePhysics::qpos(double* out) const noexcept { std::copy(q_.begin(), q_.end(), out); }
void OdePhysics::qvel(double* out) const noexcept { std::copy(qd_.begin(), qd_.end(), out); }

void OdePhysics::body_state(std::int32_t body, BodyState* out) const noexcept {
  const Pose X = body_pose(body);
  const Motion mo = body_motion(body);
  const V3 com = body > 0 ? xform(X, model_.bodies[static_cast<std::size_t>(body)].ipos) : V3{};
  // Velocity of the body frame origin (xpos), as physics.hpp defines it (MuJoCo's
  // mj_objectVelocity with mjOBJ_XBODY).
  const V3 v = point_velocity(mo, X.p);
  const Q4 q = qnormalize(X.q);
  for (std::size_t i = 0; i < 3; ++i) {
    out->pos[i] = X.p[i];
    out->com[i] = com[i];
    out->linvel[i] = v[i];
    out->angvel[i] = mo.w[i];
  }
  for (std::size_t i = 0; i < 4; ++i) out->quat[i] = q[i];
}

void OdePhysics::site_position(std::int32_t site, double* out3) const noexcept {
  const auto& S = model_.sites[static_cast<std::size_t>(site)];
  const V3 p = xform(body_pose(S.body), S.pos);
  std::copy(p.begin(), p.end(), out3);
}

bool OdePhysics::set_scales(const PhysicsScales& scales) noexcept {
  for (double v : {scales.mass, scales.friction, scales.actuator}) {
    if (!std::isfinite(v) || v <= 0.0) return false;
  }
  pending_ = scales;
  return true;
}

// ---- names and model ----

std::int32_t OdePhysics::joint_index(const char* name) const noexcept {
  return name ? model_.joint_index(name) : -1;
}
std::int32_t OdePhysics::actuator_index(const char* name) const noexcept {
  return name ? model_.actuator_index(name) : -1;
}
std::int32_t OdePhysics::body_index(const char* name) const noexcept {
  return name ? model_.body_index(name) : -1;
}
std::int32_t OdePhysics::site_index(const char* name) const noexcept {
  return name ? model_.site_index(name) : -1;
}
std::int32_t OdePhysics::tendon_index(const char* name) const noexcept {
  return name ? model_.tendon_index(name) : -1;
}
const char* OdePhysics::joint_name(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].name.c_str();
}
const char* OdePhysics::actuator_name(std::int32_t actuator) const noexcept {
  return model_.actuators[static_cast<std::size_t>(actuator)].name.c_str();
}
const char* OdePhysics::body_name(std::int32_t body) const noexcept {
  return model_.bodies[static_cast<std::size_t>(body)].name.c_str();
}
JointType OdePhysics::joint_type(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].type;
}
std::int32_t OdePhysics::actuator_joint(std::int32_t actuator) const noexcept {
  if (actuator < 0 || static_cast<std::size_t>(actuator) >= model_.actuators.size()) return -1;
  return model_.actuators[static_cast<std::size_t>(actuator)].joint;
}
std::int32_t OdePhysics::joint_qpos_address(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].qpos_address;
}
std::int32_t OdePhysics::joint_dof_address(std::int32_t joint) const noexcept {
  return model_.joints[static_cast<std::size_t>(joint)].dof_address;
}
void OdePhysics::actuator_ctrl_range(std::int32_t actuator, double* low,
                                     double* high) const noexcept {
  const auto& A = model_.actuators[static_cast<std::size_t>(actuator)];
  *low = A.ctrllimited ? A.ctrlrange[0] : -kInf;
  *high = A.ctrllimited ? A.ctrlrange[1] : kInf;
}
double OdePhysics::body_mass(std::int32_t body) const noexcept {
  return model_.bodies[static_cast<std::size_t>(body)].mass;
}
void OdePhysics::initial_qpos(double* out) const noexcept {
  std::copy(model_.qpos0.begin(), model_.qpos0.end(), out);
}

// ---- optional quantities (computed from the current state when read) ----

std::int32_t OdePhysics::quantity(const char* name) noexcept {
  if (!name) return -1;
  const std::int32_t id = quantities::id_of(name);
  if (id < 0) return -1;
  if (id == kCfrcExt) want_cfrc_ = true;
  if (id == kQfrcConstraint) want_qfrc_constraint_ = true;
  return id;
}

std::size_t OdePhysics::quantity_size(std::int32_t id) const noexcept {
  const auto nbody = model_.bodies.size();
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
      return static_cast<std::size_t>(model_.nv);
    case kTenLength:
    case kTenVelocity:
      return model_.tendons.size();
    default:
      return 0;
  }
}

void OdePhysics::subtree_com(double* out) const noexcept {
  const auto& m = model_;
  const std::size_t nb = m.bodies.size();
  std::vector<double> mass(nb, 0.0);
  std::vector<V3> moment(nb, V3{0, 0, 0});
  for (std::size_t b = 1; b < nb; ++b) {
    mass[b] = m.bodies[b].mass;
    moment[b] = scale(xform(body_pose(static_cast<int>(b)), m.bodies[b].ipos), m.bodies[b].mass);
  }
  for (std::size_t b = nb - 1; b >= 1; --b) {
    const auto p = static_cast<std::size_t>(m.bodies[b].parent);
    mass[p] += mass[b];
    moment[p] = add(moment[p], moment[b]);
  }
  for (std::size_t b = 0; b < nb; ++b) {
    const V3 c = mass[b] > 0.0 ? scale(moment[b], 1.0 / mass[b])
                               : (b == 0 ? V3{0, 0, 0} : body_pose(static_cast<int>(b)).p);
    for (std::size_t i = 0; i < 3; ++i) out[3 * b + i] = c[i];
  }
}

void OdePhysics::read_quantity(std::int32_t id, double* out) const noexcept {
  const auto& m = model_;
  const std::size_t nb = m.bodies.size();
  switch (id) {
    case kCfrcExt:
      std::copy(cfrc_ext_.begin(), cfrc_ext_.end(), out);
      return;
    case kQfrcConstraint:
      std::copy(qfrc_constraint_.begin(), qfrc_constraint_.end(), out);
      return;
    case kSubtreeCom:
      subtree_com(out);
      return;
    case kQfrcActuator: {
      std::fill_n(out, m.nv, 0.0);
      for (std::size_t a = 0; a < m.actuators.size(); ++a) {
        const auto& A = m.actuators[a];
        if (A.joint < 0) continue;
        out[m.joints[static_cast<std::size_t>(A.joint)].dof_address] +=
            applied_.actuator * A.gear * clamp_ctrl(A, ctrl_[a]);
      }
      return;
    }
    case kTenLength:
    case kTenVelocity:
      for (std::size_t t = 0; t < m.tendons.size(); ++t) {
        double s = 0.0;
        for (const auto& [joint, coef] : m.tendons[t].joints) {
          const auto& J = m.joints[static_cast<std::size_t>(joint)];
          s += coef * (id == kTenLength ? q_[static_cast<std::size_t>(J.qpos_address)]
                                        : qd_[static_cast<std::size_t>(J.dof_address)]);
        }
        out[t] = s;
      }
      return;
    case kCinert:
    case kCvel: {
      std::vector<double> com(3 * nb);
      subtree_com(com.data());
      const std::size_t width = id == kCinert ? 10 : 6;
      std::fill_n(out, width, 0.0);  // the world body
      for (std::size_t b = 1; b < nb; ++b) {
        const auto r = static_cast<std::size_t>(root_[b]);
        const V3 c{com[3 * r], com[3 * r + 1], com[3 * r + 2]};
        double* o = out + width * b;
        const Pose X = body_pose(static_cast<int>(b));
        if (id == kCvel) {
          const Motion mo = body_motion(static_cast<int>(b));
          const V3 v = point_velocity(mo, c);
          for (std::size_t i = 0; i < 3; ++i) o[i] = mo.w[i], o[3 + i] = v[i];
          continue;
        }
        const auto& B = m.bodies[b];
        const double mass = B.mass * applied_.mass;
        const M3 R = qmat(qmul(X.q, B.iquat));
        const M3 D{B.inertia[0] * applied_.mass, 0, 0, 0, B.inertia[1] * applied_.mass, 0, 0, 0,
                   B.inertia[2] * applied_.mass};
        const M3 I = mmul(mmul(R, D), mtrans(R));
        const V3 d = sub(xform(X, B.ipos), c);
        o[0] = I[0] + mass * (d[1] * d[1] + d[2] * d[2]);
        o[1] = I[4] + mass * (d[0] * d[0] + d[2] * d[2]);
        o[2] = I[8] + mass * (d[0] * d[0] + d[1] * d[1]);
        o[3] = I[1] - mass * d[0] * d[1];
        o[4] = I[2] - mass * d[0] * d[2];
        o[5] = I[5] - mass * d[1] * d[2];
        o[6] = mass * d[0], o[7] = mass * d[1], o[8] = mass * d[2], o[9] = mass;
      }
      return;
    }
    default:
      return;
  }
}

}  // namespace onsac::ode
