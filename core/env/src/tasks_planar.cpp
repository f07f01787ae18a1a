// The planar locomotion tasks (spec §4.1-§4.4): Swimmer-v5, Hopper-v5, Walker2d-v5 and
// HalfCheetah-v5. They read only qpos and qvel, so stale derived quantities do not affect them.
#include "task_support.hpp"
#include "tasks.hpp"

#include <cmath>

namespace onsac::env::detail {
namespace {

// Observation [positions (minus the first `excluded`), velocities (optionally clipped to +-10)],
// x velocity from the first position coordinate.
template <class P>
class PlanarTask : public TaskBase<P> {
 protected:
  using Base = TaskBase<P>;
  using Base::p_;
  using Base::q_;
  using Base::qpos0_;
  using Base::v_;

  PlanarTask(const P& params, std::vector<std::string> joints, std::vector<std::string> actuated,
             std::size_t excluded, bool clip_velocity)
      : Base(params), joints_(std::move(joints)), excluded_(excluded), clip_(clip_velocity) {
    this->action_joints_ = std::move(actuated);
  }

  void bind_planar(Physics& physics) {
    Binder b(physics, this->id());
    b.gather(joints_, qi_, vi_);
    b.finish();
    this->size_state(physics);
    first_ = p_.exclude_current_positions_from_observation ? excluded_ : 0;
    const std::string pos_name = "qpos[" + joints_[first_] + ".." + joints_.back() + "]";
    const std::string vel_name = std::string(clip_ ? "clip(" : "") + "qvel[" + joints_.front() +
                                 ".." + joints_.back() + "]" + (clip_ ? ",-10,10)" : "");
    this->layout_ = {{pos_name, qi_.size() - first_}, {vel_name, vi_.size()}};
  }

 public:
  void observe(const Physics& physics, std::span<double> obs) override {
    this->read_state(physics);
    std::size_t k = 0;
    for (std::size_t i = first_; i < qi_.size(); ++i) obs[k++] = q_[qi_[i]];
    for (std::size_t i = 0; i < vi_.size(); ++i) {
      obs[k++] = clip_ ? clip(v_[vi_[i]], -10.0, 10.0) : v_[vi_[i]];
    }
  }
  void before_step(const Physics& physics) override {
    this->read_state(physics);
    x_before_ = q_[qi_[0]];
    y_before_ = q_[qi_[1]];
  }

 protected:
  // Called after observe(): q_ / v_ hold the post-step state.
  double x() const { return q_[qi_[0]]; }
  double q(std::size_t i) const { return q_[qi_[i]]; }
  double v(std::size_t i) const { return v_[vi_[i]]; }
  std::size_t nq() const { return qi_.size(); }
  std::size_t nv() const { return vi_.size(); }
  double dt(const Physics& physics) const { return physics.info().timestep * p_.frame_skip; }

  std::vector<std::string> joints_;
  std::vector<std::int32_t> qi_, vi_;
  std::size_t excluded_ = 1, first_ = 1;
  bool clip_ = false;
  double x_before_ = 0.0, y_before_ = 0.0;
};

class Swimmer final : public PlanarTask<SwimmerParams> {
 public:
  explicit Swimmer(const SwimmerParams& p)
      : PlanarTask(p, {"slider1", "slider2", "free_body_rot", "motor1_rot", "motor2_rot"},
                   {"motor1_rot", "motor2_rot"}, 2, false) {}
  void bind(Physics& physics) override {
    bind_planar(physics);
    info_names_ = {"x_position", "y_position",     "distance_from_origin", "x_velocity",
                   "y_velocity", "reward_forward", "reward_ctrl"};
    set_reset_info({"x_position", "y_position", "distance_from_origin"});
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    add_uniform(rng, p_.reset_noise_scale, qpos);
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_uniform(rng, p_.reset_noise_scale, qvel);
  }
  void reset_info_values(const Physics& physics, std::span<double> info) override {
    TaskBase::reset_info_values(physics, info);
    read_state(physics);
    info[0] = q(0);
    info[1] = q(1);
    info[2] = distance();
  }
  Outcome after_step(const Physics& physics, std::span<const double> action,
                     std::span<const double>, std::span<double> info) override {
    const double x_velocity = (q(0) - x_before_) / dt(physics);
    const double y_velocity = (q(1) - y_before_) / dt(physics);
    const double forward_reward = p_.forward_reward_weight * x_velocity;
    const double ctrl_cost = p_.ctrl_cost_weight * sum_squares(action);
    info[0] = q(0);
    info[1] = q(1);
    info[2] = distance();
    info[3] = x_velocity;
    info[4] = y_velocity;
    info[5] = forward_reward;
    info[6] = -ctrl_cost;
    return {forward_reward - ctrl_cost, false};
  }

 private:
  double distance() const {
    const double dx = q(0) - qpos0_[qi_[0]], dy = q(1) - qpos0_[qi_[1]];
    return std::sqrt(dx * dx + dy * dy);
  }
};

// Hopper and Walker2d: the same reward, info and reset; they differ in the health rule.
template <class P>
class Walker : public PlanarTask<P> {
 protected:
  using PT = PlanarTask<P>;
  using PT::p_;
  using PT::q;
  using PT::v;
  Walker(const P& p, std::vector<std::string> joints, std::vector<std::string> actuated)
      : PT(p, std::move(joints), std::move(actuated), 1, true) {}
  virtual bool is_healthy() const = 0;

