// Reacher-v5 and Pusher-v5 (spec §3). Rewards are computed after the step, from the stale body
// positions the engine reports (Gymnasium's get_body_com is the body frame origin, xpos).
#include "task_support.hpp"
#include "tasks.hpp"

#include <cmath>

namespace onsac::env::detail {
namespace {

class Reacher final : public TaskBase<ReacherParams> {
 public:
  using TaskBase::TaskBase;

  void bind(Physics& physics) override {
    Binder b(physics, id());
    const std::string joints[] = {"joint0", "joint1", "target_x", "target_y"};
    b.gather(joints, qi_, vi_);
    fingertip_ = b.body("fingertip");
    target_ = b.body("target");
    b.finish();
    size_state(physics);
    action_joints_ = {"joint0", "joint1"};
    layout_ = {{"cos(qpos[joint0,joint1])", 2},
               {"sin(qpos[joint0,joint1])", 2},
               {"qpos[target_x,target_y]", 2},
               {"qvel[joint0,joint1]", 2},
               {"(xpos[fingertip]-xpos[target])[x,y]", 2}};
    info_names_ = {"reward_dist", "reward_ctrl"};
    reset_info_.clear();
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    const double s = p_.reset_noise_scale;
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    add_uniform(rng, s, qpos);
    double goal[2];
    do {
      goal[0] = rng.uniform(-0.2, 0.2);
      goal[1] = rng.uniform(-0.2, 0.2);
    } while (!(std::sqrt(goal[0] * goal[0] + goal[1] * goal[1]) < 0.2));
    qpos[qi_[2]] = goal[0];
    qpos[qi_[3]] = goal[1];
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_uniform(rng, s / 20.0, qvel);
    qvel[vi_[2]] = 0.0;
    qvel[vi_[3]] = 0.0;
  }
  void observe(const Physics& physics, std::span<double> obs) override {
    read_state(physics);
    BodyState f, t;
    physics.body_state(fingertip_, &f);
    physics.body_state(target_, &t);
    obs[0] = std::cos(q_[qi_[0]]);
    obs[1] = std::cos(q_[qi_[1]]);
    obs[2] = std::sin(q_[qi_[0]]);
    obs[3] = std::sin(q_[qi_[1]]);
    obs[4] = q_[qi_[2]];
    obs[5] = q_[qi_[3]];
    obs[6] = v_[vi_[0]];
    obs[7] = v_[vi_[1]];
    obs[8] = f.pos[0] - t.pos[0];
    obs[9] = f.pos[1] - t.pos[1];
  }
  void before_step(const Physics&) override {}
  Outcome after_step(const Physics& physics, std::span<const double> action,
                     std::span<const double>, std::span<double> info) override {
    BodyState f, t;
    physics.body_state(fingertip_, &f);
    physics.body_state(target_, &t);
    const double reward_dist = -norm3(f.pos, t.pos) * p_.reward_dist_weight;
    const double reward_ctrl = -sum_squares(action) * p_.reward_control_weight;
    info[0] = reward_dist;
    info[1] = reward_ctrl;
    return {reward_dist + reward_ctrl, false};
  }

 private:
  std::vector<std::int32_t> qi_, vi_;
  std::int32_t fingertip_ = -1, target_ = -1;
};

class Pusher final : public TaskBase<PusherParams> {
 public:
  using TaskBase::TaskBase;

  void bind(Physics& physics) override {
    Binder b(physics, id());
    action_joints_ = {"r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint",
                      "r_elbow_flex_joint",   "r_forearm_roll_joint",  "r_wrist_flex_joint",
                      "r_wrist_roll_joint"};
    b.gather(action_joints_, arm_q_, arm_v_);
    const std::string others[] = {"obj_slidey", "obj_slidex", "goal_slidey", "goal_slidex"};
    b.gather(others, obj_q_, obj_v_);
    tips_ = b.body("tips_arm");
    object_ = b.body("object");
    goal_ = b.body("goal");
    b.finish();
    size_state(physics);
    layout_ = {{"qpos[arm joints]", 7},
               {"qvel[arm joints]", 7},
               {"xpos[tips_arm]", 3},
               {"xpos[object]", 3},
               {"xpos[goal]", 3}};
    info_names_ = {"reward_dist", "reward_ctrl", "reward_near"};
    reset_info_.clear();
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    double c[2];
    do {
      c[0] = rng.uniform(-0.3, 0.0);
      c[1] = rng.uniform(-0.2, 0.2);
    } while (!(std::sqrt(c[0] * c[0] + c[1] * c[1]) > 0.17));
    qpos[obj_q_[0]] = c[0];  // obj_slidey takes the first draw (spec §6.7)
    qpos[obj_q_[1]] = c[1];
    qpos[obj_q_[2]] = 0.0;
    qpos[obj_q_[3]] = 0.0;
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_uniform(rng, p_.reset_noise_scale, qvel);
    for (std::int32_t i : obj_v_) qvel[i] = 0.0;
  }
  void observe(const Physics& physics, std::span<double> obs) override {
    read_state(physics);
    for (std::size_t i = 0; i < 7; ++i) obs[i] = q_[arm_q_[i]];
    for (std::size_t i = 0; i < 7; ++i) obs[7 + i] = v_[arm_v_[i]];
    BodyState s;
    physics.body_state(tips_, &s);
    std::copy_n(s.pos, 3, &obs[14]);
    physics.body_state(object_, &s);
    std::copy_n(s.pos, 3, &obs[17]);
    physics.body_state(goal_, &s);
    std::copy_n(s.pos, 3, &obs[20]);
  }
  void before_step(const Physics&) override {}
  Outcome after_step(const Physics& physics, std::span<const double> action,
                     std::span<const double>, std::span<double> info) override {
    BodyState tips, object, goal;
    physics.body_state(tips_, &tips);
    physics.body_state(object_, &object);
    physics.body_state(goal_, &goal);
    const double reward_near = -norm3(object.pos, tips.pos) * p_.reward_near_weight;
    const double reward_dist = -norm3(object.pos, goal.pos) * p_.reward_dist_weight;
    const double reward_ctrl = -sum_squares(action) * p_.reward_control_weight;
    info[0] = reward_dist;
    info[1] = reward_ctrl;
    info[2] = reward_near;
    return {reward_dist + reward_ctrl + reward_near, false};
  }

 private:
  std::vector<std::int32_t> arm_q_, arm_v_, obj_q_, obj_v_;
  std::int32_t tips_ = -1, object_ = -1, goal_ = -1;
};

}  // namespace

std::unique_ptr<Task> make(const ReacherParams& p) {
  require_common(p.kId, p.frame_skip, p.max_episode_steps);
  require_non_negative(p.kId, "reset_noise_scale", p.reset_noise_scale);
  return std::make_unique<Reacher>(p);
}
std::unique_ptr<Task> make(const PusherParams& p) {
  require_common(p.kId, p.frame_skip, p.max_episode_steps);
  require_non_negative(p.kId, "reset_noise_scale", p.reset_noise_scale);
  return std::make_unique<Pusher>(p);
}

}  // namespace onsac::env::detail
