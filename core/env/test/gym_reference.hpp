// An independent reimplementation of the Gymnasium v5 step for the tests: raw MuJoCo, Gymnasium's
// index-based formulas straight from ../shared/spec/gymnasium-v5-tasks.md, no onsac code. The env
// under test uses names, the physics contract and its own buffers; both must agree.
#pragma once

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace gymref {

struct Result {
  std::vector<double> obs;
  double reward = 0.0;
  bool terminated = false;
  std::map<std::string, double> info;
};

inline double clipd(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }
inline double sumsq(const double* x, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += x[i] * x[i];
  return s;
}
inline int body(const mjModel* m, const char* name) { return mj_name2id(m, mjOBJ_BODY, name); }

// The reset state of Gymnasium's reset_model() with default parameters, drawn in Gymnasium's
// order from `uniform(lo, hi)` and `normal()` (the env's generator stands in for NumPy's).
template <class Rng>
void reset_state(const std::string& id, const mjModel* m, Rng& rng, double* qpos, double* qvel) {
  std::copy(m->qpos0, m->qpos0 + m->nq, qpos);
  std::fill(qvel, qvel + m->nv, 0.0);
  auto uniform = [&](double* x, int n, double s) {
    for (int i = 0; i < n; ++i) x[i] += rng.uniform(-s, s);
  };
  auto normal = [&](double* x, int n, double s) {
    for (int i = 0; i < n; ++i) x[i] += s * rng.normal();
  };
  if (id == "Reacher-v5") {
    uniform(qpos, m->nq, 0.1);
    double g0, g1;
    do {
      g0 = rng.uniform(-0.2, 0.2);
      g1 = rng.uniform(-0.2, 0.2);
    } while (!(std::sqrt(g0 * g0 + g1 * g1) < 0.2));
    qpos[m->nq - 2] = g0;
    qpos[m->nq - 1] = g1;
    uniform(qvel, m->nv, 0.005);
    qvel[m->nv - 2] = qvel[m->nv - 1] = 0;
  } else if (id == "Pusher-v5") {
    double c0, c1;
    do {
      c0 = rng.uniform(-0.3, 0.0);
      c1 = rng.uniform(-0.2, 0.2);
    } while (!(std::sqrt(c0 * c0 + c1 * c1) > 0.17));
    qpos[m->nq - 4] = c0;
    qpos[m->nq - 3] = c1;
    qpos[m->nq - 2] = qpos[m->nq - 1] = 0;
    uniform(qvel, m->nv, 0.005);
    for (int i = m->nv - 4; i < m->nv; ++i) qvel[i] = 0;
  } else {
    const std::map<std::string, std::pair<double, bool>> noise = {
        // scale, normal qvel
        {"InvertedPendulum-v5", {0.01, false}},
        {"InvertedDoublePendulum-v5", {0.1, true}},
        {"Swimmer-v5", {0.1, false}},
        {"Hopper-v5", {5e-3, false}},
        {"Walker2d-v5", {5e-3, false}},
        {"HalfCheetah-v5", {0.1, true}},
        {"Ant-v5", {0.1, true}},
        {"Humanoid-v5", {1e-2, false}},
        {"HumanoidStandup-v5", {1e-2, false}}};
    const auto [s, normal_qvel] = noise.at(id);
    uniform(qpos, m->nq, s);
    if (normal_qvel) {
      normal(qvel, m->nv, s);
    } else {
      uniform(qvel, m->nv, s);
    }
  }
}

// Observation of the default parameters of each task.
inline std::vector<double> observe(const std::string& id, const mjModel* m, const mjData* d) {
  std::vector<double> o;
  auto qpos = [&](int a, int b) { o.insert(o.end(), d->qpos + a, d->qpos + b); };
  auto qvel = [&](int a, int b) { o.insert(o.end(), d->qvel + a, d->qvel + b); };
  auto clipped_qvel = [&](int a, int b) {
    for (int i = a; i < b; ++i) o.push_back(clipd(d->qvel[i], -10, 10));
  };
  auto rows = [&](const double* q, int width) {  // rows 1..nbody-1
    o.insert(o.end(), q + width, q + width * m->nbody);
  };
  if (id == "InvertedPendulum-v5") {
    qpos(0, 2);
    qvel(0, 2);
  } else if (id == "InvertedDoublePendulum-v5") {
    o = {d->qpos[0], std::sin(d->qpos[1]), std::sin(d->qpos[2]), std::cos(d->qpos[1]),
         std::cos(d->qpos[2])};
    clipped_qvel(0, 3);
    o.push_back(clipd(d->qfrc_constraint[0], -10, 10));
  } else if (id == "Reacher-v5") {
    o = {std::cos(d->qpos[0]), std::cos(d->qpos[1]), std::sin(d->qpos[0]), std::sin(d->qpos[1])};
    qpos(2, 4);
    qvel(0, 2);
    const int f = body(m, "fingertip"), t = body(m, "target");
    o.push_back(d->xpos[3 * f] - d->xpos[3 * t]);
    o.push_back(d->xpos[3 * f + 1] - d->xpos[3 * t + 1]);
  } else if (id == "Pusher-v5") {
    qpos(0, 7);
    qvel(0, 7);
    for (const char* n : {"tips_arm", "object", "goal"}) {
      const int b = body(m, n);
      o.insert(o.end(), d->xpos + 3 * b, d->xpos + 3 * b + 3);
    }
  } else if (id == "Swimmer-v5") {
    qpos(2, m->nq);
    qvel(0, m->nv);
  } else if (id == "Hopper-v5" || id == "Walker2d-v5") {
    qpos(1, m->nq);
    clipped_qvel(0, m->nv);
  } else if (id == "HalfCheetah-v5") {
    qpos(1, m->nq);
    qvel(0, m->nv);
  } else if (id == "Ant-v5") {
    qpos(2, m->nq);
    qvel(0, m->nv);
    for (int i = 6; i < 6 * m->nbody; ++i) o.push_back(clipd(d->cfrc_ext[i], -1, 1));
  } else {  // Humanoid-v5, HumanoidStandup-v5
    qpos(2, m->nq);
    qvel(0, m->nv);
    rows(d->cinert, 10);
    rows(d->cvel, 6);
    o.insert(o.end(), d->qfrc_actuator + 6, d->qfrc_actuator + m->nv);
    rows(d->cfrc_ext, 6);
  }
  return o;
}

inline void mass_center(const mjModel* m, const mjData* d, double* xy) {
  double sm = 0, sx = 0, sy = 0;
  for (int b = 0; b < m->nbody; ++b) {
    sm += m->body_mass[b];
    sx += m->body_mass[b] * d->xipos[3 * b];
    sy += m->body_mass[b] * d->xipos[3 * b + 1];
  }
  xy[0] = sx / sm;
  xy[1] = sy / sm;
}

// One Gymnasium step with default parameters: ctrl = action, frame_skip x mj_step, one
// mj_rnePostConstraint, then observation, reward, termination and info.
inline Result step(const std::string& id, const mjModel* m, mjData* d,
                   const std::vector<double>& action, int frame_skip) {
  const double dt = m->opt.timestep * frame_skip;
  const double x0 = d->qpos[0], y0 = d->qpos[1];
  const int torso = body(m, "torso");
  const double ax0 = torso >= 0 ? d->xpos[3 * torso] : 0,
               ay0 = torso >= 0 ? d->xpos[3 * torso + 1] : 0;
  double com0[2];
  mass_center(m, d, com0);
  std::copy(action.begin(), action.end(), d->ctrl);
  for (int i = 0; i < frame_skip; ++i) mj_step(m, d);
  mj_rnePostConstraint(m, d);

  Result r;
  r.obs = observe(id, m, d);
  const double a2 = sumsq(action.data(), static_cast<int>(action.size()));
  const double* q = d->qpos;
  const double* v = d->qvel;
  auto& info = r.info;
  if (id == "InvertedPendulum-v5") {
    bool finite = true;
    for (double x : r.obs) finite = finite && std::isfinite(x);
    r.terminated = !finite || std::fabs(q[1]) > 0.2;
    r.reward = r.terminated ? 0 : 1;
    info["reward_survive"] = r.reward;
  } else if (id == "InvertedDoublePendulum-v5") {
    const double x = d->site_xpos[0], y = d->site_xpos[2];
    r.terminated = y <= 1;
    const double dist = 0.01 * x * x + (y - 2) * (y - 2);
    const double vel = 1e-3 * v[1] * v[1] + 5e-3 * v[2] * v[2];
    const double alive = r.terminated ? 0 : 10;
    r.reward = alive - dist - vel;
    info = {{"reward_survive", alive}, {"distance_penalty", -dist}, {"velocity_penalty", -vel}};
  } else if (id == "Reacher-v5") {
    const int f = body(m, "fingertip"), t = body(m, "target");
    double dv[3];
    for (int k = 0; k < 3; ++k) dv[k] = d->xpos[3 * f + k] - d->xpos[3 * t + k];
    const double rd = -std::sqrt(sumsq(dv, 3)), rc = -a2;
    r.reward = rd + rc;
    info = {{"reward_dist", rd}, {"reward_ctrl", rc}};
  } else if (id == "Pusher-v5") {
    const double* tips = d->xpos + 3 * body(m, "tips_arm");
    const double* obj = d->xpos + 3 * body(m, "object");
    const double* goal = d->xpos + 3 * body(m, "goal");
    double v1[3], v2[3];
    for (int k = 0; k < 3; ++k) {
      v1[k] = obj[k] - tips[k];
      v2[k] = obj[k] - goal[k];
    }
    const double near = -std::sqrt(sumsq(v1, 3)) * 0.5, dist = -std::sqrt(sumsq(v2, 3)),
                 ctrl = -a2 * 0.1;
    r.reward = dist + ctrl + near;
    info = {{"reward_dist", dist}, {"reward_ctrl", ctrl}, {"reward_near", near}};
  } else if (id == "Swimmer-v5") {
    const double xv = (q[0] - x0) / dt, yv = (q[1] - y0) / dt;
    r.reward = xv - 1e-4 * a2;
    info = {{"x_position", q[0]},
            {"y_position", q[1]},
            {"distance_from_origin", std::sqrt(q[0] * q[0] + q[1] * q[1])},
            {"x_velocity", xv},
            {"y_velocity", yv},
            {"reward_forward", xv},
            {"reward_ctrl", -1e-4 * a2}};
  } else if (id == "Hopper-v5" || id == "Walker2d-v5") {
    bool healthy;
    if (id == "Hopper-v5") {
      bool state = true;
      for (int i = 2; i < m->nq; ++i) state = state && -100 < q[i] && q[i] < 100;
      for (int i = 0; i < m->nv; ++i) state = state && -100 < v[i] && v[i] < 100;
      healthy = state && 0.7 < q[1] && -0.2 < q[2] && q[2] < 0.2;
    } else {
      healthy = 0.8 < q[1] && q[1] < 2.0 && -1 < q[2] && q[2] < 1;
    }
    const double xv = (q[0] - x0) / dt;
    r.reward = (xv + (healthy ? 1 : 0)) - 1e-3 * a2;
    r.terminated = !healthy;
    info = {{"x_position", q[0]},        {"z_distance_from_origin", q[1] - 1.25},
            {"x_velocity", xv},          {"reward_forward", xv},
            {"reward_ctrl", -1e-3 * a2}, {"reward_survive", healthy ? 1.0 : 0.0}};
  } else if (id == "HalfCheetah-v5") {
    const double xv = (q[0] - x0) / dt;
    r.reward = xv - 0.1 * a2;
    info = {{"x_position", q[0]},
            {"x_velocity", xv},
            {"reward_forward", xv},
            {"reward_ctrl", -0.1 * a2}};
  } else if (id == "Ant-v5") {
    const double xv = (d->xpos[3 * torso] - ax0) / dt, yv = (d->xpos[3 * torso + 1] - ay0) / dt;
    bool finite = true;
    for (int i = 0; i < m->nq; ++i) finite = finite && std::isfinite(q[i]);
    for (int i = 0; i < m->nv; ++i) finite = finite && std::isfinite(v[i]);
    const bool healthy = finite && 0.2 <= q[2] && q[2] <= 1.0;
    double contact = 0;
    for (int i = 0; i < 6 * m->nbody; ++i) {
      const double c = clipd(d->cfrc_ext[i], -1, 1);
      contact += c * c;
    }
    contact *= 5e-4;
    r.reward = (xv + (healthy ? 1 : 0)) - (0.5 * a2 + contact);
    r.terminated = !healthy;
    info = {{"x_position", q[0]},
            {"y_position", q[1]},
            {"distance_from_origin", std::sqrt(q[0] * q[0] + q[1] * q[1])},
            {"x_velocity", xv},
            {"y_velocity", yv},
            {"reward_forward", xv},
            {"reward_ctrl", -0.5 * a2},
            {"reward_contact", -contact},
            {"reward_survive", healthy ? 1.0 : 0.0}};
  } else if (id == "Humanoid-v5") {
    double com1[2];
    mass_center(m, d, com1);
    const double xv = (com1[0] - com0[0]) / dt, yv = (com1[1] - com0[1]) / dt;
    const double ctrl = 0.1 * sumsq(d->ctrl, m->nu);
    const double contact = std::min(5e-7 * sumsq(d->cfrc_ext, 6 * m->nbody), 10.0);
    const bool healthy = 1.0 < q[2] && q[2] < 2.0;
    r.reward = (1.25 * xv + (healthy ? 5 : 0)) - (ctrl + contact);
    r.terminated = !healthy;
    info = {{"x_position", q[0]},
            {"y_position", q[1]},
            {"tendon_length[0]", d->ten_length[0]},
            {"tendon_length[1]", d->ten_length[1]},
            {"tendon_velocity[0]", d->ten_velocity[0]},
            {"tendon_velocity[1]", d->ten_velocity[1]},
            {"distance_from_origin", std::sqrt(q[0] * q[0] + q[1] * q[1])},
            {"x_velocity", xv},
            {"y_velocity", yv},
            {"reward_survive", healthy ? 5.0 : 0.0},
            {"reward_forward", 1.25 * xv},
            {"reward_ctrl", -ctrl},
            {"reward_contact", -contact}};
  } else {  // HumanoidStandup-v5
    const double uph = (q[2] - 0) / m->opt.timestep;
    const double ctrl = 0.1 * sumsq(d->ctrl, m->nu);
    const double impact = std::min(0.5e-6 * sumsq(d->cfrc_ext, 6 * m->nbody), 10.0);
    r.reward = uph - ctrl - impact + 1;
    info = {{"x_position", q[0]},
            {"y_position", q[1]},
            {"z_distance_from_origin", q[2] - m->qpos0[2]},
            {"tendon_length[0]", d->ten_length[0]},
            {"tendon_length[1]", d->ten_length[1]},
            {"tendon_velocity[0]", d->ten_velocity[0]},
            {"tendon_velocity[1]", d->ten_velocity[1]},
            {"reward_linup", uph},
            {"reward_quadctrl", -ctrl},
            {"reward_impact", -impact}};
  }
  return r;
}

}  // namespace gymref
