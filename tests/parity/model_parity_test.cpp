// Parity of the project's own MJCF models (sims/*.xml) with Gymnasium's v5 model files.
//
// Two parametrised tests, each instantiated once per task:
//
//  * ModelParity.MatchesGymnasiumReference/<Task> compiles our file and Gymnasium's file with
//    mj_loadXML and requires the compiled models to agree on everything that influences the
//    dynamics: sizes, simulation options, every body/joint/dof/geom/site/tendon/actuator parameter
//    and the names of all of them in order. Reals must agree to 1e-9 relative, integers exactly.
//    It then steps both models with the same control sequence and requires the same trajectory.
//    It is skipped when the reference folder (../shared/reference/gymnasium-mujoco-assets next to
//    the source tree) is absent.
//
//  * ModelFacts.MatchesSpecification/<Task> checks our file alone against the facts stated in
//    shared/spec/gymnasium-v5-tasks.md (§1.5 table, per-task XML facts and the §7 invariants:
//    total masses and key positions after mj_forward at qpos0). It never needs the reference.
//
// Mismatches are reported with the field name, the element index and the element's name, e.g.
// "body_mass[2 'pole']: ours 5.1 reference 5.0186".

#include <gtest/gtest.h>
#include <mujoco/mjxmacro.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double deg(double degrees) { return degrees * kPi / 180.0; }

// ---------------------------------------------------------------------------------------------
// Model loading

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Loads an MJCF file; on failure returns null and puts MuJoCo's message in *error.
ModelPtr loadModel(const fs::path& file, std::string* error) {
  std::array<char, 1024> message{};
  ModelPtr model(
      mj_loadXML(file.string().c_str(), nullptr, message.data(), static_cast<int>(message.size())));
  if (!model) *error = file.string() + ": " + message.data();
  return model;
}

std::optional<fs::path> sourceDir() {
  const char* dir = std::getenv("ONSAC_SOURCE_DIR");
  if (dir == nullptr || *dir == '\0') return std::nullopt;
  return fs::path(dir);
}

fs::path referenceDir(const fs::path& source) {
  return (source / ".." / "shared" / "reference" / "gymnasium-mujoco-assets").lexically_normal();
}

// Pseudo object type for dof-indexed arrays: labelled with the dof's joint.
constexpr int kDof = -2;

std::string objectLabel(const mjModel& m, int type, int id) {
  std::ostringstream out;
  out << id;
  if (type == kDof) {
    const char* name = mj_id2name(&m, mjOBJ_JOINT, m.dof_jntid[id]);
    out << " of joint '" << (name != nullptr ? name : "") << "'";
  } else if (type != mjOBJ_UNKNOWN) {
    const char* name = mj_id2name(&m, type, id);
    out << " '" << (name != nullptr ? name : "") << "'";
  }
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Field-by-field comparison of two compiled models

// Reals agree when equal, or within 1e-9 of the larger magnitude. The tiny absolute floor only
// absorbs the sign of zero and round-off around exact zeros (quaternion and axis components); it is
// far below every physical quantity in these models (the smallest, the goal's inertia, is ~1e-13).
constexpr double kRelTol = 1e-9;
constexpr double kAbsFloor = 1e-15;

bool agree(double a, double b, double rel = kRelTol, double floor = kAbsFloor) {
  if (a == b) return true;
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b)) + floor;
}

class ModelComparison {
 public:
  ModelComparison(const mjModel& ours, const mjModel& ref) : ours_(ours), ref_(ref) {}

  // A size. Returns whether it matched, so that array comparisons can be guarded.
  bool size(const char* field, int ours, int ref) {
    ++compared_;
    if (ours == ref) return true;
    std::ostringstream out;
    out << field << ": ours " << ours << " reference " << ref;
    problems_.push_back(out.str());
    return false;
  }

  void real(const std::string& field, double ours, double ref) {
    ++compared_;
    if (ours != ref) ++inexact_;
    if (agree(ours, ref)) return;
    std::ostringstream out;
    out.precision(17);
    out << field << ": ours " << ours << " reference " << ref << " (difference " << ours - ref
        << ")";
    problems_.push_back(out.str());
  }

  // rows x cols array of reals; rows are objects of type obj (for the message).
  void reals(const char* field, const mjtNum* ours, const mjtNum* ref, int rows, int cols,
             int obj) {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const int i = r * cols + c;
        if (ours[i] == ref[i]) {
          ++compared_;
          continue;
        }
        real(element(field, obj, r, c, cols), ours[i], ref[i]);
      }
    }
  }

  template <class T>
  void integers(const char* field, const T* ours, const T* ref, int rows, int cols, int obj) {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const int i = r * cols + c;
        ++compared_;
        if (ours[i] == ref[i]) continue;
        std::ostringstream out;
        out << element(field, obj, r, c, cols) << ": ours " << static_cast<long long>(ours[i])
            << " reference " << static_cast<long long>(ref[i]);
        problems_.push_back(out.str());
      }
    }
  }

  void names(const char* kind, int obj, int count) {
    for (int i = 0; i < count; ++i) {
      const char* a = mj_id2name(&ours_, obj, i);
      const char* b = mj_id2name(&ref_, obj, i);
      const std::string ours = a != nullptr ? a : "";
      const std::string ref = b != nullptr ? b : "";
      ++compared_;
      if (ours == ref) continue;
      std::ostringstream out;
      out << kind << " name[" << i << "]: ours '" << ours << "' reference '" << ref << "'";
      problems_.push_back(out.str());
    }
  }

  void fail(std::string problem) { problems_.push_back(std::move(problem)); }

  bool ok() const { return problems_.empty(); }
  std::size_t compared() const { return compared_; }
  std::size_t inexact() const { return inexact_; }

  std::string report(std::size_t limit = 60) const {
    std::ostringstream out;
    out << problems_.size() << " mismatch(es) between our model and the reference:\n";
    for (std::size_t i = 0; i < problems_.size() && i < limit; ++i)
      out << "  " << problems_[i] << "\n";
    if (problems_.size() > limit) out << "  ... and " << problems_.size() - limit << " more\n";
    return out.str();
  }

 private:
  std::string element(const char* field, int obj, int row, int col, int cols) const {
    std::ostringstream out;
    out << field << "[" << objectLabel(ref_, obj, row) << "]";
    if (cols > 1) out << "[" << col << "]";
    return out.str();
  }

  const mjModel& ours_;
  const mjModel& ref_;
  std::vector<std::string> problems_;
  std::size_t compared_ = 0;
  std::size_t inexact_ = 0;
};

