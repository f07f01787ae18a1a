#include <onsac/agents/random/random_agent.hpp>

#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

namespace onsac::agents {
namespace {

struct RandomConfig {
  int episodes_per_iteration = 1;
  template <class V>
  void visit(V& v) {
    v("episodes_per_iteration", episodes_per_iteration, "episodes collected per iteration",
      config::at_least(1));
  }
};

class UniformPolicy final : public train::Policy {
 public:
  explicit UniformPolicy(const env::Box& space) : space_(space) {}
  void act(const double*, double* action, bool deterministic, Rng& rng) override {
    for (std::size_t i = 0; i < space_.size(); ++i)
      action[i] = deterministic ? 0.5 * (space_.low[i] + space_.high[i])
                                : rng.uniform(space_.low[i], space_.high[i]);
  }

 private:
  env::Box space_;
};

class RandomAgent final : public train::Algorithm {
 public:
  RandomAgent(const RandomConfig& cfg, std::unique_ptr<env::Env> env, std::uint64_t seed)
      : cfg_(cfg),
        env_(std::move(env)),
        policy_(env_->action_space()),
        rng_(Rng::derive(seed, "random.actions")),
        obs_(env_->observation_size()),
        action_(env_->action_size()) {
    env_->seed(Rng::derive(seed, "random.env").next());
  }

  std::vector<std::string> metric_names() const override {
    return {"train_return", "train_length", "episodes"};
  }

  void iterate(std::vector<double>& m) override {
    double sum_return = 0, sum_length = 0;
    for (int e = 0; e < cfg_.episodes_per_iteration; ++e) {
      env_->reset(obs_);
      double ret = 0;
      int len = 0;
      for (;;) {
        policy_.act(obs_.data(), action_.data(), false, rng_);
        const env::StepResult s = env_->step(action_, obs_);
        ++steps_;
        ++len;
        ret += s.reward;
        if (!std::isfinite(s.reward) || !s.physics_ok)
          throw train::NumericalError("the simulation became unstable (reward " +
                                      std::to_string(s.reward) + ")");
        if (s.terminated || s.truncated) break;
      }
      sum_return += ret;
      sum_length += len;
      ++episodes_;
    }
    last_return_ = sum_return / cfg_.episodes_per_iteration;
    m[0] = last_return_;
    m[1] = sum_length / cfg_.episodes_per_iteration;
    m[2] = static_cast<double>(episodes_);
  }

  std::uint64_t env_steps() const override { return steps_; }
  std::string progress_text() const override {
    char buf[48];
    std::snprintf(buf, sizeof buf, "train %.1f", last_return_);
    return buf;
  }
  train::Policy& policy() override { return policy_; }

  void save(train::Checkpoint& c) const override {
    c.put_value("random/steps", steps_);
    c.put_value("random/episodes", episodes_);
    c.put_value("random/last_return", last_return_);
    c.put_value("random/rng", rng_.state());
    c.put_value("random/env_rng", env_->reset_rng().state());
  }
  void load(const train::Checkpoint& c) override {
    steps_ = c.get_value<std::uint64_t>("random/steps");
    episodes_ = c.get_value<std::uint64_t>("random/episodes");
    last_return_ = c.get_value<double>("random/last_return");
    rng_.set_state(c.get_value<Rng::State>("random/rng"));
    env_->reset_rng().set_state(c.get_value<Rng::State>("random/env_rng"));
  }

 private:
  RandomConfig cfg_;
  std::unique_ptr<env::Env> env_;
  UniformPolicy policy_;
  Rng rng_;
  std::vector<double> obs_, action_;
  std::uint64_t steps_ = 0, episodes_ = 0;
  double last_return_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace

std::unique_ptr<train::Algorithm> make_random(train::AlgorithmContext& ctx) {
  const auto cfg = config::bind<RandomConfig>(ctx.agent);
  ctx.resolved.insert_or_assign("agent", config::to_table(cfg));
  return std::make_unique<RandomAgent>(cfg, ctx.make_env(), ctx.seed);
}

}  // namespace onsac::agents
