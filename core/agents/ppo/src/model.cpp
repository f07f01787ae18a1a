#include <onsac/agents/ppo/model.hpp>

#include <cmath>
#include <stdexcept>

namespace onsac::agents::ppo {

using nn::Index;

nn::MlpSpec ActorCriticSpec::actor_mlp() const {
  nn::MlpSpec s;
  s.input_dim = obs_dim;
  s.hidden = actor_hidden;
  s.output_dim = action_dim;
  s.hidden_gain = std::sqrt(2.0);
  s.output_gain = 0.01;
  return s;
}

nn::MlpSpec ActorCriticSpec::critic_mlp() const {
  nn::MlpSpec s;
  s.input_dim = obs_dim;
  s.hidden = critic_hidden;
  s.output_dim = 1;
  s.hidden_gain = std::sqrt(2.0);
  s.output_gain = 1.0;
  return s;
}

namespace {

template <class T>
std::span<T> slice(std::vector<T>& v, Index offset, Index count) {
  return {v.data() + offset, static_cast<std::size_t>(count)};
}

// torch.nn.Linear's default: kaiming_uniform_(a = sqrt 5) for W and U(-1/sqrt(fan_in), ...) for b,
// i.e. both uniform in +-1/sqrt(fan_in).
template <class T>
void pytorch_default_init(nn::Mlp<T>& net, Rng& rng) {
  const auto& s = net.spec();
  for (Index l = 0; l < s.num_layers(); ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(s.layer_in(l)));
    auto w = net.weight(l);
    for (Index j = 0; j < w.cols(); ++j)
      for (Index i = 0; i < w.rows(); ++i) w(i, j) = static_cast<T>(rng.uniform(-bound, bound));
    auto b = net.bias(l);
    for (Index i = 0; i < b.size(); ++i) b(i) = static_cast<T>(rng.uniform(-bound, bound));
  }
}

}  // namespace

template <class T>
Index ActorCritic<T>::num_params(const ActorCriticSpec& spec) {
  return nn::Mlp<T>::num_params(spec.actor_mlp()) + spec.action_dim +
         nn::Mlp<T>::num_params(spec.critic_mlp());
}

template <class T>
ActorCritic<T>::ActorCritic(const ActorCriticSpec& spec)
    : spec_(spec),
      params_(static_cast<std::size_t>(num_params(spec)), T(0)),
      grads_(params_.size(), T(0)),
      actor_(spec.actor_mlp(), slice(params_, 0, nn::Mlp<T>::num_params(spec.actor_mlp())),
             slice(grads_, 0, nn::Mlp<T>::num_params(spec.actor_mlp()))),
      critic_(spec.critic_mlp(),
              slice(params_, nn::Mlp<T>::num_params(spec.actor_mlp()) + spec.action_dim,
                    nn::Mlp<T>::num_params(spec.critic_mlp())),
              slice(grads_, nn::Mlp<T>::num_params(spec.actor_mlp()) + spec.action_dim,
                    nn::Mlp<T>::num_params(spec.critic_mlp()))),
      gaussian_(spec.action_dim) {
  if (spec.obs_dim < 1 || spec.action_dim < 1)
    throw std::invalid_argument("ActorCritic: empty observation or action");
  for (T& v : log_std()) v = static_cast<T>(spec.initial_log_std);
}

template <class T>
void ActorCritic<T>::init(Rng& actor_rng, Rng& critic_rng) {
  if (spec_.orthogonal_init) {
    actor_.init(actor_rng);
    critic_.init(critic_rng);
  } else {
    pytorch_default_init(actor_, actor_rng);
    pytorch_default_init(critic_, critic_rng);
  }
  for (T& v : log_std()) v = static_cast<T>(spec_.initial_log_std);
}

template <class T>
void ActorCritic<T>::grow(Index m) {
  if (logp_.cols() >= m) return;
  logp_.resize(1, m);
  d_logp_.resize(1, m);
  d_mu_.resize(spec_.action_dim, m);
  d_v_.resize(1, m);
  gaussian_.reserve(m);
}

template <class T>
void ActorCritic<T>::reserve(Index max_batch) {
  actor_.reserve(max_batch);
  critic_.reserve(max_batch);
  grow(max_batch);
}

template <class T>
void ActorCritic<T>::log_prob(const nn::ConstMatrixRef<T>& obs,
                              const nn::ConstMatrixRef<T>& actions, nn::MatrixRef<T> out) {
  grow(obs.cols());
  const auto mu = actor_.forward(obs);
  gaussian_.log_prob(mu, log_std().data(), actions, out);
}

template <class T>
LossStats ActorCritic<T>::loss_and_grad(const nn::ConstMatrixRef<T>& obs,
                                        const nn::ConstMatrixRef<T>& actions,
                                        std::span<const T> old_logp, std::span<const T> advantages,
                                        std::span<const T> returns, std::span<const T> old_values,
                                        const LossConfig& cfg) {
  const Index m = obs.cols();
  const auto um = static_cast<std::size_t>(m);
  if (actions.cols() != m || old_logp.size() != um || advantages.size() != um ||
      returns.size() != um || old_values.size() != um)
    throw std::invalid_argument("ActorCritic::loss_and_grad: minibatch size mismatch");
  grow(m);
  LossStats s;

  // Policy: L_pi - ent_coef * H.
  const auto mu = actor_.forward(obs);
  gaussian_.log_prob(mu, log_std().data(), actions, logp_.leftCols(m));
  const PolicyLossStats p = clipped_surrogate<T>({logp_.data(), um}, old_logp, advantages,
                                                 cfg.clip_coef, {d_logp_.data(), um});
  T* d_log_std = grads_.data() + actor_size();
  gaussian_.backward(d_logp_.leftCols(m), d_mu_.leftCols(m), d_log_std, nn::GradMode::overwrite);
  s.entropy = gaussian_.entropy(log_std().data());
  for (Index d = 0; d < spec_.action_dim; ++d) d_log_std[d] -= static_cast<T>(cfg.ent_coef);
  actor_.backward(d_mu_.leftCols(m), nn::GradMode::overwrite);

  // Value: vf_coef * L_v.
  const auto v = critic_.forward(obs);
  s.value_loss = value_loss<T>({v.data(), um}, old_values, returns, cfg.clip_value_loss,
                               cfg.clip_coef, {d_v_.data(), um});
  d_v_.leftCols(m) *= static_cast<T>(cfg.vf_coef);
  critic_.backward(d_v_.leftCols(m), nn::GradMode::overwrite);

  s.policy_loss = p.loss;
  s.approx_kl = p.approx_kl;
  s.old_approx_kl = p.old_approx_kl;
  s.clipfrac = p.clipfrac;
  s.loss = p.loss - cfg.ent_coef * s.entropy + cfg.vf_coef * s.value_loss;
  return s;
}

template class ActorCritic<float>;
template class ActorCritic<double>;

}  // namespace onsac::agents::ppo
