#include <onsac/agents/common/serialize.hpp>
#include <onsac/agents/ppo/agent.hpp>
#include <onsac/agents/ppo/gae.hpp>
#include <onsac/agents/ppo/losses.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace onsac::agents {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;

std::vector<nn::Index> widths(const std::vector<int>& v) { return {v.begin(), v.end()}; }

ppo::ActorCriticSpec model_spec(const PpoConfig& c, std::size_t obs_dim, std::size_t action_dim) {
  ppo::ActorCriticSpec s;
  s.obs_dim = static_cast<nn::Index>(obs_dim);
  s.action_dim = static_cast<nn::Index>(action_dim);
  s.actor_hidden = widths(c.actor_hidden);
  s.critic_hidden = widths(c.critic_hidden);
  s.orthogonal_init = c.orthogonal_init;
  s.initial_log_std = c.initial_log_std;
  return s;
}

bool all_finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::string env_prefix(std::size_t e) { return "ppo/env/" + std::to_string(e); }

}  // namespace

// ------------------------------------------------------------------------------------------------
// Policy (evaluation).
// ------------------------------------------------------------------------------------------------

void PpoPolicy::act(const double* observation, double* action, bool deterministic, Rng& rng) {
  auto& model = agent_.model();
  const auto O = static_cast<std::size_t>(model.spec().obs_dim);
  const auto A = static_cast<std::size_t>(model.spec().action_dim);
  obs_.resize(O);
  agent_.obs_normalizer().normalize({observation, O}, obs_);
  const Eigen::Map<const nn::Matrix<float>> x(obs_.data(), static_cast<nn::Index>(O), 1);
  const auto mu = model.mean(x);
  const auto log_std = model.log_std();
  const env::Box& box = agent_.action_space();
  for (std::size_t d = 0; d < A; ++d) {
    double a = mu(static_cast<nn::Index>(d), 0);
    if (!deterministic) a += std::exp(static_cast<double>(log_std[d])) * rng.normal();
    action[d] = std::clamp(a, box.low[d], box.high[d]);
  }
}

// ------------------------------------------------------------------------------------------------
// Construction.
// ------------------------------------------------------------------------------------------------

std::size_t PpoAgent::param_count(const PpoConfig& config, std::size_t obs_dim,
                                  std::size_t action_dim) {
  return static_cast<std::size_t>(
      ppo::ActorCritic<float>::num_params(model_spec(config, obs_dim, action_dim)));
}