 public:
  void bind(Physics& physics) override {
    this->bind_planar(physics);
    this->info_names_ = {"x_position",  "z_distance_from_origin", "x_velocity", "reward_forward",
                         "reward_ctrl", "reward_survive"};
    this->set_reset_info({"x_position", "z_distance_from_origin"});
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    add_uniform(rng, p_.reset_noise_scale, qpos);
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_uniform(rng, p_.reset_noise_scale, qvel);
  }
  void reset_info_values(const Physics& physics, std::span<double> info) override {
    TaskBase<P>::reset_info_values(physics, info);
    this->read_state(physics);
    info[0] = q(0);
    info[1] = z_distance();
  }
  Outcome after_step(const Physics& physics, std::span<const double> action,
                     std::span<const double>, std::span<double> info) override {
    const double x_velocity = (q(0) - this->x_before_) / this->dt(physics);
    const bool healthy = is_healthy();
    const double forward_reward = p_.forward_reward_weight * x_velocity;
    const double healthy_reward = (healthy ? 1.0 : 0.0) * p_.healthy_reward;
    const double ctrl_cost = p_.ctrl_cost_weight * sum_squares(action);
    info[0] = q(0);
    info[1] = z_distance();
    info[2] = x_velocity;
    info[3] = forward_reward;
    info[4] = -ctrl_cost;
    info[5] = healthy_reward;
    return {(forward_reward + healthy_reward) - ctrl_cost, !healthy && p_.terminate_when_unhealthy};
  }

 private:
  double z_distance() const { return q(1) - this->qpos0_[this->qi_[1]]; }
};

class Hopper final : public Walker<HopperParams> {
 public:
  explicit Hopper(const HopperParams& p)
      : Walker(p, {"rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint"},
               {"thigh_joint", "leg_joint", "foot_joint"}) {}

 protected:
  bool is_healthy() const override {
    const auto& s = p_.healthy_state_range;
    bool state = true;
    for (std::size_t i = 2; i < nq(); ++i) state = state && s[0] < q(i) && q(i) < s[1];
    for (std::size_t i = 0; i < nv(); ++i) state = state && s[0] < v(i) && v(i) < s[1];
    const double z = q(1), angle = q(2);
    const bool z_ok = p_.healthy_z_range[0] < z && z < p_.healthy_z_range[1];
    const bool angle_ok = p_.healthy_angle_range[0] < angle && angle < p_.healthy_angle_range[1];
    return state && z_ok && angle_ok;
  }
};

class Walker2d final : public Walker<Walker2dParams> {
 public:
  explicit Walker2d(const Walker2dParams& p)
      : Walker(p,
               {"rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint",
                "thigh_left_joint", "leg_left_joint", "foot_left_joint"},
               {"thigh_joint", "leg_joint", "foot_joint", "thigh_left_joint", "leg_left_joint",
                "foot_left_joint"}) {}

 protected:
  bool is_healthy() const override {
    const double z = q(1), angle = q(2);
    return p_.healthy_z_range[0] < z && z < p_.healthy_z_range[1] &&
           p_.healthy_angle_range[0] < angle && angle < p_.healthy_angle_range[1];
  }
};

class HalfCheetah final : public PlanarTask<HalfCheetahParams> {
 public:
  explicit HalfCheetah(const HalfCheetahParams& p)
      : PlanarTask(
            p, {"rootx", "rootz", "rooty", "bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"},
            {"bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"}, 1, false) {}
  void bind(Physics& physics) override {
    bind_planar(physics);
    info_names_ = {"x_position", "x_velocity", "reward_forward", "reward_ctrl"};
    set_reset_info({"x_position"});
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    add_uniform(rng, p_.reset_noise_scale, qpos);
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_normal(rng, p_.reset_noise_scale, qvel);
  }
  void reset_info_values(const Physics& physics, std::span<double> info) override {
    TaskBase::reset_info_values(physics, info);
    read_state(physics);
    info[0] = q(0);
  }
  Outcome after_step(const Physics& physics, std::span<const double> action,
                     std::span<const double>, std::span<double> info) override {
    const double x_velocity = (q(0) - x_before_) / dt(physics);
    const double forward_reward = p_.forward_reward_weight * x_velocity;
    const double ctrl_cost = p_.ctrl_cost_weight * sum_squares(action);
    info[0] = q(0);
    info[1] = x_velocity;
    info[2] = forward_reward;
    info[3] = -ctrl_cost;
    return {forward_reward - ctrl_cost, false};
  }
};

template <class P>
void require_planar(const P& p) {
  require_common(p.kId, p.frame_skip, p.max_episode_steps);
  require_non_negative(p.kId, "reset_noise_scale", p.reset_noise_scale);
}

}  // namespace

std::unique_ptr<Task> make(const SwimmerParams& p) {
  require_planar(p);
  return std::make_unique<Swimmer>(p);
}
std::unique_ptr<Task> make(const HopperParams& p) {
  require_planar(p);
  require_range(p.kId, "healthy_state_range", p.healthy_state_range);
  require_range(p.kId, "healthy_z_range", p.healthy_z_range);
  require_range(p.kId, "healthy_angle_range", p.healthy_angle_range);
  return std::make_unique<Hopper>(p);
}
std::unique_ptr<Task> make(const Walker2dParams& p) {
  require_planar(p);
  require_range(p.kId, "healthy_z_range", p.healthy_z_range);
  require_range(p.kId, "healthy_angle_range", p.healthy_angle_range);
  return std::make_unique<Walker2d>(p);
}
std::unique_ptr<Task> make(const HalfCheetahParams& p) {
  require_planar(p);
  return std::make_unique<HalfCheetah>(p);
}

}  // namespace onsac::env::detail