// Number of geom_size components that a geom type uses. MuJoCo keeps whatever was written in the
// unused ones (a cylinder written with three sizes keeps the third), which has no effect.
int usedSizeComponents(int type) {
  switch (type) {
    case mjGEOM_SPHERE:
      return 1;
    case mjGEOM_CAPSULE:
    case mjGEOM_CYLINDER:
      return 2;
    default:  // plane (extent and grid spacing), box, ellipsoid, mesh, hfield
      return 3;
  }
}

void compareModels(const mjModel& o, const mjModel& r, ModelComparison& cmp) {
  // Sizes. A different structural size makes the arrays incomparable, so stop there.
  bool structure = true;
#define ONSAC_SIZE(n) structure = cmp.size(#n, o.n, r.n) && structure;
  ONSAC_SIZE(nq)
  ONSAC_SIZE(nv)
  ONSAC_SIZE(nu)
  ONSAC_SIZE(na)
  ONSAC_SIZE(nbody)
  ONSAC_SIZE(njnt)
  ONSAC_SIZE(ngeom)
  ONSAC_SIZE(nsite)
  ONSAC_SIZE(nmesh)
  ONSAC_SIZE(nhfield)
  ONSAC_SIZE(npair)
  ONSAC_SIZE(nexclude)
  ONSAC_SIZE(neq)
  ONSAC_SIZE(ntendon)
  ONSAC_SIZE(nwrap)
  ONSAC_SIZE(nsensor)
  ONSAC_SIZE(nmocap)
  ONSAC_SIZE(nM)
  ONSAC_SIZE(nemax)
  ONSAC_SIZE(njmax)
  ONSAC_SIZE(nconmax)
  ONSAC_SIZE(nstack)
  ONSAC_SIZE(nuserdata)
  ONSAC_SIZE(nsensordata)
#undef ONSAC_SIZE
  if (!structure) return;

    // Simulation options: every scalar and vector field of mjOption.
#define X(type, name) cmp.real("opt." #name, static_cast<double>(o.opt.name), r.opt.name);
  MJOPTION_FLOATS
#undef X
#define X(type, name) cmp.integers("opt." #name, &o.opt.name, &r.opt.name, 1, 1, mjOBJ_UNKNOWN);
  MJOPTION_INTS
#undef X
#define X(name, n) cmp.reals("opt." #name, o.opt.name, r.opt.name, 1, n, mjOBJ_UNKNOWN);
  MJOPTION_VECTORS
#undef X

#define REALS(field, rows, cols, obj) cmp.reals(#field, o.field, r.field, rows, cols, obj)
#define INTS(field, rows, cols, obj) cmp.integers(#field, o.field, r.field, rows, cols, obj)

  REALS(qpos0, o.nq, 1, mjOBJ_UNKNOWN);
  REALS(qpos_spring, o.nq, 1, mjOBJ_UNKNOWN);

  const int nb = o.nbody;
  INTS(body_parentid, nb, 1, mjOBJ_BODY);
  INTS(body_rootid, nb, 1, mjOBJ_BODY);
  INTS(body_weldid, nb, 1, mjOBJ_BODY);
  INTS(body_mocapid, nb, 1, mjOBJ_BODY);
  INTS(body_jntnum, nb, 1, mjOBJ_BODY);
  INTS(body_jntadr, nb, 1, mjOBJ_BODY);
  INTS(body_dofnum, nb, 1, mjOBJ_BODY);
  INTS(body_dofadr, nb, 1, mjOBJ_BODY);
  INTS(body_geomnum, nb, 1, mjOBJ_BODY);
  INTS(body_geomadr, nb, 1, mjOBJ_BODY);
  INTS(body_simple, nb, 1, mjOBJ_BODY);
  INTS(body_sameframe, nb, 1, mjOBJ_BODY);
  REALS(body_pos, nb, 3, mjOBJ_BODY);
  REALS(body_quat, nb, 4, mjOBJ_BODY);
  REALS(body_ipos, nb, 3, mjOBJ_BODY);
  REALS(body_iquat, nb, 4, mjOBJ_BODY);
  REALS(body_mass, nb, 1, mjOBJ_BODY);
  REALS(body_inertia, nb, 3, mjOBJ_BODY);

  const int nj = o.njnt;
  INTS(jnt_type, nj, 1, mjOBJ_JOINT);
  INTS(jnt_qposadr, nj, 1, mjOBJ_JOINT);
  INTS(jnt_dofadr, nj, 1, mjOBJ_JOINT);
  INTS(jnt_bodyid, nj, 1, mjOBJ_JOINT);
  INTS(jnt_limited, nj, 1, mjOBJ_JOINT);
  REALS(jnt_solref, nj, mjNREF, mjOBJ_JOINT);
  REALS(jnt_solimp, nj, mjNIMP, mjOBJ_JOINT);
  REALS(jnt_pos, nj, 3, mjOBJ_JOINT);
  REALS(jnt_axis, nj, 3, mjOBJ_JOINT);
  REALS(jnt_stiffness, nj, 1, mjOBJ_JOINT);
  REALS(jnt_range, nj, 2, mjOBJ_JOINT);
  REALS(jnt_margin, nj, 1, mjOBJ_JOINT);

  const int nv = o.nv;
  INTS(dof_bodyid, nv, 1, kDof);
  INTS(dof_jntid, nv, 1, kDof);
  INTS(dof_parentid, nv, 1, kDof);
  INTS(dof_Madr, nv, 1, kDof);
  INTS(dof_simplenum, nv, 1, kDof);
  REALS(dof_solref, nv, mjNREF, kDof);
  REALS(dof_solimp, nv, mjNIMP, kDof);
  REALS(dof_frictionloss, nv, 1, kDof);
  REALS(dof_armature, nv, 1, kDof);
  REALS(dof_damping, nv, 1, kDof);

  const int ng = o.ngeom;
  INTS(geom_type, ng, 1, mjOBJ_GEOM);
  INTS(geom_contype, ng, 1, mjOBJ_GEOM);
  INTS(geom_conaffinity, ng, 1, mjOBJ_GEOM);
  INTS(geom_condim, ng, 1, mjOBJ_GEOM);
  INTS(geom_bodyid, ng, 1, mjOBJ_GEOM);
  INTS(geom_dataid, ng, 1, mjOBJ_GEOM);
  INTS(geom_priority, ng, 1, mjOBJ_GEOM);
  INTS(geom_sameframe, ng, 1, mjOBJ_GEOM);
  REALS(geom_solmix, ng, 1, mjOBJ_GEOM);
  REALS(geom_solref, ng, mjNREF, mjOBJ_GEOM);
  REALS(geom_solimp, ng, mjNIMP, mjOBJ_GEOM);
  for (int g = 0; g < ng; ++g) {
    const int used = std::min(usedSizeComponents(r.geom_type[g]), 3);
    for (int c = 0; c < used; ++c) {
      std::ostringstream field;
      field << "geom_size[" << objectLabel(r, mjOBJ_GEOM, g) << "][" << c << "]";
      cmp.real(field.str(), o.geom_size[3 * g + c], r.geom_size[3 * g + c]);
    }
  }
  REALS(geom_rbound, ng, 1, mjOBJ_GEOM);
  REALS(geom_pos, ng, 3, mjOBJ_GEOM);
  REALS(geom_quat, ng, 4, mjOBJ_GEOM);
  REALS(geom_friction, ng, 3, mjOBJ_GEOM);
  REALS(geom_margin, ng, 1, mjOBJ_GEOM);
  REALS(geom_gap, ng, 1, mjOBJ_GEOM);
  REALS(geom_fluid, ng, mjNFLUID, mjOBJ_GEOM);

  const int ns = o.nsite;
  INTS(site_type, ns, 1, mjOBJ_SITE);
  INTS(site_bodyid, ns, 1, mjOBJ_SITE);
  INTS(site_sameframe, ns, 1, mjOBJ_SITE);
  REALS(site_size, ns, 3, mjOBJ_SITE);
  REALS(site_pos, ns, 3, mjOBJ_SITE);
  REALS(site_quat, ns, 4, mjOBJ_SITE);

  INTS(pair_dim, o.npair, 1, mjOBJ_UNKNOWN);
  INTS(pair_geom1, o.npair, 1, mjOBJ_UNKNOWN);
  INTS(pair_geom2, o.npair, 1, mjOBJ_UNKNOWN);
  REALS(pair_solref, o.npair, mjNREF, mjOBJ_UNKNOWN);
  REALS(pair_solimp, o.npair, mjNIMP, mjOBJ_UNKNOWN);
  REALS(pair_margin, o.npair, 1, mjOBJ_UNKNOWN);
  REALS(pair_gap, o.npair, 1, mjOBJ_UNKNOWN);
  REALS(pair_friction, o.npair, 5, mjOBJ_UNKNOWN);
  INTS(exclude_signature, o.nexclude, 1, mjOBJ_UNKNOWN);
  INTS(eq_type, o.neq, 1, mjOBJ_EQUALITY);
  INTS(eq_obj1id, o.neq, 1, mjOBJ_EQUALITY);
  INTS(eq_obj2id, o.neq, 1, mjOBJ_EQUALITY);
  INTS(eq_active, o.neq, 1, mjOBJ_EQUALITY);
  REALS(eq_solref, o.neq, mjNREF, mjOBJ_EQUALITY);
  REALS(eq_solimp, o.neq, mjNIMP, mjOBJ_EQUALITY);
  REALS(eq_data, o.neq, mjNEQDATA, mjOBJ_EQUALITY);

  const int nt = o.ntendon;
  INTS(tendon_adr, nt, 1, mjOBJ_TENDON);
  INTS(tendon_num, nt, 1, mjOBJ_TENDON);
  INTS(tendon_limited, nt, 1, mjOBJ_TENDON);
  REALS(tendon_solref_lim, nt, mjNREF, mjOBJ_TENDON);
  REALS(tendon_solimp_lim, nt, mjNIMP, mjOBJ_TENDON);
  REALS(tendon_solref_fri, nt, mjNREF, mjOBJ_TENDON);
  REALS(tendon_solimp_fri, nt, mjNIMP, mjOBJ_TENDON);
  REALS(tendon_range, nt, 2, mjOBJ_TENDON);
  REALS(tendon_margin, nt, 1, mjOBJ_TENDON);
  REALS(tendon_stiffness, nt, 1, mjOBJ_TENDON);
  REALS(tendon_damping, nt, 1, mjOBJ_TENDON);
  REALS(tendon_frictionloss, nt, 1, mjOBJ_TENDON);
  REALS(tendon_lengthspring, nt, 1, mjOBJ_TENDON);
  INTS(wrap_type, o.nwrap, 1, mjOBJ_UNKNOWN);
  INTS(wrap_objid, o.nwrap, 1, mjOBJ_UNKNOWN);
  REALS(wrap_prm, o.nwrap, 1, mjOBJ_UNKNOWN);

  const int nu = o.nu;
  INTS(actuator_trntype, nu, 1, mjOBJ_ACTUATOR);
  INTS(actuator_dyntype, nu, 1, mjOBJ_ACTUATOR);
  INTS(actuator_gaintype, nu, 1, mjOBJ_ACTUATOR);
  INTS(actuator_biastype, nu, 1, mjOBJ_ACTUATOR);
  INTS(actuator_trnid, nu, 2, mjOBJ_ACTUATOR);
  INTS(actuator_ctrllimited, nu, 1, mjOBJ_ACTUATOR);
  INTS(actuator_forcelimited, nu, 1, mjOBJ_ACTUATOR);
  INTS(actuator_actlimited, nu, 1, mjOBJ_ACTUATOR);
  REALS(actuator_dynprm, nu, mjNDYN, mjOBJ_ACTUATOR);
  REALS(actuator_gainprm, nu, mjNGAIN, mjOBJ_ACTUATOR);
  REALS(actuator_biasprm, nu, mjNBIAS, mjOBJ_ACTUATOR);
  REALS(actuator_ctrlrange, nu, 2, mjOBJ_ACTUATOR);
  REALS(actuator_forcerange, nu, 2, mjOBJ_ACTUATOR);
  REALS(actuator_actrange, nu, 2, mjOBJ_ACTUATOR);
  REALS(actuator_gear, nu, 6, mjOBJ_ACTUATOR);
  REALS(actuator_cranklength, nu, 1, mjOBJ_ACTUATOR);

  INTS(sensor_type, o.nsensor, 1, mjOBJ_SENSOR);
  INTS(sensor_objtype, o.nsensor, 1, mjOBJ_SENSOR);
  INTS(sensor_objid, o.nsensor, 1, mjOBJ_SENSOR);
  INTS(sensor_dim, o.nsensor, 1, mjOBJ_SENSOR);
  REALS(sensor_cutoff, o.nsensor, 1, mjOBJ_SENSOR);
  REALS(sensor_noise, o.nsensor, 1, mjOBJ_SENSOR);

  cmp.names("body", mjOBJ_BODY, nb);
  cmp.names("joint", mjOBJ_JOINT, nj);
  cmp.names("geom", mjOBJ_GEOM, ng);
  cmp.names("site", mjOBJ_SITE, ns);
  cmp.names("tendon", mjOBJ_TENDON, nt);
  cmp.names("actuator", mjOBJ_ACTUATOR, nu);
  cmp.names("sensor", mjOBJ_SENSOR, o.nsensor);

  // Quantities MuJoCo derives from the above at compile time. They are compared last so that a
  // report starts with the written parameter that differs, not with its consequences.
  REALS(body_subtreemass, nb, 1, mjOBJ_BODY);
  REALS(body_invweight0, nb, 2, mjOBJ_BODY);
  REALS(dof_invweight0, nv, 1, kDof);
  REALS(dof_M0, nv, 1, kDof);
  REALS(tendon_length0, nt, 1, mjOBJ_TENDON);
  REALS(tendon_invweight0, nt, 1, mjOBJ_TENDON);
  REALS(actuator_acc0, nu, 1, mjOBJ_ACTUATOR);
  REALS(actuator_length0, nu, 1, mjOBJ_ACTUATOR);
  REALS(actuator_lengthrange, nu, 2, mjOBJ_ACTUATOR);
  // Model statistics; meaninertia scales the constraint solver's tolerances.
  cmp.real("stat.meaninertia", o.stat.meaninertia, r.stat.meaninertia);
  cmp.real("stat.meanmass", o.stat.meanmass, r.stat.meanmass);
  cmp.real("stat.meansize", o.stat.meansize, r.stat.meansize);
  cmp.real("stat.extent", o.stat.extent, r.stat.extent);
  cmp.reals("stat.center", o.stat.center, r.stat.center, 1, 3, mjOBJ_UNKNOWN);
#undef REALS
#undef INTS
}