PpoAgent::PpoAgent(const PpoConfig& config, std::vector<std::unique_ptr<env::Env>> envs,
                   std::shared_ptr<Optimizer> optimizer, std::uint64_t seed,
                   std::uint64_t total_steps)
    : cfg_(config),
      O_(envs.empty() ? 0 : envs.front()->observation_size()),
      A_(envs.empty() ? 0 : envs.front()->action_size()),
      E_(envs.size()),
      T_(static_cast<std::size_t>(config.num_steps)),
      B_(E_ * T_),
      M_(static_cast<std::size_t>(config.minibatch_size())),
      opt_(std::move(optimizer)),
      lr0_(opt_ ? opt_->learning_rate() : 0.0),
      num_iterations_(
          std::max<std::uint64_t>(1, (total_steps + B_ - 1) / std::max<std::size_t>(B_, 1))),
      model_(model_spec(config, O_, A_)),
      obs_norm_(O_, config.norm_obs, config.obs_clip),
      reward_scaler_(E_, config.gamma, config.norm_reward, config.reward_clip),
      loss_cfg_{config.clip_coef, config.clip_value_loss, config.ent_coef, config.vf_coef},
      gaussian_(static_cast<nn::Index>(A_)),
      rng_action_(Rng::derive(seed, "ppo.action")),
      rng_shuffle_(Rng::derive(seed, "ppo.minibatch")),
      policy_(*this),
      last_train_return_(kNaN),
      last_approx_kl_(kNaN) {
  if (envs.empty() || static_cast<int>(envs.size()) != config.num_envs)
    throw std::invalid_argument("PpoAgent: expected num_envs environments");
  if (!opt_ || opt_->size() != static_cast<std::size_t>(model_.params().size()))
    throw std::invalid_argument("PpoAgent: the optimizer does not match the parameter count");
  if (M_ == 0 || B_ % static_cast<std::size_t>(config.num_minibatches) != 0)
    throw std::invalid_argument("PpoAgent: num_minibatches must divide num_envs * num_steps");
  for (const auto& e : envs)
    if (e->observation_size() != O_ || e->action_size() != A_)
      throw std::invalid_argument("PpoAgent: the environments differ in their dimensions");

  Rng init_actor = Rng::derive(seed, "ppo.init.actor");
  Rng init_critic = Rng::derive(seed, "ppo.init.critic");
  model_.init(init_actor, init_critic);
  model_.reserve(static_cast<nn::Index>(std::max(M_, E_)));

  const auto O = static_cast<nn::Index>(O_), A = static_cast<nn::Index>(A_);
  const auto B = static_cast<nn::Index>(B_), M = static_cast<nn::Index>(M_);
  ro_.obs.resize(O, B);
  ro_.actions.resize(A, B);
  ro_.final_obs.setZero(O, B);
  for (auto* v :
       {&ro_.logp, &ro_.values, &ro_.next_values, &ro_.rewards, &ro_.advantages, &ro_.returns})
    v->assign(B_, 0.0f);
  ro_.terminated.assign(B_, 0);
  ro_.ended.assign(B_, 0);
  next_obs_.resize(O, static_cast<nn::Index>(E_));
  sample_.resize(A, static_cast<nn::Index>(E_));
  logp_tmp_.resize(1, static_cast<nn::Index>(E_));
  mb_obs_.resize(O, M);
  mb_actions_.resize(A, M);
  for (auto* v : {&mb_logp_, &mb_adv_, &mb_adv_norm_, &mb_ret_, &mb_val_}) v->assign(M_, 0.0f);
  perm_.resize(B_);
  action_env_.resize(A_);
  gaussian_.reserve(static_cast<nn::Index>(E_));

  envs_.resize(E_);
  for (std::size_t e = 0; e < E_; ++e) {
    EnvSlot& s = envs_[e];
    s.env = std::move(envs[e]);
    s.env->seed(Rng::derive(seed, "ppo.env." + std::to_string(e)).next());
    s.raw_obs.assign(O_, 0.0);
    s.episode_actions.reserve(static_cast<std::size_t>(std::max(0, s.env->max_episode_steps())) *
                              A_);
    start_episode(s, e);
  }
}

void PpoAgent::numerical(const std::string& what, double value) const {
  // The trainer's message names the env step and the iteration.
  throw train::NumericalError("PPO: " + what + " is " + nonfinite_name(value));
}

void PpoAgent::start_episode(EnvSlot& s, std::size_t e) {
  s.episode_start = s.env->reset_rng().state();
  s.episode_actions.clear();
  s.env->reset(s.raw_obs);
  if (const auto i = first_nonfinite(std::span<const double>(s.raw_obs)))
    numerical("reset observation " + std::to_string(*i), s.raw_obs[*i]);
  obs_norm_.update_and_normalize(s.raw_obs, {next_obs_.col(static_cast<nn::Index>(e)).data(), O_});
  s.episode_return = 0;
  s.episode_length = 0;
}

double PpoAgent::learning_rate_at(std::uint64_t k) const noexcept {
  if (!cfg_.anneal_lr) return lr0_;
  const double frac = 1.0 - static_cast<double>(k) / static_cast<double>(num_iterations_);
  return lr0_ * std::max(frac, 0.0);
}

// ------------------------------------------------------------------------------------------------
// Collection.
// ------------------------------------------------------------------------------------------------

