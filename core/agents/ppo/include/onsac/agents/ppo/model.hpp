// PPO's networks (CleanRL's Agent): a policy-mean MLP obs -> mu (A), a state-independent log-std
// vector, and a value MLP obs -> V (1), tanh hidden units, linear outputs. The policy is the
// unsquashed diagonal Gaussian N(mu(s), diag(exp(log_std))^2) (nn::DiagonalGaussian).
//
// All parameters are one flat buffer, params() = [actor MLP | log-std (A) | critic MLP], with the
// gradients of the total loss in grads() (same layout), so one optimizer and one global gradient
// norm cover everything, as CleanRL's single Adam over agent.parameters().
//
// loss_and_grad() evaluates the PPO loss of a minibatch (losses.hpp)
//   L = L_pi - ent_coef * H + vf_coef * L_v,   H = sum(log_std) + A (1 + log 2 pi) / 2
// and writes dL/dparams into grads() (overwritten).
#pragma once

#include <onsac/agents/ppo/losses.hpp>
#include <onsac/common/random.hpp>
#include <onsac/nn/gaussian.hpp>
#include <onsac/nn/mlp.hpp>

#include <span>
#include <vector>

namespace onsac::agents::ppo {

struct ActorCriticSpec {
  nn::Index obs_dim = 0;
  nn::Index action_dim = 0;
  std::vector<nn::Index> actor_hidden{64, 64};
  std::vector<nn::Index> critic_hidden{64, 64};
  bool orthogonal_init = true;
  double initial_log_std = 0.0;

  // Gains of CleanRL's layer_init: sqrt(2) hidden, 0.01 policy head, 1 value head.
  nn::MlpSpec actor_mlp() const;
  nn::MlpSpec critic_mlp() const;
};

struct LossConfig {
  double clip_coef = 0.2;
  bool clip_value_loss = true;
  double ent_coef = 0.0;
  double vf_coef = 0.5;
};

struct LossStats {
  double loss = 0, policy_loss = 0, value_loss = 0, entropy = 0;
  double approx_kl = 0, old_approx_kl = 0, clipfrac = 0;
};

template <class T>
class ActorCritic {
 public:
  explicit ActorCritic(const ActorCriticSpec& spec);
  ActorCritic(const ActorCritic&) = delete;
  ActorCritic& operator=(const ActorCritic&) = delete;

  static nn::Index num_params(const ActorCriticSpec& spec);

  const ActorCriticSpec& spec() const noexcept { return spec_; }
  std::span<T> params() noexcept { return params_; }
  std::span<const T> params() const noexcept { return params_; }
  std::span<T> grads() noexcept { return grads_; }
  std::span<const T> grads() const noexcept { return grads_; }
  std::span<T> log_std() noexcept { return params().subspan(actor_size(), action_dim()); }
  std::span<const T> log_std() const noexcept {
    return params().subspan(actor_size(), action_dim());
  }
  nn::Mlp<T>& actor() noexcept { return actor_; }
  nn::Mlp<T>& critic() noexcept { return critic_; }
  nn::Index action_dim() const noexcept { return spec_.action_dim; }

  // Orthogonal (or PyTorch-default) weights, zero (or uniform) biases, log-std = initial_log_std.
  void init(Rng& actor_rng, Rng& critic_rng);
  void reserve(nn::Index max_batch);

  // mu (A x N) and V (1 x N) of observations (O x N); views valid until the next call of the same
  // network.
  nn::ConstMatrixMap<T> mean(const nn::ConstMatrixRef<T>& obs) { return actor_.forward(obs); }
  nn::ConstMatrixMap<T> value(const nn::ConstMatrixRef<T>& obs) { return critic_.forward(obs); }

  // log pi(actions | obs) (1 x N) under the current parameters (runs the actor forward).
  void log_prob(const nn::ConstMatrixRef<T>& obs, const nn::ConstMatrixRef<T>& actions,
                nn::MatrixRef<T> out);

  // The minibatch loss and its gradient into grads(). obs: O x M, actions: A x M (the sampled,
  // unclipped actions); old_logp, advantages (as used, i.e. already normalised if wanted),
  // returns, old_values: M values each.
  LossStats loss_and_grad(const nn::ConstMatrixRef<T>& obs, const nn::ConstMatrixRef<T>& actions,
                          std::span<const T> old_logp, std::span<const T> advantages,
                          std::span<const T> returns, std::span<const T> old_values,
                          const LossConfig& config);

 private:
  std::size_t actor_size() const noexcept { return static_cast<std::size_t>(actor_.num_params()); }
  void grow(nn::Index m);

  ActorCriticSpec spec_;
  std::vector<T> params_, grads_;
  nn::Mlp<T> actor_, critic_;
  nn::DiagonalGaussian<T> gaussian_;
  nn::Matrix<T> logp_, d_logp_, d_mu_, d_v_;
};

extern template class ActorCritic<float>;
extern template class ActorCritic<double>;

}  // namespace onsac::agents::ppo