// ---------------------------------------------------------------------------------------------
// The eleven tasks

struct Task {
  const char* name;       // test name, the Gymnasium id without "-v5"
  const char* ours;       // file under sims/
  const char* reference;  // file in the reference folder
  int frame_skip;         // Gymnasium's default, used for the short rollout
};

constexpr Task kTasks[] = {
    {"InvertedPendulum", "inverted_pendulum.xml", "inverted_pendulum.xml", 2},
    {"InvertedDoublePendulum", "inverted_double_pendulum.xml", "inverted_double_pendulum.xml", 5},
    {"Reacher", "reacher.xml", "reacher.xml", 2},
    {"Pusher", "pusher.xml", "pusher_v5.xml", 5},
    {"Swimmer", "swimmer.xml", "swimmer.xml", 4},
    {"Hopper", "hopper.xml", "hopper.xml", 4},
    {"Walker2d", "walker2d.xml", "walker2d_v5.xml", 4},
    {"HalfCheetah", "half_cheetah.xml", "half_cheetah.xml", 5},
    {"Ant", "ant.xml", "ant.xml", 5},
    {"Humanoid", "humanoid.xml", "humanoid.xml", 5},
    {"HumanoidStandup", "humanoidstandup.xml", "humanoidstandup.xml", 5},
};