PpoAgent::Collected PpoAgent::collect() {
  Collected c;
  const auto E = static_cast<nn::Index>(E_);
  const auto log_std = model_.log_std();
  for (std::size_t t = 0; t < T_; ++t) {
    const auto i0 = static_cast<nn::Index>(t * E_);
    ro_.obs.middleCols(i0, E) = next_obs_;
    {
      const auto mu = model_.mean(next_obs_);
      for (nn::Index e = 0; e < E; ++e)
        for (std::size_t d = 0; d < A_; ++d) {
          const auto dd = static_cast<nn::Index>(d);
          const double eps = rng_action_.normal();
          sample_(dd, e) =
              static_cast<float>(mu(dd, e) + std::exp(static_cast<double>(log_std[d])) * eps);
        }
      gaussian_.log_prob(mu, log_std.data(), sample_, logp_tmp_);
    }
    ro_.actions.middleCols(i0, E) = sample_;
    const auto v = model_.value(next_obs_);
    for (std::size_t e = 0; e < E_; ++e) {
      ro_.logp[t * E_ + e] = logp_tmp_(0, static_cast<nn::Index>(e));
      ro_.values[t * E_ + e] = v(0, static_cast<nn::Index>(e));
    }

    for (std::size_t e = 0; e < E_; ++e) {
      const std::size_t i = t * E_ + e;
      EnvSlot& s = envs_[e];
      const env::Box& box = s.env->action_space();
      for (std::size_t d = 0; d < A_; ++d)
        action_env_[d] = std::clamp(
            static_cast<double>(ro_.actions(static_cast<nn::Index>(d), static_cast<nn::Index>(i))),
            box.low[d], box.high[d]);
      s.episode_actions.insert(s.episode_actions.end(), action_env_.begin(), action_env_.end());
      const env::StepResult r = s.env->step(action_env_, s.raw_obs);
      if (!r.physics_ok)
        throw train::NumericalError("PPO: the simulation became unstable (env " +
                                    std::to_string(e) + ", episode step " +
                                    std::to_string(s.episode_length + 1) + ")");
      if (!std::isfinite(r.reward)) numerical("reward", r.reward);
      if (const auto k = first_nonfinite(std::span<const double>(s.raw_obs)))
        numerical("observation " + std::to_string(*k), s.raw_obs[*k]);
      ++env_steps_;
      s.episode_return += r.reward;
      ++s.episode_length;

      const bool ended = r.terminated || r.truncated;
      const bool bootstrap = r.truncated && !r.terminated && cfg_.bootstrap_truncation;
      ro_.rewards[i] = static_cast<float>(reward_scaler_.scale(e, r.reward, r.terminated));
      ro_.terminated[i] = ended && !bootstrap ? 1 : 0;
      ro_.ended[i] = ended ? 1 : 0;
      const auto col = static_cast<nn::Index>(e);
      obs_norm_.update_and_normalize(s.raw_obs, {next_obs_.col(col).data(), O_});
      ro_.next_values[i] = 0.0f;
      if (bootstrap) {
        ro_.final_obs.col(static_cast<nn::Index>(i)) = next_obs_.col(col);
        ro_.next_values[i] = model_.value(next_obs_.middleCols(col, 1))(0, 0);
      }
      if (ended) {
        c.return_sum += s.episode_return;
        c.length_sum += static_cast<double>(s.episode_length);
        ++c.episodes;
        ++episodes_;
        start_episode(s, e);
      }
    }
  }
  // Bootstrap values of the last step.
  const auto v = model_.value(next_obs_);
  for (std::size_t e = 0; e < E_; ++e) {
    const std::size_t i = (T_ - 1) * E_ + e;
    if (!ro_.ended[i]) ro_.next_values[i] = v(0, static_cast<nn::Index>(e));
  }
  return c;
}

