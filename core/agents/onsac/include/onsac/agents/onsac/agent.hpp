// The ON-SAC agent (spec §2): one iterate() = collect N_e episodes, N_u critic steps on the
// replay buffer, one full-batch actor step on the fresh episodes, one temperature step.
//
// The phases are public so that tests can drive and inspect them one at a time; a training run
// only calls the train::Algorithm interface. iterate() is atomic: between two calls the actor
// buffer D is consumed and the environment is between episodes, so a checkpoint holds networks,
// optimizer states, the replay buffer, every generator and the counters, and nothing else.
//
// Random streams, all Rng::derive(seed, name): "onsac.init.actor", "onsac.init.critic",
// "onsac.warmup" (uniform warm-up actions), "onsac.explore" (exploration noise),
// "onsac.minibatch" (replay indices), "onsac.next_action" (a' ~ pi(.|s') of the TD targets),
// "onsac.actor" (the actor step's reparameterisation noise); the environment's reset noise is
// env.seed(seed) ("env.reset").
#pragma once

#include <onsac/agents/common/action_scaler.hpp>
#include <onsac/agents/common/piecewise_optimizer.hpp>
#include <onsac/agents/common/replay_buffer.hpp>
#include <onsac/agents/onsac/config.hpp>
#include <onsac/agents/onsac/critics.hpp>
#include <onsac/agents/onsac/update_rules.hpp>
#include <onsac/nn/policy.hpp>
#include <onsac/nn/thread_pool.hpp>
#include <onsac/optimizer.hpp>
#include <onsac/train/algorithm.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace onsac::agents {

class OnsacAgent final : public train::Algorithm {
 public:
  struct Optimizers {
    std::shared_ptr<Optimizer> actor, critic, temperature;
  };
  // The optimizers must have been created for actor_param_count(), critic_param_count() and 1
  // parameters. A critic optimizer that is a PiecewiseOptimizer over critic_pieces() (what
  // make_onsac() builds for an "elementwise" plugin) is stepped piece by piece on the agent's
  // threads; any other one with one step() call. Throws std::invalid_argument for an environment
  // the config cannot handle.
  OnsacAgent(const OnsacConfig& config, std::unique_ptr<env::Env> env, Optimizers optimizers,
             std::uint64_t seed);
  ~OnsacAgent() override;

  static std::size_t actor_param_count(const OnsacConfig& c, std::size_t obs, std::size_t act);
  static std::size_t critic_param_count(const OnsacConfig& c, std::size_t obs, std::size_t act);
  // The consecutive pieces of the critic parameters (split_sizes() into kCriticPieces): the
  // pieces of a piecewise critic optimizer and of the gradient norm's partial sums. They do not
  // depend on the thread count.
  static constexpr std::size_t kCriticPieces = 8;
  static std::vector<std::size_t> critic_pieces(const OnsacConfig& c, std::size_t obs,
                                                std::size_t act);

  // ---- train::Algorithm ----
  std::vector<std::string> metric_names() const override;
  void iterate(std::vector<double>& metrics) override;
  std::uint64_t env_steps() const override { return env_steps_; }
  std::string progress_text() const override;
  train::Policy& policy() override;
  void save(train::Checkpoint& checkpoint) const override;
  void load(const train::Checkpoint& checkpoint) override;

  // ---- the phases of iterate() ----
  struct Collected {
    int episodes = 0;
    std::uint64_t steps = 0;
    double return_mean = 0, length_mean = 0;
  };
  // N_e complete episodes: every step into the replay buffer and into D.
  Collected collect();
  // What iterate() does before its N_u critic updates: the critic optimizer's reset (when
  // configured) and forget_next_heads().
  void start_critic_phase();
  // One critic gradient step (minibatch, next actions, targets, loss, optimizer step). The
  // actor does not change between two actor steps, so its head (mu, raw log-std) on s' is
  // memoized per replay slot: a slot's s' goes through the actor's MLP once after each
  // collect(), actor_update(), load() or non-const access to the actor or the replay buffer
  // (forget_next_heads()), and a' is sampled from the memoized head with fresh noise each time.
  // The results are the bits of running the actor on every minibatch (tested).
  void critic_update();
  // The columns the actor's MLP computed for the memoized heads so far (a counter for the
  // benchmark; not part of the checkpoint).
  std::uint64_t next_head_forwards() const noexcept { return next_head_forwards_; }
  // The actor step on D, then the temperature step (same samples, pre-update actor).
  void actor_update();

  // What the last critic_update() used and computed (G = K groups with independent minibatches,
  // 1 otherwise; B = batch size).
  struct CriticStep {
    std::vector<std::uint32_t> slots;  // G*B replay slots, group g at [g*B, (g+1)*B)
    nn::Matrix<float> input;           // (obs+act) x 2B*G: per group [s, a | s', a'] columns
    nn::Matrix<float> next_eps;        // A x G*B: the noise of a' = tanh(mu + sigma eps)
    std::vector<float> next_log_prob;  // G*B: log pi(a'|s')
    nn::Matrix<float> target;          // K x B: y
    std::vector<double> loss;          // K: mean (y - Q)^2
    double q_mean = 0, grad_norm = 0;
  };
  const CriticStep& last_critic_step() const noexcept { return cs_; }