std::string taskName(const testing::TestParamInfo<Task>& info) { return info.param.name; }
void PrintTo(const Task& task, std::ostream* out) { *out << task.name; }

// A deterministic control signal that sweeps each actuator through 1.2x its control range, so
// that clamping to ctrlrange is exercised too.
void setControls(const mjModel& m, mjData& d, int step) {
  for (int i = 0; i < m.nu; ++i) {
    const double lo = m.actuator_ctrlrange[2 * i];
    const double hi = m.actuator_ctrlrange[2 * i + 1];
    const double mid = 0.5 * (lo + hi);
    const double half = 0.5 * (hi - lo);
    d.ctrl[i] = mid + 1.2 * half * std::sin(0.37 * step + 1.9 * i);
  }
}

// Steps both models with the same controls and requires the same states. Gymnasium's step is
// frame_skip calls of mj_step; the derived fields after the last call are compared too (xpos,
// qfrc_actuator), since the tasks read them as they are.
void compareRollouts(const mjModel& ours, const mjModel& ref, int frame_skip, int env_steps,
                     ModelComparison& cmp) {
  DataPtr a(mj_makeData(&ours));
  DataPtr b(mj_makeData(&ref));
  constexpr double kStateFloor = 1e-12;
  for (int step = 0; step < env_steps; ++step) {
    setControls(ours, *a, step);
    setControls(ref, *b, step);
    for (int k = 0; k < frame_skip; ++k) {
      mj_step(&ours, a.get());
      mj_step(&ref, b.get());
    }
    auto check = [&](const char* field, const mjtNum* x, const mjtNum* y, int n) {
      for (int i = 0; i < n; ++i) {
        if (agree(x[i], y[i], kRelTol, kStateFloor)) continue;
        std::ostringstream out;
        out.precision(17);
        out << "rollout step " << step + 1 << ": " << field << "[" << i << "] ours " << x[i]
            << " reference " << y[i];
        cmp.fail(out.str());
        return false;
      }
      return true;
    };
    const bool same = check("qpos", a->qpos, b->qpos, ours.nq) &&
                      check("qvel", a->qvel, b->qvel, ours.nv) &&
                      check("xpos", a->xpos, b->xpos, 3 * ours.nbody) &&
                      check("qfrc_actuator", a->qfrc_actuator, b->qfrc_actuator, ours.nv);
    if (!same) return;  // the first divergence is the informative one
  }
  for (int w = 0; w < mjNWARNING; ++w) {
    if (a->warning[w].number > 0) {
      std::ostringstream out;
      out << "rollout raised MuJoCo warning " << w << " (" << a->warning[w].number
          << " times) on our model";
      cmp.fail(out.str());
    }
  }
}