void PpoAgent::compute_advantages() {
  for (std::size_t i = 0; i + E_ < B_; ++i)
    if (!ro_.ended[i]) ro_.next_values[i] = ro_.values[i + E_];
  ppo::GaeInput in{ro_.rewards, ro_.values, ro_.next_values, ro_.terminated, ro_.ended, T_, E_};
  ppo::compute_gae(in, cfg_.gamma, cfg_.gae_lambda, ro_.advantages, ro_.returns);
}

// ------------------------------------------------------------------------------------------------
// Update.
// ------------------------------------------------------------------------------------------------

PpoAgent::UpdateStats PpoAgent::update() {
  UpdateStats u;
  const auto t0 = Clock::now();
  opt_->set_learning_rate(learning_rate_at(iterations_));
  for (std::size_t i = 0; i < B_; ++i) perm_[i] = static_cast<std::uint32_t>(i);
  const auto n_mb = static_cast<std::size_t>(cfg_.num_minibatches);
  const auto params = model_.params();
  const auto grads = model_.grads();
  for (int epoch = 0; epoch < cfg_.update_epochs; ++epoch) {
    for (std::size_t i = B_ - 1; i > 0; --i) std::swap(perm_[i], perm_[rng_shuffle_.below(i + 1)]);
    double epoch_kl = 0;
    for (std::size_t b = 0; b < n_mb; ++b) {
      for (std::size_t k = 0; k < M_; ++k) {
        const std::uint32_t idx = perm_[b * M_ + k];
        const auto kk = static_cast<nn::Index>(k), ii = static_cast<nn::Index>(idx);
        mb_obs_.col(kk) = ro_.obs.col(ii);
        mb_actions_.col(kk) = ro_.actions.col(ii);
        mb_logp_[k] = ro_.logp[idx];
        mb_adv_[k] = ro_.advantages[idx];
        mb_ret_[k] = ro_.returns[idx];
        mb_val_[k] = ro_.values[idx];
      }
      if (cfg_.norm_adv)
        ppo::normalize_advantages<float>(mb_adv_, mb_adv_norm_);
      else
        mb_adv_norm_ = mb_adv_;
      const ppo::LossStats s = model_.loss_and_grad(mb_obs_, mb_actions_, mb_logp_, mb_adv_norm_,
                                                    mb_ret_, mb_val_, loss_cfg_);
      if (!std::isfinite(s.loss)) numerical("the loss", s.loss);
      double sq = 0;
      for (const float g : grads) sq += static_cast<double>(g) * g;
      const double norm = std::sqrt(sq);
      if (!std::isfinite(norm)) numerical("the gradient norm", norm);
      if (cfg_.clip_grad_norm) {
        const double coef = cfg_.max_grad_norm / (norm + 1e-6);
        if (coef < 1.0) {
          const auto f = static_cast<float>(coef);
          for (float& g : grads) g *= f;
        }
      }
      opt_->step(params, grads);
      u.policy_loss += s.policy_loss;
      u.value_loss += s.value_loss;
      u.entropy += s.entropy;
      u.approx_kl += s.approx_kl;
      u.old_approx_kl += s.old_approx_kl;
      u.clipfrac += s.clipfrac;
      u.grad_norm += norm;
      ++u.updates;
      epoch_kl = s.approx_kl;
    }
    // CleanRL: the last minibatch's approx_kl decides.
    if (cfg_.target_kl && epoch_kl > *cfg_.target_kl) break;
  }
  if (const auto i = first_nonfinite(std::span<const float>(params)))
    numerical("parameter " + std::to_string(*i), params[*i]);
  u.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return u;
}

// ------------------------------------------------------------------------------------------------
// The iteration.
// ------------------------------------------------------------------------------------------------

std::vector<std::string> PpoAgent::metric_names() const {
  return {"train_return",  "train_length", "train_episodes", "policy_loss", "value_loss",
          "entropy",       "approx_kl",    "old_approx_kl",  "clipfrac",    "explained_variance",
          "learning_rate", "grad_norm",    "action_std",     "updates",     "updates_per_s"};
}

void PpoAgent::collect_rollout() {
  collected_ = collect();
  compute_advantages();
}

