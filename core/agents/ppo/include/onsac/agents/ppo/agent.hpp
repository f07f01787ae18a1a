// The PPO agent: CleanRL's ppo_continuous_action.py loop on the project's core.
//
// One iteration = one rollout of num_steps steps of each of the num_envs environments (stepped
// one after the other, a batch of num_envs observations per policy evaluation), then
// update_epochs passes of num_minibatches shuffled minibatches over the num_envs * num_steps
// samples:
//   - the learning rate is lr0 * (1 - k / K) at iteration k = 0, 1, ... with
//     K = ceil(total_steps / batch) (anneal_lr), so that it reaches 0 at the end of the run;
//   - actions are drawn from N(mu(s), diag(exp(log_std))^2), clipped to the action bounds for the
//     environment; the stored and trained action is the unclipped sample;
//   - observations are normalised by the running statistics (updated with every observation the
//     environments return, final observations and reset observations included), rewards scaled by
//     the running std of the discounted return (running_stats.hpp);
//   - a truncation bootstraps from V(final observation) (normalised like any other observation),
//     a termination does not (gae.hpp); the final observation's value uses the critic of the
//     rollout, as every other value of the batch;
//   - one optimizer over all parameters, the global gradient norm clipped to max_grad_norm.
//
// Checkpoints hold the parameters, optimizer state, normaliser statistics, random streams,
// counters and the state of every environment mid-episode. MuJoCo's state includes solver warm
// starts that a reset cannot restore, so an environment is saved as the random-generator state
// before its episode's reset plus the actions of the episode so far; load() replays them (at most
// max_episode_steps steps per environment) and checks that the replay reproduces the saved
// observation bit for bit. A resumed run therefore continues bit-identically.
#pragma once

#include <onsac/agents/ppo/config.hpp>
#include <onsac/agents/ppo/model.hpp>
#include <onsac/agents/ppo/running_stats.hpp>
#include <onsac/common/random.hpp>
#include <onsac/env/env.hpp>
#include <onsac/optimizer.hpp>
#include <onsac/train/algorithm.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace onsac::agents {

class PpoAgent;

// The policy as evaluation sees it: the frozen observation statistics of the agent, the mean
// network and the log-std; it never updates the statistics.
class PpoPolicy final : public train::Policy {
 public:
  explicit PpoPolicy(PpoAgent& agent) : agent_(agent) {}
  void act(const double* observation, double* action, bool deterministic, Rng& rng) override;

 private:
  PpoAgent& agent_;
  std::vector<float> obs_;
};

class PpoAgent final : public train::Algorithm {
 public:
  PpoAgent(const PpoConfig& config, std::vector<std::unique_ptr<env::Env>> envs,
           std::shared_ptr<Optimizer> optimizer, std::uint64_t seed, std::uint64_t total_steps);

  static std::size_t param_count(const PpoConfig& config, std::size_t obs_dim,
                                 std::size_t action_dim);

  std::vector<std::string> metric_names() const override;
  void iterate(std::vector<double>& metrics) override;
  std::uint64_t env_steps() const override { return env_steps_; }
  std::string progress_text() const override;
  train::Policy& policy() override { return policy_; }
  void save(train::Checkpoint& checkpoint) const override;
  void load(const train::Checkpoint& checkpoint) override;

  // The rollout of the last collection (sample i = t * num_envs + e).
  struct Rollout {
    nn::Matrix<float> obs;        // O x B: normalised observations the actions were taken in
    nn::Matrix<float> actions;    // A x B: sampled actions (unclipped)
    nn::Matrix<float> final_obs;  // O x B: normalised final observation where a truncation
                                  // bootstraps (other columns unspecified)
    std::vector<float> logp, values, next_values, rewards, advantages, returns;
    std::vector<std::uint8_t> terminated;  // no bootstrap (termination, or truncation without)
    std::vector<std::uint8_t> ended;       // episode boundary (terminated or truncated)
  };

  // iterate() = collect_rollout() + update_from_rollout() + metrics; exposed for tests.
  void collect_rollout();
  void update_from_rollout();
  const Rollout& rollout() const noexcept { return ro_; }

  // For the policy and tests.
  const PpoConfig& config() const noexcept { return cfg_; }
  ppo::ActorCritic<float>& model() noexcept { return model_; }
  const ppo::ObservationNormalizer& obs_normalizer() const noexcept { return obs_norm_; }
  const ppo::RewardScaler& reward_scaler() const noexcept { return reward_scaler_; }
  const env::Box& action_space() const noexcept { return envs_.front().env->action_space(); }
  std::uint64_t iterations() const noexcept { return iterations_; }
  // The learning rate of iteration k (annealing included).
  double learning_rate_at(std::uint64_t k) const noexcept;

 private:
  struct EnvSlot {
    std::unique_ptr<env::Env> env;
    std::vector<double> raw_obs;          // the last observation the environment returned
    Rng::State episode_start{};           // reset generator state before this episode's reset
    std::vector<double> episode_actions;  // actions handed to step() in this episode
    double episode_return = 0;
    std::int64_t episode_length = 0;
  };
  struct Collected {
    double return_sum = 0, length_sum = 0;
    std::uint64_t episodes = 0;
  };
  struct UpdateStats {
    double policy_loss = 0, value_loss = 0, entropy = 0, approx_kl = 0, old_approx_kl = 0;
    double clipfrac = 0, grad_norm = 0;
    std::uint64_t updates = 0;
    double seconds = 0;
  };

  void start_episode(EnvSlot& slot, std::size_t e);
  Collected collect();
  void compute_advantages();
  UpdateStats update();
  double explained_variance() const;
  void numerical(const std::string& what, double value) const;

  PpoConfig cfg_;
  std::vector<EnvSlot> envs_;
  std::size_t O_, A_, E_, T_, B_, M_;
  std::shared_ptr<Optimizer> opt_;
  double lr0_;
  std::uint64_t num_iterations_;
  ppo::ActorCritic<float> model_;
  ppo::ObservationNormalizer obs_norm_;
  ppo::RewardScaler reward_scaler_;
  ppo::LossConfig loss_cfg_;
  nn::DiagonalGaussian<float> gaussian_;  // log-probabilities of the collected actions
  Rng rng_action_, rng_shuffle_;
  PpoPolicy policy_;

  Rollout ro_;
  Collected collected_;
  UpdateStats updated_;
  nn::Matrix<float> next_obs_;  // O x E: the normalised current observation of every env
  // Workspaces.
  nn::Matrix<float> sample_, logp_tmp_, mb_obs_, mb_actions_;
  std::vector<float> mb_logp_, mb_adv_, mb_adv_norm_, mb_ret_, mb_val_;
  std::vector<std::uint32_t> perm_;
  std::vector<double> action_env_;

  std::uint64_t env_steps_ = 0, iterations_ = 0, episodes_ = 0;
  double last_train_return_;
  double last_approx_kl_;
};

}  // namespace onsac::agents