  // The actor buffer D of the last collect() and what the last actor_update() computed.
  struct ActorBatch {
    nn::Matrix<float> obs;      // obs x capacity; the first size columns are D's states
    std::vector<float> weight;  // w = gamma^t (or 1)
    std::vector<float> mask;    // 0 for the step that terminated its episode
    std::size_t size = 0;
    nn::Matrix<float> eps;     // A x size*R: the reparameterisation noise of the actor step
    std::vector<double> coef;  // per state: c_s (update_rules.hpp)
    double loss = 0, entropy = 0, grad_norm = 0, alpha_used = 0, alpha_loss = 0;
  };
  const ActorBatch& actor_batch() const noexcept { return ab_; }
  // Replaces D (states as columns, one weight and mask each; at most the capacity of
  // episodes_per_iteration full episodes), for benchmarks and tests of the actor step.
  void set_actor_batch(const nn::ConstMatrixRef<float>& obs, std::span<const float> weight,
                       std::span<const float> mask);

  // ---- state ----
  const OnsacConfig& config() const noexcept { return cfg_; }
  env::Env& env() noexcept { return *env_; }
  // The non-const accessors forget the memoized heads of pi on s' (see critic_update()): a
  // caller may change the replay buffer or the actor through them (but not through a reference
  // kept past the next critic_update()).
  const ReplayBuffer& replay() const noexcept { return replay_; }
  ReplayBuffer& replay() noexcept {
    forget_next_heads();
    return replay_;
  }
  const nn::TanhGaussianPolicy<float>& actor() const noexcept { return *actor_; }
  nn::TanhGaussianPolicy<float>& actor() noexcept {
    forget_next_heads();
    return *actor_;
  }
  Critics& critics() noexcept { return *critics_; }
  Critics* target_critics() noexcept { return target_.get(); }
  const Optimizers& optimizers() const noexcept { return opt_; }
  double alpha() const noexcept { return temperature_alpha(temp_mode_, temp_x_); }
  float temperature_param() const noexcept { return temp_x_; }
  double target_entropy() const noexcept { return target_entropy_; }
  std::uint64_t iterations() const noexcept { return iterations_; }
  std::uint64_t critic_updates_done() const noexcept { return critic_updates_total_; }
  // N_u of an iteration that collected `steps` env steps.
  int critic_updates_for(std::uint64_t steps) const noexcept;

  // One action for one observation (the evaluation policy; see train::Policy::act).
  void act(const double* observation, double* action, bool deterministic, Rng& rng);

 private:
  class EvalPolicy;
  void check_observation(const std::vector<double>& obs) const;
  void check_parameters() const;
  // The critic gradient norm (cs_.grad_norm) and the critic optimizer's step, piece by piece on
  // the pool.
  void critic_step();
  void memoize_next_heads();
  void forget_next_heads() noexcept { ++head_epoch_; }

  OnsacConfig cfg_;
  std::unique_ptr<env::Env> env_;
  Optimizers opt_;
  std::size_t O_, A_;
  int K_, B_, G_, R_;
  CriticTarget target_mode_;
  TerminalMask mask_mode_;
  Temperature temp_mode_;
  double target_entropy_;
  ActionScaler scaler_;

  std::unique_ptr<nn::ThreadPool> pool_;
  std::unique_ptr<nn::TanhGaussianPolicy<float>> actor_;
  std::unique_ptr<Critics> critics_, target_;
  PiecewiseOptimizer* critic_opt_pieces_ = nullptr;  // opt_.critic, when split as grad_off_
  std::vector<std::size_t> grad_off_;                // critic_pieces() as offsets, then the end
  std::vector<double> grad_sq_;                      // per piece: the sum of the squared gradients
  // critic_step()'s tasks: worker w takes the w-th contiguous share of the pieces, which holds
  // (mostly) the parameters of the critics whose gradients that core computed (the networks give
  // each worker a contiguous share of the members, nn/README.md).
  std::vector<nn::Index> piece_plan_;
  ReplayBuffer replay_;
  float temp_x_ = 0;

  Rng rng_warmup_, rng_explore_, rng_minibatch_, rng_next_, rng_actor_;
  std::uint64_t env_steps_ = 0, iterations_ = 0, episodes_ = 0, critic_updates_total_ = 0;
  double last_train_return_;

  // Work buffers (sized once).
  std::vector<double> obs_, next_obs_, env_action_;
  std::vector<float> obs_f_, next_obs_f_, action_f_;
  nn::Matrix<float> one_obs_, one_eps_;
  CriticStep cs_;
  nn::Matrix<float> dY_;
  std::vector<float> reward_, mask_;
  ActorBatch ab_;
  // pi's head on s' per replay slot (head rows x capacity), valid where next_head_epoch_[slot] ==
  // head_epoch_; the s' and slots of the columns still to compute.
  nn::Matrix<float> next_head_, head_batch_, miss_obs_;
  std::vector<std::uint64_t> next_head_epoch_;
  std::uint64_t head_epoch_ = 1, next_head_forwards_ = 0;
  std::vector<std::uint32_t> miss_slots_;
  nn::Matrix<float> xa_, dxa_, dya_, d_action_, d_log_prob_;
  nn::Index actor_chunk_ = 512;
  // Sums over the current critic phase (metrics).
  std::vector<double> phase_loss_;
  double phase_q_ = 0, phase_grad_ = 0;
  std::unique_ptr<EvalPolicy> eval_policy_;
};

}  // namespace onsac::agents