void PpoAgent::update_from_rollout() {
  updated_ = update();
  ++iterations_;
}

// 1 - Var(R - V) / Var(R) over the rollout (np.var: population variance); NaN when Var(R) = 0.
double PpoAgent::explained_variance() const {
  double mr = 0, md = 0;
  for (std::size_t i = 0; i < B_; ++i) {
    mr += ro_.returns[i];
    md += static_cast<double>(ro_.returns[i]) - ro_.values[i];
  }
  mr /= static_cast<double>(B_);
  md /= static_cast<double>(B_);
  double vr = 0, vd = 0;
  for (std::size_t i = 0; i < B_; ++i) {
    const double r = ro_.returns[i] - mr;
    const double d = static_cast<double>(ro_.returns[i]) - ro_.values[i] - md;
    vr += r * r;
    vd += d * d;
  }
  return vr == 0 ? kNaN : 1.0 - vd / vr;
}

void PpoAgent::iterate(std::vector<double>& m) {
  std::fill(m.begin(), m.end(), kNaN);
  collect_rollout();
  const double explained = explained_variance();
  const double lr = learning_rate_at(iterations_);
  update_from_rollout();
  const Collected& c = collected_;
  const UpdateStats& u = updated_;

  double std_mean = 0;
  for (const float ls : model_.log_std()) std_mean += std::exp(static_cast<double>(ls));
  std_mean /= static_cast<double>(A_);

  const double n = static_cast<double>(std::max<std::uint64_t>(u.updates, 1));
  if (c.episodes > 0) {
    last_train_return_ = c.return_sum / static_cast<double>(c.episodes);
    m[0] = last_train_return_;
    m[1] = c.length_sum / static_cast<double>(c.episodes);
  }
  m[2] = static_cast<double>(c.episodes);
  m[3] = u.policy_loss / n;
  m[4] = u.value_loss / n;
  m[5] = u.entropy / n;
  m[6] = u.approx_kl / n;
  m[7] = u.old_approx_kl / n;
  m[8] = u.clipfrac / n;
  m[9] = explained;
  m[10] = lr;
  m[11] = u.grad_norm / n;
  m[12] = std_mean;
  m[13] = static_cast<double>(u.updates);
  m[14] = u.seconds > 0 ? static_cast<double>(u.updates) / u.seconds : kNaN;
  last_approx_kl_ = m[6];
}

std::string PpoAgent::progress_text() const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "train return %.1f | kl %.4f | lr %.2e", last_train_return_,
                last_approx_kl_, learning_rate_at(iterations_));
  return buf;
}

// ------------------------------------------------------------------------------------------------
// Checkpoints.
// ------------------------------------------------------------------------------------------------

void PpoAgent::save(train::Checkpoint& c) const {
  const std::array<std::uint64_t, 5> dims{O_, A_, E_, T_, model_.params().size()};
  c.put_array<std::uint64_t>("ppo/dims", dims);
  const std::array<std::uint64_t, 3> counters{env_steps_, iterations_, episodes_};
  c.put_array<std::uint64_t>("ppo/counters", counters);
  const std::array<double, 2> last{last_train_return_, last_approx_kl_};
  c.put_array<double>("ppo/last", last);
  c.put_array<float>("ppo/params", model_.params());
  put_optimizer(c, "ppo/optimizer", *opt_);
  obs_norm_.stats().save(c, "ppo/obs_rms");
  reward_scaler_.save(c, "ppo/reward_rms");
  put_rng(c, "ppo/rng/action", rng_action_);
  put_rng(c, "ppo/rng/minibatch", rng_shuffle_);
  c.put_array<float>("ppo/next_obs", {next_obs_.data(), O_ * E_});
  for (std::size_t e = 0; e < E_; ++e) {
    const EnvSlot& s = envs_[e];
    const std::string p = env_prefix(e);
    c.put_value<Rng::State>(p + "/episode_start", s.episode_start);
    c.put_value<Rng::State>(p + "/reset_rng", s.env->reset_rng().state());
    c.put_array<double>(p + "/actions", s.episode_actions);
    c.put_array<double>(p + "/raw_obs", s.raw_obs);
    c.put_value<double>(p + "/episode_return", s.episode_return);
    c.put_value<std::int64_t>(p + "/episode_length", s.episode_length);
  }
}

