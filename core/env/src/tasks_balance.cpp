// InvertedPendulum-v5 and InvertedDoublePendulum-v5 (spec §2).
#include "task_support.hpp"
#include "tasks.hpp"

#include <cmath>

namespace onsac::env::detail {
namespace {

class InvertedPendulum final : public TaskBase<InvertedPendulumParams> {
 public:
  using TaskBase::TaskBase;

  void bind(Physics& physics) override {
    Binder b(physics, id());
    const std::string joints[] = {"slider", "hinge"};
    b.gather(joints, qi_, vi_);
    b.finish();
    size_state(physics);
    action_joints_ = {"slider"};
    layout_ = {{"qpos[slider,hinge]", 2}, {"qvel[slider,hinge]", 2}};
    info_names_ = {"reward_survive"};
    reset_info_.clear();
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    add_uniform(rng, p_.reset_noise_scale, qpos);
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_uniform(rng, p_.reset_noise_scale, qvel);
  }
  void observe(const Physics& physics, std::span<double> obs) override {
    read_state(physics);
    obs[0] = q_[qi_[0]];
    obs[1] = q_[qi_[1]];
    obs[2] = v_[vi_[0]];
    obs[3] = v_[vi_[1]];
  }
  void before_step(const Physics&) override {}
  Outcome after_step(const Physics&, std::span<const double>, std::span<const double> obs,
                     std::span<double> info) override {
    bool finite = true;
    for (double o : obs) finite = finite && std::isfinite(o);
    const bool terminated = !finite || std::fabs(obs[1]) > 0.2;
    const double reward = terminated ? 0.0 : 1.0;
    info[0] = reward;
    return {reward, terminated};
  }

 private:
  std::vector<std::int32_t> qi_, vi_;
};

class InvertedDoublePendulum final : public TaskBase<InvertedDoublePendulumParams> {
 public:
  using TaskBase::TaskBase;

  void bind(Physics& physics) override {
    Binder b(physics, id());
    const std::string joints[] = {"slider", "hinge", "hinge2"};
    b.gather(joints, qi_, vi_);
    tip_ = b.site("tip");
    constraint_ = b.quantity("qfrc_constraint");
    b.finish();
    size_state(physics);
    qfrc_.assign(physics.quantity_size(constraint_), 0.0);
    action_joints_ = {"slider"};
    layout_ = {{"qpos[slider]", 1},
               {"sin(qpos[hinge,hinge2])", 2},
               {"cos(qpos[hinge,hinge2])", 2},
               {"clip(qvel[slider,hinge,hinge2],-10,10)", 3},
               {"clip(qfrc_constraint[slider],-10,10)", 1}};
    info_names_ = {"reward_survive", "distance_penalty", "velocity_penalty"};
    reset_info_.clear();
  }
  void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                    std::span<double> qvel) override {
    std::copy(qpos0.begin(), qpos0.end(), qpos.begin());
    add_uniform(rng, p_.reset_noise_scale, qpos);
    std::fill(qvel.begin(), qvel.end(), 0.0);
    add_normal(rng, p_.reset_noise_scale, qvel);
  }
  void observe(const Physics& physics, std::span<double> obs) override {
    read_state(physics);
    physics.read_quantity(constraint_, qfrc_.data());
    obs[0] = q_[qi_[0]];
    obs[1] = std::sin(q_[qi_[1]]);
    obs[2] = std::sin(q_[qi_[2]]);
    obs[3] = std::cos(q_[qi_[1]]);
    obs[4] = std::cos(q_[qi_[2]]);
    for (int i = 0; i < 3; ++i) obs[5 + i] = clip(v_[vi_[i]], -10.0, 10.0);
    obs[8] = clip(qfrc_[vi_[0]], -10.0, 10.0);
  }
  void before_step(const Physics&) override {}
  Outcome after_step(const Physics& physics, std::span<const double>, std::span<const double>,
                     std::span<double> info) override {
    double tip[3];
    physics.site_position(tip_, tip);
    const double x = tip[0], y = tip[2];
    const bool terminated = y <= 1.0;
    const double v1 = v_[vi_[1]], v2 = v_[vi_[2]];
    const double dist_penalty = 0.01 * x * x + (y - 2.0) * (y - 2.0);
    const double vel_penalty = 1e-3 * v1 * v1 + 5e-3 * v2 * v2;
    const double alive_bonus = p_.healthy_reward * (terminated ? 0.0 : 1.0);
    const double reward = alive_bonus - dist_penalty - vel_penalty;
    info[0] = alive_bonus;
    info[1] = -dist_penalty;
    info[2] = -vel_penalty;
    return {reward, terminated};
  }

 private:
  std::vector<std::int32_t> qi_, vi_;
  std::int32_t tip_ = -1, constraint_ = -1;
  std::vector<double> qfrc_;
};

}  // namespace

std::unique_ptr<Task> make(const InvertedPendulumParams& p) {
  require_common(p.kId, p.frame_skip, p.max_episode_steps);
  require_non_negative(p.kId, "reset_noise_scale", p.reset_noise_scale);
  return std::make_unique<InvertedPendulum>(p);
}
std::unique_ptr<Task> make(const InvertedDoublePendulumParams& p) {
  require_common(p.kId, p.frame_skip, p.max_episode_steps);
  require_non_negative(p.kId, "reset_noise_scale", p.reset_noise_scale);
  return std::make_unique<InvertedDoublePendulum>(p);
}

}  // namespace onsac::env::detail
