// The [agent] table of a PPO run (algorithm = "ppo"): continuous-action PPO as CleanRL's
// ppo_continuous_action.py (../../../../shared/spec/onsac-algorithm.md §8). The defaults are
// CleanRL's; every code-level optimisation is its own switch. The optimizer is
// [optimizer.agent] (one optimizer over the actor, its log-std and the critic, as CleanRL;
// default: adam, learning_rate 3e-4, eps 1e-5).
#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace onsac::agents {

struct PpoConfig {
  // ---- collection ----
  int num_envs = 1;      // parallel environments, stepped one after the other
  int num_steps = 2048;  // steps per environment per rollout (batch = num_envs * num_steps)

  // ---- returns ----
  double gamma = 0.99;
  double gae_lambda = 0.95;
  bool bootstrap_truncation = true;  // a time-limit end bootstraps from V(final observation)

  // ---- update ----
  int update_epochs = 10;
  int num_minibatches = 32;
  double clip_coef = 0.2;       // ratio clip (and value clip)
  bool clip_value_loss = true;  // PPO's clipped value loss
  double ent_coef = 0.0;
  double vf_coef = 0.5;
  bool clip_grad_norm = true;  // global gradient-norm clipping
  double max_grad_norm = 0.5;
  bool anneal_lr = true;            // linear decay of the learning rate to 0 over total_steps
  bool norm_adv = true;             // per-minibatch advantage normalisation
  std::optional<double> target_kl;  // stop the epochs early when approx_kl exceeds this

  // ---- normalisation ----
  bool norm_obs = true;     // running mean/std of the observations
  double obs_clip = 10.0;   // clip of the normalised observation
  bool norm_reward = true;  // divide rewards by the running std of the discounted return
  double reward_clip = 10.0;

  // ---- networks ----
  std::vector<int> actor_hidden{64, 64};
  std::vector<int> critic_hidden{64, 64};
  bool orthogonal_init = true;  // false: PyTorch's default Linear init
  double initial_log_std = 0.0;

  std::int64_t batch_size() const { return std::int64_t{num_envs} * num_steps; }
  std::int64_t minibatch_size() const { return batch_size() / num_minibatches; }

  template <class V>
  void visit(V& v) {
    using config::at_least;
    using config::non_negative;
    using config::positive;
    using config::range;
    v("num_envs", num_envs, "parallel environments (stepped sequentially)", at_least(1));
    v("num_steps", num_steps, "steps per environment per rollout", at_least(1));
    v("gamma", gamma, "discount factor", range(0.0, 1.0));
    v("gae_lambda", gae_lambda, "GAE lambda", range(0.0, 1.0));
    v("bootstrap_truncation", bootstrap_truncation,
      "a time-limit truncation bootstraps from V of the final observation (false: treated as a "
      "termination, as CleanRL)");
    v("update_epochs", update_epochs, "passes over the rollout per iteration", at_least(1));
    v("num_minibatches", num_minibatches, "minibatches per epoch (must divide the batch)",
      at_least(1));
    v("clip_coef", clip_coef, "ratio clip epsilon (also the value clip)", positive());
    v("clip_value_loss", clip_value_loss, "use PPO's clipped value loss");
    v("ent_coef", ent_coef, "entropy bonus coefficient", non_negative());
    v("vf_coef", vf_coef, "value loss coefficient", non_negative());
    v("clip_grad_norm", clip_grad_norm, "clip the global gradient norm to max_grad_norm");
    v("max_grad_norm", max_grad_norm, "global gradient-norm bound", positive());
    v("anneal_lr", anneal_lr, "anneal the learning rate linearly to 0 over train.total_steps");
    v("norm_adv", norm_adv, "normalise advantages per minibatch");
    v("target_kl", target_kl, "stop the epochs early when approx_kl exceeds this (unset: never)",
      positive());
    v("norm_obs", norm_obs, "normalise observations by their running mean and std");
    v("obs_clip", obs_clip, "clip the normalised observations to [-obs_clip, obs_clip]",
      positive());
    v("norm_reward", norm_reward,
      "scale rewards by the running std of the discounted return (Gymnasium NormalizeReward)");
    v("reward_clip", reward_clip, "clip the scaled rewards to [-reward_clip, reward_clip]",
      positive());
    v("actor_hidden", actor_hidden, "hidden layer widths of the policy mean network", at_least(1));
    v("critic_hidden", critic_hidden, "hidden layer widths of the value network", at_least(1));
    v("orthogonal_init", orthogonal_init,
      "orthogonal init (gains sqrt 2 hidden, 0.01 policy head, 1 value head, zero biases); false: "
      "PyTorch's default Linear init U(-1/sqrt(fan_in), 1/sqrt(fan_in))");
    v("initial_log_std", initial_log_std, "initial value of the state-independent log-std");
  }

  void validate(config::Validator& v) const {
    if (actor_hidden.empty()) v.error_at("actor_hidden", "the actor needs a hidden layer");
    if (critic_hidden.empty()) v.error_at("critic_hidden", "the critic needs a hidden layer");
    if (num_minibatches > batch_size())
      v.error_at("num_minibatches", "more minibatches than samples in a rollout");
    else if (batch_size() % num_minibatches != 0)
      v.error_at("num_minibatches",
                 "num_minibatches must divide the rollout batch num_envs * num_steps = " +
                     std::to_string(batch_size()));
  }
};

}  // namespace onsac::agents