void PpoAgent::load(const train::Checkpoint& c) {
  std::array<std::uint64_t, 5> dims{};
  c.get_array<std::uint64_t>("ppo/dims", dims);
  if (dims != std::array<std::uint64_t, 5>{O_, A_, E_, T_, model_.params().size()})
    throw train::CheckpointError("the checkpoint's PPO agent has other dimensions (observation " +
                                 std::to_string(dims[0]) + ", action " + std::to_string(dims[1]) +
                                 ", envs " + std::to_string(dims[2]) + ", steps " +
                                 std::to_string(dims[3]) + ", parameters " +
                                 std::to_string(dims[4]) + ") than this run's configuration");
  std::array<std::uint64_t, 3> counters{};
  c.get_array<std::uint64_t>("ppo/counters", counters);
  std::array<double, 2> last{};
  c.get_array<double>("ppo/last", last);
  c.get_array<float>("ppo/params", model_.params());
  get_optimizer(c, "ppo/optimizer", *opt_);
  obs_norm_.stats().load(c, "ppo/obs_rms");
  reward_scaler_.load(c, "ppo/reward_rms");
  get_rng(c, "ppo/rng/action", rng_action_);
  get_rng(c, "ppo/rng/minibatch", rng_shuffle_);

  // Environments: replay the current episode from its reset.
  std::vector<double> saved_obs(O_);
  for (std::size_t e = 0; e < E_; ++e) {
    EnvSlot& s = envs_[e];
    const std::string p = env_prefix(e);
    const auto bytes = c.get(p + "/actions");
    if (bytes.size() % (sizeof(double) * std::max<std::size_t>(A_, 1)) != 0)
      throw train::CheckpointError("checkpoint section '" + p + "/actions' has " +
                                   std::to_string(bytes.size()) +
                                   " bytes, not a whole number of actions");
    s.episode_actions.resize(bytes.size() / sizeof(double));
    std::memcpy(s.episode_actions.data(), bytes.data(), bytes.size());
    c.get_array<double>(p + "/raw_obs", saved_obs);
    s.episode_start = c.get_value<Rng::State>(p + "/episode_start");
    s.env->reset_rng().set_state(s.episode_start);
    s.env->reset(s.raw_obs);
    for (std::size_t k = 0; k < s.episode_actions.size(); k += A_) {
      const env::StepResult r =
          s.env->step(std::span<const double>(s.episode_actions.data() + k, A_), s.raw_obs);
      if (!r.physics_ok || r.terminated || r.truncated)
        throw train::CheckpointError("replaying environment " + std::to_string(e) +
                                     " from the checkpoint ended its episode early");
    }
    if (std::memcmp(saved_obs.data(), s.raw_obs.data(), O_ * sizeof(double)) != 0 ||
        !all_finite(s.raw_obs))
      throw train::CheckpointError(
          "replaying environment " + std::to_string(e) +
          " from the checkpoint did not reproduce its observation (another task, model or engine "
          "than the one that wrote the checkpoint?)");
    s.env->reset_rng().set_state(c.get_value<Rng::State>(p + "/reset_rng"));
    s.episode_return = c.get_value<double>(p + "/episode_return");
    s.episode_length = c.get_value<std::int64_t>(p + "/episode_length");
  }
  c.get_array<float>("ppo/next_obs", {next_obs_.data(), O_ * E_});
  env_steps_ = counters[0];
  iterations_ = counters[1];
  episodes_ = counters[2];
  last_train_return_ = last[0];
  last_approx_kl_ = last[1];
}

}  // namespace onsac::agents