class ModelParity : public testing::TestWithParam<Task> {};

TEST_P(ModelParity, MatchesGymnasiumReference) {
  const Task& task = GetParam();
  const auto source = sourceDir();
  ASSERT_TRUE(source) << "ONSAC_SOURCE_DIR is not set (ctest sets it)";
  const fs::path reference_dir = referenceDir(*source);
  if (!fs::is_directory(reference_dir)) {
    GTEST_SKIP() << "reference models not found at " << reference_dir.string();
  }

  std::string error;
  const ModelPtr ours = loadModel(*source / "sims" / task.ours, &error);
  ASSERT_TRUE(ours) << error;
  const ModelPtr ref = loadModel(reference_dir / task.reference, &error);
  ASSERT_TRUE(ref) << error;

  ModelComparison cmp(*ours, *ref);
  compareModels(*ours, *ref, cmp);
  ASSERT_TRUE(cmp.ok()) << task.ours << " vs " << task.reference << ": " << cmp.report();

  constexpr int kEnvSteps = 100;
  compareRollouts(*ours, *ref, task.frame_skip, kEnvSteps, cmp);
  EXPECT_TRUE(cmp.ok()) << task.ours << " vs " << task.reference << ": " << cmp.report();

  RecordProperty("values_compared", static_cast<int>(cmp.compared()));
  RecordProperty("values_not_bit_identical", static_cast<int>(cmp.inexact()));
}

INSTANTIATE_TEST_SUITE_P(Tasks, ModelParity, testing::ValuesIn(kTasks), taskName);

// ---------------------------------------------------------------------------------------------
// Facts from the specification, checked on our files alone

struct Vec3 {
  double x, y, z;
};
struct Mass {
  const char* body;  // empty: the whole model
  double kg;
  double tolerance;  // absolute
};
struct Point {
  int type;  // mjOBJ_BODY (xpos) or mjOBJ_SITE (site_xpos)
  const char* name;
  Vec3 position;
};
struct Range {
  const char* joint;
  double lo, hi;  // as compiled: radians or metres
};
struct Motor {
  const char* joint;  // the actuator's transmission target
  double gear;
};

struct Sizes {
  int nq = 0, nv = 0, nu = 0, nbody = 0;
};

// What the spec states about one task's model. Defaults are MuJoCo's (and most tasks') values.
struct Facts {
  const char* task;
  const char* file;
  Sizes sizes{};
  double timestep = 0;
  int integrator = mjINT_EULER;
  int solver = mjSOL_NEWTON;
  int iterations = 100;
  Vec3 gravity{0, 0, -9.81};
  Mass total{};                 // total mass (body unused)
  std::vector<Mass> masses{};   // selected bodies
  std::vector<Point> points{};  // positions after mj_forward at qpos0
  std::vector<double> qpos0{};  // all of qpos0
  std::vector<Range> ranges{};  // selected limited joints
  std::vector<Motor> motors{};  // every actuator, in order
  double ctrl_limit = 1;        // every ctrlrange is [-ctrl_limit, ctrl_limit]
};

std::vector<Motor> motorsOn(std::initializer_list<const char*> joints, double gear) {
  std::vector<Motor> motors{};
  for (const char* j : joints) motors.push_back({j, gear});
  return motors;
}

// qpos0 of a model whose first joint is free: body position (0, 0, z), unit quaternion, then zeros.
std::vector<double> freeBodyQpos0(double z, int hinges) {
  std::vector<double> q = {0, 0, z, 1, 0, 0, 0};
  q.resize(7 + static_cast<std::size_t>(hinges), 0.0);
  return q;
}

std::vector<Motor> humanoidMotors() {
  std::vector<Motor> motors =
      motorsOn({"abdomen_y", "abdomen_z", "abdomen_x", "right_hip_x", "right_hip_z"}, 100);
  for (const Motor& leg : std::initializer_list<Motor>{{"right_hip_y", 300},
                                                       {"right_knee", 200},
                                                       {"left_hip_x", 100},
                                                       {"left_hip_z", 100},
                                                       {"left_hip_y", 300},
                                                       {"left_knee", 200}})
    motors.push_back(leg);
  for (const Motor& arm : motorsOn({"right_shoulder1", "right_shoulder2", "right_elbow",
                                    "left_shoulder1", "left_shoulder2", "left_elbow"},
                                   25))
    motors.push_back(arm);
  return motors;
}

// §1.5 table, the per-task XML facts of §2-§4 and the §7 invariants. The spec gives masses to six
// significant digits, so their tolerance is half a unit of the last digit.
std::vector<Facts> allFacts() {
  std::vector<Facts> all;

  all.push_back({.task = "InvertedPendulum",
                 .file = "inverted_pendulum.xml",
                 .sizes = {.nq = 2, .nv = 2, .nu = 1, .nbody = 3},
                 .timestep = 0.02,
                 .integrator = mjINT_RK4,
                 .total = {"", 15.4906, 5e-5},
                 .masses = {{"cart", 10.472, 5e-4}, {"pole", 5.0186, 5e-5}},
                 .qpos0 = {0, 0},
                 .ranges = {{"slider", -1, 1}, {"hinge", deg(-90), deg(90)}},
                 .motors = motorsOn({"slider"}, 100),
                 .ctrl_limit = 3});

  all.push_back(
      {.task = "InvertedDoublePendulum",
       .file = "inverted_double_pendulum.xml",
       .sizes = {.nq = 3, .nv = 3, .nu = 1, .nbody = 4},
       .timestep = 0.01,
       .integrator = mjINT_RK4,
       .gravity = {1e-5, 0, -9.81},
       .total = {"", 18.8695, 5e-5},
       .masses = {{"cart", 10.472, 5e-4}, {"pole", 4.1987, 5e-5}, {"pole2", 4.1987, 5e-5}},
       .points = {{mjOBJ_SITE, "tip", {0, 0, 1.2}}},
       .qpos0 = {0, 0, 0},
       .ranges = {{"slider", -1, 1}},
       .motors = motorsOn({"slider"}, 500)});

  all.push_back(
      {.task = "Reacher",
       .file = "reacher.xml",
       .sizes = {.nq = 4, .nv = 4, .nu = 2, .nbody = 5},
       .timestep = 0.01,
       .integrator = mjINT_RK4,
       .total = {"", 0.0784519, 5e-8},
       .points = {{mjOBJ_BODY, "fingertip", {0.21, 0, 0.01}},
                  {mjOBJ_BODY, "target", {0.1, -0.1, 0.01}}},
       .qpos0 = {0, 0, 0.1, -0.1},
       .ranges = {{"joint1", -3, 3}, {"target_x", -0.27, 0.27}, {"target_y", -0.27, 0.27}},
       .motors = motorsOn({"joint0", "joint1"}, 200)});

  all.push_back(
      {.task = "Pusher",
       .file = "pusher.xml",
       .sizes = {.nq = 11, .nv = 11, .nu = 7, .nbody = 13},
       .timestep = 0.01,
       .integrator = mjINT_EULER,
       .iterations = 20,
       .gravity = {0, 0, 0},
       .total = {"", 13.6730, 5e-5},
       .masses = {{"object", 7.85e-6, 5e-9}, {"goal", 4.0e-10, 5e-12}},
       .points = {{mjOBJ_BODY, "tips_arm", {0.821, -0.6, 0}},
                  {mjOBJ_BODY, "object", {0.45, -0.05, -0.275}},
                  {mjOBJ_BODY, "goal", {0.45, -0.05, -0.323}}},
       .qpos0 = std::vector<double>(11, 0.0),
       .motors = motorsOn({"r_shoulder_pan_joint", "r_shoulder_lift_joint",
                           "r_upper_arm_roll_joint", "r_elbow_flex_joint", "r_forearm_roll_joint",
                           "r_wrist_flex_joint", "r_wrist_roll_joint"},
                          1),
       .ctrl_limit = 2});

  all.push_back(
      {.task = "Swimmer",
       .file = "swimmer.xml",
       .sizes = {.nq = 5, .nv = 5, .nu = 2, .nbody = 4},
       .timestep = 0.01,
       .integrator = mjINT_RK4,
       .total = {"", 106.814, 5e-4},
       .masses = {{"torso", 35.605, 5e-4}, {"mid", 35.605, 5e-4}, {"back", 35.605, 5e-4}},
       .qpos0 = {0, 0, 0, 0, 0},
       .ranges = {{"motor1_rot", deg(-100), deg(100)}, {"motor2_rot", deg(-100), deg(100)}},
       .motors = motorsOn({"motor1_rot", "motor2_rot"}, 150)});

  all.push_back({.task = "Hopper",
                 .file = "hopper.xml",
                 .sizes = {.nq = 6, .nv = 6, .nu = 3, .nbody = 5},
                 .timestep = 0.002,
                 .integrator = mjINT_RK4,
                 .total = {"", 15.8200, 5e-5},
                 .points = {{mjOBJ_BODY, "torso", {0, 0, 1.25}}},
                 .qpos0 = {0, 1.25, 0, 0, 0, 0},
                 .ranges = {{"thigh_joint", deg(-150), 0},
                            {"leg_joint", deg(-150), 0},
                            {"foot_joint", deg(-45), deg(45)}},
                 .motors = motorsOn({"thigh_joint", "leg_joint", "foot_joint"}, 200)});

  all.push_back({.task = "Walker2d",
                 .file = "walker2d.xml",
                 .sizes = {.nq = 9, .nv = 9, .nu = 6, .nbody = 8},
                 .timestep = 0.002,
                 .integrator = mjINT_RK4,
                 .total = {"", 23.6771, 5e-5},
                 .points = {{mjOBJ_BODY, "torso", {0, 0, 1.25}}},
                 .qpos0 = {0, 1.25, 0, 0, 0, 0, 0, 0, 0},
                 .ranges = {{"thigh_joint", deg(-150), 0},
                            {"leg_joint", deg(-150), 0},
                            {"foot_joint", deg(-45), deg(45)},
                            {"thigh_left_joint", deg(-150), 0},
                            {"leg_left_joint", deg(-150), 0},
                            {"foot_left_joint", deg(-45), deg(45)}},
                 .motors = motorsOn({"thigh_joint", "leg_joint", "foot_joint", "thigh_left_joint",
                                     "leg_left_joint", "foot_left_joint"},
                                    100)});

  all.push_back({.task = "HalfCheetah",
                 .file = "half_cheetah.xml",
                 .sizes = {.nq = 9, .nv = 9, .nu = 6, .nbody = 8},
                 .timestep = 0.01,
                 .integrator = mjINT_EULER,
                 .total = {"", 14.0, 1e-9},
                 .points = {{mjOBJ_BODY, "torso", {0, 0, 0.7}}},
                 .qpos0 = std::vector<double>(9, 0.0),
                 .motors = {{"bthigh", 120},
                            {"bshin", 90},
                            {"bfoot", 60},
                            {"fthigh", 120},
                            {"fshin", 60},
                            {"ffoot", 30}}});

  all.push_back(
      {.task = "Ant",
       .file = "ant.xml",
       .sizes = {.nq = 15, .nv = 14, .nu = 8, .nbody = 14},
       .timestep = 0.01,
       .integrator = mjINT_RK4,
       .total = {"", 0.910880, 5e-7},
       .points = {{mjOBJ_BODY, "torso", {0, 0, 0.75}}},
       .qpos0 = freeBodyQpos0(0.75, 8),
       .ranges = {{"hip_1", deg(-30), deg(30)},
                  {"ankle_1", deg(30), deg(70)},
                  {"hip_2", deg(-30), deg(30)},
                  {"ankle_2", deg(-70), deg(-30)},
                  {"hip_3", deg(-30), deg(30)},
                  {"ankle_3", deg(-70), deg(-30)},
                  {"hip_4", deg(-30), deg(30)},
                  {"ankle_4", deg(30), deg(70)}},
       .motors = motorsOn(
           {"hip_4", "ankle_4", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3"}, 150)});

  all.push_back(
      {.task = "Humanoid",
       .file = "humanoid.xml",
       .sizes = {.nq = 24, .nv = 23, .nu = 17, .nbody = 14},
       .timestep = 0.003,
       .integrator = mjINT_RK4,
       .solver = mjSOL_PGS,
       .iterations = 50,
       .total = {"", 42.1160, 5e-5},
       .points = {{mjOBJ_BODY, "torso", {0, 0, 1.4}}},
       .qpos0 = freeBodyQpos0(1.4, 17),
       .ranges = {{"left_hip_y", deg(-110), deg(20)}, {"right_hip_y", deg(-110), deg(20)}},
       .motors = humanoidMotors(),
       .ctrl_limit = 0.4});

  all.push_back(
      {.task = "HumanoidStandup",
       .file = "humanoidstandup.xml",
       .sizes = {.nq = 24, .nv = 23, .nu = 17, .nbody = 14},
       .timestep = 0.003,
       .integrator = mjINT_RK4,
       .solver = mjSOL_PGS,
       .iterations = 50,
       .total = {"", 42.1160, 5e-5},
       .points = {{mjOBJ_BODY, "torso", {0, 0, 0.105}}},
       .qpos0 = freeBodyQpos0(0.105, 17),
       .ranges = {{"left_hip_y", deg(-120), deg(20)}, {"right_hip_y", deg(-110), deg(20)}},
       .motors = humanoidMotors(),
       .ctrl_limit = 0.4});

  return all;
}

class ModelFacts : public testing::TestWithParam<Facts> {};

std::string factsName(const testing::TestParamInfo<Facts>& info) { return info.param.task; }
void PrintTo(const Facts& facts, std::ostream* out) { *out << facts.task; }

TEST_P(ModelFacts, MatchesSpecification) {
  const Facts& f = GetParam();
  const auto source = sourceDir();
  ASSERT_TRUE(source) << "ONSAC_SOURCE_DIR is not set (ctest sets it)";
  std::string error;
  const ModelPtr model = loadModel(*source / "sims" / f.file, &error);
  ASSERT_TRUE(model) << error;
  const mjModel& m = *model;

  ASSERT_EQ(m.nq, f.sizes.nq);
  ASSERT_EQ(m.nv, f.sizes.nv);
  ASSERT_EQ(m.nu, f.sizes.nu);
  ASSERT_EQ(m.nbody, f.sizes.nbody);
  EXPECT_EQ(m.opt.timestep, f.timestep);
  EXPECT_EQ(m.opt.integrator, f.integrator);
  EXPECT_EQ(m.opt.solver, f.solver);
  EXPECT_EQ(m.opt.iterations, f.iterations);
  EXPECT_EQ(m.opt.tolerance, 1e-8);
  EXPECT_EQ(m.opt.cone, mjCONE_PYRAMIDAL);
  EXPECT_EQ(m.opt.gravity[0], f.gravity.x);
  EXPECT_EQ(m.opt.gravity[1], f.gravity.y);
  EXPECT_EQ(m.opt.gravity[2], f.gravity.z);

  EXPECT_NEAR(mj_getTotalmass(&m), f.total.kg, f.total.tolerance) << "total mass";
  for (const Mass& b : f.masses) {
    const int id = mj_name2id(&m, mjOBJ_BODY, b.body);
    ASSERT_GE(id, 0) << "no body " << b.body;
    EXPECT_NEAR(m.body_mass[id], b.kg, b.tolerance) << "mass of body " << b.body;
  }

  ASSERT_EQ(f.qpos0.size(), static_cast<std::size_t>(m.nq)) << "the facts give all of qpos0";
  for (std::size_t i = 0; i < f.qpos0.size(); ++i)
    EXPECT_EQ(m.qpos0[i], f.qpos0[i]) << "qpos0[" << i << "]";

  for (const Range& r : f.ranges) {
    const int id = mj_name2id(&m, mjOBJ_JOINT, r.joint);
    ASSERT_GE(id, 0) << "no joint " << r.joint;
    EXPECT_TRUE(m.jnt_limited[id]) << r.joint;
    EXPECT_NEAR(m.jnt_range[2 * id], r.lo, 1e-12) << "lower limit of " << r.joint;
    EXPECT_NEAR(m.jnt_range[2 * id + 1], r.hi, 1e-12) << "upper limit of " << r.joint;
  }

  ASSERT_EQ(f.motors.size(), static_cast<std::size_t>(m.nu)) << "the facts give every actuator";
  for (int i = 0; i < m.nu; ++i) {
    EXPECT_EQ(m.actuator_trntype[i], mjTRN_JOINT) << "actuator " << i;
    const char* joint = mj_id2name(&m, mjOBJ_JOINT, m.actuator_trnid[2 * i]);
    EXPECT_STREQ(joint, f.motors[i].joint) << "joint of actuator " << i;
    EXPECT_EQ(m.actuator_gear[6 * i], f.motors[i].gear) << "gear of actuator " << i;
    EXPECT_TRUE(m.actuator_ctrllimited[i]) << "actuator " << i;
    EXPECT_EQ(m.actuator_ctrlrange[2 * i], -f.ctrl_limit) << "ctrlrange of actuator " << i;
    EXPECT_EQ(m.actuator_ctrlrange[2 * i + 1], f.ctrl_limit) << "ctrlrange of actuator " << i;
  }

  DataPtr d(mj_makeData(&m));
  mj_forward(&m, d.get());
  for (const Point& p : f.points) {
    const int id = mj_name2id(&m, p.type, p.name);
    ASSERT_GE(id, 0) << "no object " << p.name;
    const mjtNum* x = p.type == mjOBJ_SITE ? d->site_xpos + 3 * id : d->xpos + 3 * id;
    EXPECT_NEAR(x[0], p.position.x, 1e-12) << p.name << " x";
    EXPECT_NEAR(x[1], p.position.y, 1e-12) << p.name << " y";
    EXPECT_NEAR(x[2], p.position.z, 1e-12) << p.name << " z";
  }

  // Task-specific facts that do not fit the table.
  const std::string task = f.task;
  if (task == "Humanoid") {
    // mass_center_xy at qpos0, computed as Gymnasium does from body_mass and xipos (§7).
    double mx = 0, my = 0, total = 0;
    for (int b = 0; b < m.nbody; ++b) {
      mx += m.body_mass[b] * d->xipos[3 * b];
      my += m.body_mass[b] * d->xipos[3 * b + 1];
      total += m.body_mass[b];
    }
    EXPECT_NEAR(mx / total, 0.0149565103743463, 1e-13);
    EXPECT_NEAR(my / total, 0.0, 1e-12);
  }
  if (task == "Humanoid" || task == "HumanoidStandup") {
    ASSERT_EQ(m.ntendon, 2);
    EXPECT_STREQ(mj_id2name(&m, mjOBJ_TENDON, 0), "left_hipknee");
    EXPECT_STREQ(mj_id2name(&m, mjOBJ_TENDON, 1), "right_hipknee");
  }
  auto geomId = [&](const char* name) {
    const int id = mj_name2id(&m, mjOBJ_GEOM, name);
    EXPECT_GE(id, 0) << "no geom " << name;
    return std::max(id, 0);
  };
  if (task == "Hopper") {
    // §4.2: friction 0.9 on torso, thigh and leg, 2.0 on the foot; margin 0.001, solimp .8 .8 .01.
    for (const char* g : {"torso_geom", "thigh_geom", "leg_geom"})
      EXPECT_EQ(m.geom_friction[3 * geomId(g)], 0.9) << g;
    EXPECT_EQ(m.geom_friction[3 * geomId("foot_geom")], 2.0);
    for (int g = 0; g < m.ngeom; ++g) {
      EXPECT_EQ(m.geom_margin[g], 0.001) << "geom " << g;
      EXPECT_EQ(m.geom_solimp[mjNIMP * g], 0.8) << "geom " << g;
      EXPECT_EQ(m.geom_solimp[mjNIMP * g + 1], 0.8) << "geom " << g;
      EXPECT_EQ(m.geom_solimp[mjNIMP * g + 2], 0.01) << "geom " << g;
    }
  }
  if (task == "Ant") {
    // §4.5: margin 0.01 and friction (1, 0.5, 0.5) on the robot's geoms.
    for (int g = 0; g < m.ngeom; ++g) {
      if (m.geom_bodyid[g] == 0) continue;
      EXPECT_EQ(m.geom_margin[g], 0.01) << "geom " << objectLabel(m, mjOBJ_GEOM, g);
      EXPECT_EQ(m.geom_friction[3 * g], 1.0) << "geom " << objectLabel(m, mjOBJ_GEOM, g);
      EXPECT_EQ(m.geom_friction[3 * g + 1], 0.5) << "geom " << objectLabel(m, mjOBJ_GEOM, g);
    }
  }
  if (task == "Humanoid" || task == "HumanoidStandup") {
    // §4.6: condim 1 and margin 0.001 on the body; the floor has condim 3, friction (1, .1, .1).
    for (int g = 0; g < m.ngeom; ++g) {
      if (m.geom_bodyid[g] == 0) continue;
      EXPECT_EQ(m.geom_condim[g], 1) << "geom " << objectLabel(m, mjOBJ_GEOM, g);
      EXPECT_EQ(m.geom_margin[g], 0.001) << "geom " << objectLabel(m, mjOBJ_GEOM, g);
    }
    const int floor = geomId("floor");
    EXPECT_EQ(m.geom_condim[floor], 3);
    EXPECT_EQ(m.geom_friction[3 * floor], 1.0);
    EXPECT_EQ(m.geom_friction[3 * floor + 1], 0.1);
    EXPECT_EQ(m.geom_friction[3 * floor + 2], 0.1);
  }
  if (task == "Walker2d") {
    // v5: both feet at friction 1.9.
    EXPECT_EQ(m.geom_friction[3 * geomId("foot_geom")], 1.9);
    EXPECT_EQ(m.geom_friction[3 * geomId("foot_left_geom")], 1.9);
  }
  if (task == "Swimmer") {
    EXPECT_EQ(m.opt.density, 4000);
    EXPECT_EQ(m.opt.viscosity, 0.1);
    for (int g = 0; g < m.ngeom; ++g) EXPECT_EQ(m.geom_contype[g], 0) << "geom " << g;
  }
  if (task == "InvertedPendulum" || task == "InvertedDoublePendulum" || task == "Reacher") {
    for (int g = 0; g < m.ngeom; ++g)
      EXPECT_EQ(m.geom_contype[g], 0) << "geom " << objectLabel(m, mjOBJ_GEOM, g) << " collides";
  }
  if (task == "InvertedDoublePendulum") {
    EXPECT_EQ(m.jnt_margin[mj_name2id(&m, mjOBJ_JOINT, "slider")], 0.01);
    EXPECT_EQ(m.nsite, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(Tasks, ModelFacts, testing::ValuesIn(allFacts()), factsName);

}  // namespace
