// ON-SAC, one iteration (spec §2, Algorithm 1 of the paper with the reference's details):
//
//   D <- {}; collect N_e episodes with pi (uniform actions during the warm-up) into D and B
//   if env steps >= update_after:
//     critic phase:  N_u steps;  y_i = r + gamma m (Q_i(s', a') - alpha log pi(a'|s'))
//     actor phase:   one step on  L_pi = sum_j w_j m_j (alpha log pi(a~_j|s_j) - Q(s_j, a~_j)) /
//     sum w temperature:   one step on  L_alpha = alpha (H - H_target)
//
// The sections below follow that order: collect(), critic_update(), actor_update(), iterate().
#include <onsac/agents/common/serialize.hpp>
#include <onsac/agents/onsac/agent.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace onsac::agents {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

nn::MlpSpec critic_spec(const OnsacConfig& c, std::size_t obs, std::size_t act) {
  nn::MlpSpec s;
  s.input_dim = static_cast<nn::Index>(obs + act);
  s.hidden.assign(c.critic_hidden.begin(), c.critic_hidden.end());
  s.output_dim = 1;
  s.layer_norm = c.layer_norm;
  s.layer_norm_eps = c.layer_norm_eps;
  s.hidden_gain = c.hidden_gain;
  s.output_gain = c.critic_output_gain;
  return s;
}

nn::PolicySpec actor_spec(const OnsacConfig& c, std::size_t obs, std::size_t act) {
  nn::PolicySpec s;
  s.obs_dim = static_cast<nn::Index>(obs);
  s.action_dim = static_cast<nn::Index>(act);
  s.hidden.assign(c.actor_hidden.begin(), c.actor_hidden.end());
  s.layer_norm = c.layer_norm;
  s.layer_norm_eps = c.layer_norm_eps;
  s.hidden_gain = c.hidden_gain;
  s.output_gain = c.actor_output_gain;
  s.state_dependent_std = true;
  s.log_std = nn::TanhGaussianConfig{c.log_std_min, c.log_std_max};
  return s;
}

void fill_normal(Rng& rng, nn::MatrixRef<float> m) noexcept {
  float* p = m.data();
  for (nn::Index j = 0; j < m.cols(); ++j)
    for (nn::Index i = 0; i < m.rows(); ++i)
      p[i + j * m.outerStride()] = static_cast<float>(rng.normal());
}

// sum_i x_i^2 in double: 32 running sums (lane j takes the elements i = j mod 32, in order), then
// added in lane order; each float square is exact in double. A fixed order: the same bits on
// every thread.
double sum_of_squares(const float* x, std::size_t n) noexcept {
  constexpr std::size_t L = 32;
  double acc[L] = {};
  std::size_t i = 0;
  for (; i + L <= n; i += L)
    for (std::size_t j = 0; j < L; ++j) {
      const double v = x[i + j];
      acc[j] += v * v;
    }
  for (std::size_t j = 0; i + j < n; ++j) {
    const double v = x[i + j];
    acc[j] += v * v;
  }
  double s = 0;
  for (const double a : acc) s += a;
  return s;
}

double norm(std::span<const float> g) noexcept {
  return static_cast<double>(
      Eigen::Map<const Eigen::VectorXf>(g.data(), static_cast<Eigen::Index>(g.size())).norm());
}

void numerical(const std::string& what, double value) {
  throw train::NumericalError(what + " is " + nonfinite_name(value));
}

}  // namespace

class OnsacAgent::EvalPolicy final : public train::Policy {
 public:
  explicit EvalPolicy(OnsacAgent& a) : a_(a) {}
  void act(const double* obs, double* action, bool deterministic, Rng& rng) override {
    a_.act(obs, action, deterministic, rng);
  }

 private:
  OnsacAgent& a_;
};

std::size_t OnsacAgent::actor_param_count(const OnsacConfig& c, std::size_t obs, std::size_t act) {
  return static_cast<std::size_t>(
      nn::TanhGaussianPolicy<float>::num_params(actor_spec(c, obs, act)));
}

std::size_t OnsacAgent::critic_param_count(const OnsacConfig& c, std::size_t obs, std::size_t act) {
  return static_cast<std::size_t>(nn::Mlp<float>::num_params(critic_spec(c, obs, act))) *
         static_cast<std::size_t>(c.critics);
}

std::vector<std::size_t> OnsacAgent::critic_pieces(const OnsacConfig& c, std::size_t obs,
                                                   std::size_t act) {
  return split_sizes(critic_param_count(c, obs, act), kCriticPieces);
}

OnsacAgent::OnsacAgent(const OnsacConfig& cfg, std::unique_ptr<env::Env> env, Optimizers opt,
                       std::uint64_t seed)
    : cfg_(cfg),
      env_(std::move(env)),
      opt_(std::move(opt)),
      O_(env_->observation_size()),
      A_(env_->action_size()),
      K_(cfg.critics),
      B_(cfg.batch_size),
      G_(cfg.independent_minibatches ? cfg.critics : 1),
      R_(cfg.actor_samples),
      target_mode_(parse_critic_target(cfg.critic_target)),
      mask_mode_(parse_terminal_mask(cfg.terminal_mask)),
      temp_mode_(parse_temperature(cfg.temperature)),
      target_entropy_(cfg.target_entropy ? *cfg.target_entropy : -static_cast<double>(A_)),
      scaler_(env_->action_space().low, env_->action_space().high, cfg.rescale_actions),
      replay_(cfg.replay_size, O_, A_),
      rng_warmup_(Rng::derive(seed, "onsac.warmup")),
      rng_explore_(Rng::derive(seed, "onsac.explore")),
      rng_minibatch_(Rng::derive(seed, "onsac.minibatch")),
      rng_next_(Rng::derive(seed, "onsac.next_action")),
      rng_actor_(Rng::derive(seed, "onsac.actor")),
      last_train_return_(kNaN) {
  if (!opt_.actor || !opt_.critic || !opt_.temperature)
    throw std::invalid_argument("ON-SAC: an optimizer is missing");
  const int threads = cfg.threads == 0 ? nn::ThreadPool::hardware_threads() : cfg.threads;
  if (threads > 1) pool_ = std::make_unique<nn::ThreadPool>(threads);

  actor_ = std::make_unique<nn::TanhGaussianPolicy<float>>(actor_spec(cfg, O_, A_), pool_.get());
  critics_ = std::make_unique<Critics>(critic_spec(cfg, O_, A_), K_, G_ == 1, pool_.get());
  if (opt_.actor->size() != static_cast<std::size_t>(actor_->num_params()) ||
      opt_.critic->size() != critics_->params().size() || opt_.temperature->size() != 1)
    throw std::invalid_argument("ON-SAC: an optimizer was created for the wrong size");
  const std::vector<std::size_t> pieces = critic_pieces(cfg, O_, A_);
  grad_off_.assign(1, 0);
  for (const std::size_t n : pieces) grad_off_.push_back(grad_off_.back() + n);
  grad_sq_.assign(pieces.size(), 0.0);
  {
    const int nw = nn::pool_size(pool_.get());
    const auto n = static_cast<nn::Index>(pieces.size());
    nn::owner_plan(
        n, nw, [&](nn::Index i) { return nn::contiguous_owner(i, n, nw); }, piece_plan_);
  }
  if (auto* p = dynamic_cast<PiecewiseOptimizer*>(opt_.critic.get())) {
    bool same = p->pieces() == pieces.size();
    for (std::size_t i = 0; same && i < pieces.size(); ++i)
      same = p->piece_offset(i) == grad_off_[i] && p->piece_size(i) == pieces[i];
    if (same) critic_opt_pieces_ = p;
  }
  Rng init_actor = Rng::derive(seed, "onsac.init.actor");
  Rng init_critic = Rng::derive(seed, "onsac.init.critic");
  actor_->init(init_actor);
  critics_->init(init_critic);
  if (cfg.target_network) {
    target_ = std::make_unique<Critics>(critic_spec(cfg, O_, A_), K_, G_ == 1, pool_.get());
    target_->copy_params_from(*critics_);
  }
  temp_x_ = agents::temperature_param(temp_mode_, cfg.alpha_init);
  temp_x_ = clip_temperature(temp_mode_, temp_x_, cfg.alpha_min, cfg.alpha_max);
  env_->seed(seed);

  // Work buffers: everything an iteration touches is sized here.
  const auto O = static_cast<nn::Index>(O_), A = static_cast<nn::Index>(A_);
  const std::size_t d_cap = static_cast<std::size_t>(cfg.episodes_per_iteration) *
                            static_cast<std::size_t>(env_->max_episode_steps());
  obs_.resize(O_);
  next_obs_.resize(O_);
  env_action_.resize(A_);
  obs_f_.resize(O_);
  next_obs_f_.resize(O_);
  action_f_.resize(A_);
  one_obs_.resize(O, 1);
  one_eps_.resize(A, 1);

  cs_.slots.assign(static_cast<std::size_t>(G_ * B_), 0);
  cs_.input.setZero(O + A, 2 * B_ * G_);
  cs_.next_log_prob.assign(static_cast<std::size_t>(G_ * B_), 0.0f);
  cs_.target.setZero(K_, B_);
  cs_.loss.assign(static_cast<std::size_t>(K_), 0.0);
  cs_.next_eps.setZero(A, B_ * G_);
  const nn::Index head_rows = actor_->head().head_rows();
  next_head_.setZero(head_rows, static_cast<nn::Index>(replay_.capacity()));
  next_head_epoch_.assign(replay_.capacity(), 0);
  head_batch_.setZero(head_rows, B_);
  miss_obs_.setZero(O, B_ * G_);
  miss_slots_.assign(static_cast<std::size_t>(G_ * B_), 0);
  dY_.setZero(K_, B_);
  reward_.assign(static_cast<std::size_t>(G_ * B_), 0.0f);
  mask_.assign(static_cast<std::size_t>(G_ * B_), 0.0f);
  phase_loss_.assign(static_cast<std::size_t>(K_), 0.0);

  ab_.obs.setZero(O, static_cast<nn::Index>(d_cap));
  ab_.weight.assign(d_cap, 0.0f);
  ab_.mask.assign(d_cap, 0.0f);
  ab_.coef.assign(d_cap, 0.0);
  const auto samples = static_cast<nn::Index>(d_cap) * R_;
  ab_.eps.setZero(A, samples);
  d_action_.setZero(A, samples);
  d_log_prob_.setZero(1, samples);
  actor_chunk_ = std::max<nn::Index>(2 * B_, 512);
  xa_.setZero(O + A, actor_chunk_);
  dxa_.setZero(O + A, actor_chunk_);
  dya_.setZero(K_, actor_chunk_);

  actor_->reserve(std::max<nn::Index>(static_cast<nn::Index>(d_cap), B_), samples);
  critics_->reserve(std::max<nn::Index>(2 * B_, actor_chunk_));
  if (target_) target_->reserve(B_);
  eval_policy_ = std::make_unique<EvalPolicy>(*this);
}

OnsacAgent::~OnsacAgent() = default;

int OnsacAgent::critic_updates_for(std::uint64_t steps) const noexcept {
  if (cfg_.critic_updates_per_step > 0)
    return static_cast<int>(
        std::llround(cfg_.critic_updates_per_step * static_cast<double>(steps)));
  return cfg_.critic_updates;
}

// ------------------------------------------------------------------------------------------------
// Collection: N_e complete episodes. Each step stores (s, a, r, s', m) in B and (s, w = gamma^t,
// m) in D; m = 0 only when the episode terminated (a time-limit truncation keeps m = 1, so TD
// bootstraps through it). Actions are stored in the policy's [-1, 1] space.
// ------------------------------------------------------------------------------------------------

void OnsacAgent::check_observation(const std::vector<double>& obs) const {
  if (const auto i = first_nonfinite(std::span<const double>(obs)))
    numerical("observation " + std::to_string(*i), obs[*i]);
}

OnsacAgent::Collected OnsacAgent::collect() {
  forget_next_heads();  // the replay slots are overwritten
  Collected c;
  ab_.size = 0;
  double return_sum = 0;
  for (int e = 0; e < cfg_.episodes_per_iteration; ++e) {
    env_->reset(obs_);
    check_observation(obs_);
    double ret = 0;
    std::int64_t t = 0;
    for (;;) {
      for (std::size_t i = 0; i < O_; ++i) obs_f_[i] = static_cast<float>(obs_[i]);
      if (env_steps_ < cfg_.warmup_steps) {
        for (auto& a : action_f_) a = static_cast<float>(rng_warmup_.uniform(-1.0, 1.0));
      } else {
        std::copy(obs_f_.begin(), obs_f_.end(), one_obs_.data());
        fill_normal(rng_explore_, one_eps_);
        actor_->sample(one_obs_, one_eps_, 1);
        const auto a = actor_->actions();
        for (std::size_t i = 0; i < A_; ++i) action_f_[i] = a(static_cast<nn::Index>(i), 0);
      }
      scaler_.to_env(action_f_.data(), env_action_.data());
      const env::StepResult s = env_->step(env_action_, next_obs_);
      if (!s.physics_ok)
        throw train::NumericalError("the simulation became unstable (episode step " +
                                    std::to_string(t) + ")");
      if (!std::isfinite(s.reward)) numerical("reward", s.reward);
      check_observation(next_obs_);
      for (std::size_t i = 0; i < O_; ++i) next_obs_f_[i] = static_cast<float>(next_obs_[i]);
      const float m = s.terminated ? 0.0f : 1.0f;
      replay_.add(obs_f_.data(), action_f_.data(), static_cast<float>(s.reward), next_obs_f_.data(),
                  m);
      const std::size_t n = ab_.size++;
      std::copy(obs_f_.begin(), obs_f_.end(), ab_.obs.col(static_cast<nn::Index>(n)).data());
      ab_.weight[n] = static_cast<float>(state_weight(t, cfg_.gamma, cfg_.discounted_actor));
      ab_.mask[n] = m;
      ret += s.reward;
      ++t;
      ++env_steps_;
      if (s.terminated || s.truncated) break;
      std::swap(obs_, next_obs_);
    }
    return_sum += ret;
    c.steps += static_cast<std::uint64_t>(t);
    ++c.episodes;
    ++episodes_;
  }
  c.return_mean = return_sum / c.episodes;
  c.length_mean = static_cast<double>(c.steps) / c.episodes;
  return c;
}

void OnsacAgent::set_actor_batch(const nn::ConstMatrixRef<float>& obs,
                                 std::span<const float> weight, std::span<const float> mask) {
  const auto n = static_cast<std::size_t>(obs.cols());
  if (obs.rows() != static_cast<nn::Index>(O_) || weight.size() != n || mask.size() != n ||
      n > ab_.weight.size())
    throw std::invalid_argument("set_actor_batch: shapes do not match D");
  ab_.obs.leftCols(obs.cols()) = obs;
  std::copy(weight.begin(), weight.end(), ab_.weight.begin());
  std::copy(mask.begin(), mask.end(), ab_.mask.begin());
  ab_.size = n;
}

// ------------------------------------------------------------------------------------------------
// One critic step, for every critic i at once:
//   minibatch (s, a, r, s', m) ~ B uniformly with replacement (one shared by all critics [ref],
//   or one per critic);  a' ~ pi(.|s') (one sample per transition, shared by the critics [ref]);
//   y_i = r + gamma m (Q_i(s', a') - alpha log pi(a'|s'))   [ref: Q_i itself, no target network]
//   loss_i = mean_j (y_ij - Q_i(s_j, a_j))^2,  dloss_i/dQ_i(s_j, a_j) = 2 (Q_ij - y_ij) / B.
// (s, a) and (s', a') go through the critics in ONE forward of 2B columns; the backward covers the
// first B. Q_i(s', a') is read from the same forward, so y_i bootstraps from critic i itself (with
// target networks the target copies take the (s', a') columns and the critics only (s, a)).
// ------------------------------------------------------------------------------------------------

void OnsacAgent::start_critic_phase() {
  if (cfg_.reset_critic_optimizer) opt_.critic->reset();
  forget_next_heads();
}

// pi's head (mu, raw log-std) on s' for the slots of this minibatch that are not memoized since
// the last forget_next_heads(), in one forward of those columns only.
void OnsacAgent::memoize_next_heads() {
  nn::Index n = 0;
  for (const std::uint32_t slot : cs_.slots) {
    if (next_head_epoch_[slot] == head_epoch_) continue;
    next_head_epoch_[slot] = head_epoch_;  // a slot drawn twice is computed once
    std::copy_n(replay_.next_obs(slot), O_, miss_obs_.col(n).data());
    miss_slots_[static_cast<std::size_t>(n++)] = slot;
  }
  next_head_forwards_ += static_cast<std::uint64_t>(n);
  if (n == 0) return;
  const auto h = actor_->head_input(miss_obs_.leftCols(n));
  for (nn::Index c = 0; c < n; ++c)
    next_head_.col(miss_slots_[static_cast<std::size_t>(c)]) = h.col(c);
}

void OnsacAgent::critic_update() {
  const auto O = static_cast<nn::Index>(O_), A = static_cast<nn::Index>(A_);
  const nn::Index B = B_;
  const double alpha = this->alpha();

  // Minibatch: group g (one per critic, or a single shared one) fills columns [2Bg, 2B(g+1)).
  replay_.sample(rng_minibatch_, cs_.slots);
  fill_normal(rng_next_, cs_.next_eps);
  memoize_next_heads();
  for (int g = 0; g < G_; ++g) {
    auto X = cs_.input.middleCols(2 * B * g, 2 * B);
    for (nn::Index j = 0; j < B; ++j) {
      const std::size_t k = static_cast<std::size_t>(g * B + j);
      const std::uint32_t slot = cs_.slots[k];
      std::copy_n(replay_.obs(slot), O_, X.col(j).data());
      std::copy_n(replay_.action(slot), A_, X.col(j).data() + O);
      std::copy_n(replay_.next_obs(slot), O_, X.col(B + j).data());
      reward_[k] = replay_.reward(slot);
      mask_[k] = replay_.mask(slot);
      head_batch_.col(j) = next_head_.col(slot);
    }
    // a' ~ pi(.|s'), written under s' in the input: the bits of actor_->sample() on the s'
    // columns, from the memoized heads.
    actor_->sample_from_head(head_batch_, cs_.next_eps.middleCols(B * g, B), 1);
    X.block(O, B, A, B) = actor_->actions();
    const auto lp = actor_->log_prob();
    for (nn::Index j = 0; j < B; ++j)
      cs_.next_log_prob[static_cast<std::size_t>(g * B + j)] = lp(0, j);
  }

  // Q_i on [s, a | s', a'] (only the (s, a) half is backpropagated); the bootstrap values are the
  // critics' own Q_i(s', a') or their target copies'. With one shared minibatch and targets that
  // need only critic i's own values (self, or target networks), the critics go one at a time on
  // each thread (forward, targets, dL/dQ, backward: Critics::begin_members), so that one critic's
  // activations stay in that core's cache; each thread takes a contiguous share of the (critic,
  // column chunk) pairs (two threads: 2.5 critics each). The same bits as all critics together.
  // With target networks the critics themselves need only the (s, a) columns.
  const nn::Index cols = target_ ? B : 2 * B;
  const int shares = nn::pool_size(pool_.get());
  const bool one_by_one = G_ == 1 && (target_ || target_mode_ == CriticTarget::self) &&
                          critics_->members_shareable(cols, B, shares);
  const float* q_next = nullptr;
  std::ptrdiff_t ld = 0;
  if (target_) {
    if (G_ == 1) {
      target_->forward(cs_.input.middleCols(B, B));
    } else {
      for (int k = 0; k < K_; ++k)
        target_->forward_member(k, cs_.input.middleCols(2 * B * k + B, B));
    }
    const auto T = target_->output();
    q_next = T.data();
    ld = T.outerStride();
  }
  const auto targets = [&](int first, int last, int j0 = 0, int j1 = -1) {
    td_targets(q_next, ld, K_, B_, reward_.data(), mask_.data(), cs_.next_log_prob.data(),
               G_ == 1 ? 0 : B, alpha, cfg_.gamma, target_mode_, cs_.target.data(), first, last, j0,
               j1);
  };
  // dL_k/dQ_k(s_j, a_j) = 2 (Q_kj - y_kj) / B on columns [j0, j1).
  const float scale = 2.0f / static_cast<float>(B_);
  const auto loss_grad = [&](int k, const nn::ConstMatrixMap<float>& Q, nn::Index j0,
                             nn::Index j1) {
    for (nn::Index j = j0; j < j1; ++j) dY_(k, j) = scale * (Q(k, j) - cs_.target(k, j));
  };
  if (one_by_one) {
    if (target_) targets(0, K_);
    critics_->begin_members(cs_.input.leftCols(cols), B, shares);
    const auto Q = critics_->output();
    if (!target_) {
      q_next = Q.data() + B * Q.outerStride();
      ld = Q.outerStride();
    }
    nn::parallel_for(pool_.get(), shares, [&](nn::Index t, int) {
      const int s = static_cast<int>(t);
      for (const Critics::MemberPart& p : critics_->member_parts(s)) {
        critics_->forward_part(s, p);
        const int j0 = static_cast<int>(p.j0), j1 = static_cast<int>(p.j1);
        if (!target_) targets(static_cast<int>(p.k), static_cast<int>(p.k) + 1, j0, j1);
        loss_grad(static_cast<int>(p.k), Q, j0, j1);
        critics_->backward_part(s, p, dY_);
      }
    });
    critics_->end_members(dY_);
  } else {
    if (G_ == 1) {
      critics_->forward(cs_.input.leftCols(cols), B);
    } else {
      for (int k = 0; k < K_; ++k)
        critics_->forward_member(k, cs_.input.middleCols(2 * B * k, cols), B);
    }
    const auto Q = critics_->output();  // K x cols
    if (!target_) {
      q_next = Q.data() + B * Q.outerStride();
      ld = Q.outerStride();
    }
    targets(0, K_);
    for (int k = 0; k < K_; ++k) loss_grad(k, Q, 0, B);
    critics_->backward(dY_);
  }
  // The losses, critic by critic (after every backward: the same sums either way).
  const auto Q = critics_->output();
  double q_sum = 0;
  for (int k = 0; k < K_; ++k) {
    double l = 0;
    for (nn::Index j = 0; j < B; ++j) {
      const float d = Q(k, j) - cs_.target(k, j);
      l += static_cast<double>(d) * d;
      q_sum += Q(k, j);
    }
    cs_.loss[static_cast<std::size_t>(k)] = l / B_;
    if (!std::isfinite(l)) numerical("critic " + std::to_string(k) + " loss", l);
  }
  cs_.q_mean = q_sum / (static_cast<double>(K_) * B_);

  critic_step();
  if (target_) target_->polyak_update(*critics_, static_cast<float>(cfg_.target_tau));
  ++critic_updates_total_;
}

// The gradient norm from per-piece sums of squares (in piece order: independent of the threads) and
// the optimizer step, both piece by piece on the pool when the optimizer is piecewise (an
// elementwise optimizer: the same bits as one step over the whole vector).
void OnsacAgent::critic_step() {
  float* p = critics_->params().data();
  const float* g = critics_->grads().data();
  nn::parallel_for(pool_.get(), static_cast<nn::Index>(piece_plan_.size()), [&](nn::Index t, int) {
    const nn::Index item = piece_plan_[static_cast<std::size_t>(t)];
    if (item < 0) return;
    const auto i = static_cast<std::size_t>(item);
    grad_sq_[i] = sum_of_squares(g + grad_off_[i], grad_off_[i + 1] - grad_off_[i]);
    if (critic_opt_pieces_) critic_opt_pieces_->step_piece(i, p, g);
  });
  double sq = 0;
  for (const double s : grad_sq_) sq += s;
  cs_.grad_norm = std::sqrt(sq);
  if (!critic_opt_pieces_) opt_.critic->step(critics_->params(), critics_->grads());
}

// ------------------------------------------------------------------------------------------------
// The actor step: ONE gradient step on the whole of D, every state repeated R times [ref]:
//   a~_j = tanh(mu(s_j) + sigma(s_j) eps_j)   (pathwise gradient, eps held fixed)
//   Q(s_j, a~_j) = mean_i Q_i(s_j, a~_j)
//   L_pi = sum_j c_j (alpha log pi(a~_j|s_j) - Q(s_j, a~_j))   (c_j: update_rules.hpp)
//   dL/dlog pi_j = alpha c_j,   dL/da~_j = -c_j (1/K) sum_i dQ_i/da~_j
// The critics see the R|D| samples in chunks (their workspaces stay small); the actor's own
// forward/backward covers D once, the head summing each state's R samples.
// Then the temperature step on the same samples (pre-update actor):
//   H = -sum_j c_j log pi(a~_j|s_j),  L_alpha = alpha (H - H_target).
// ------------------------------------------------------------------------------------------------

void OnsacAgent::actor_update() {
  const auto O = static_cast<nn::Index>(O_), A = static_cast<nn::Index>(A_);
  const auto S = static_cast<nn::Index>(ab_.size);
  const nn::Index N = S * R_;
  const double alpha = this->alpha();
  ab_.alpha_used = alpha;

  actor_coefficients(std::span<const float>(ab_.weight).first(ab_.size),
                     std::span<const float>(ab_.mask).first(ab_.size), mask_mode_, R_,
                     std::span<double>(ab_.coef).first(ab_.size));
  fill_normal(rng_actor_, ab_.eps.leftCols(N));
  actor_->sample(ab_.obs.leftCols(S), ab_.eps.leftCols(N), R_);
  const auto acts = actor_->actions();
  const auto logp = actor_->log_prob();

  double loss = 0, entropy = 0;
  const float inv_k = 1.0f / static_cast<float>(K_);
  for (nn::Index c0 = 0; c0 < N; c0 += actor_chunk_) {
    const nn::Index nc = std::min(actor_chunk_, N - c0);
    for (nn::Index j = 0; j < nc; ++j) {
      const nn::Index s = (c0 + j) / R_;
      xa_.col(j).head(O) = ab_.obs.col(s);
      xa_.col(j).segment(O, A) = acts.col(c0 + j);
    }
    const auto Q = critics_->forward(xa_.leftCols(nc), -1, nn::WorkSplit::columns);  // then dQ/da
    for (nn::Index j = 0; j < nc; ++j) {
      const double c = ab_.coef[static_cast<std::size_t>((c0 + j) / R_)];
      double q = 0;
      for (int k = 0; k < K_; ++k) q += Q(k, j);
      q /= K_;
      const double lp = logp(0, c0 + j);
      loss += c * (alpha * lp - q);
      entropy -= c * lp;
      dya_.col(j).setConstant(static_cast<float>(-c) * inv_k);
      d_log_prob_(0, c0 + j) = static_cast<float>(alpha * c);
    }
    critics_->backward_input(dya_.leftCols(nc), dxa_.leftCols(nc));
    d_action_.middleCols(c0, nc) = dxa_.block(O, 0, A, nc);
  }
  if (!std::isfinite(loss)) numerical("actor loss", loss);
  if (!std::isfinite(entropy)) numerical("entropy", entropy);
  ab_.loss = loss;
  ab_.entropy = entropy;

  actor_->backward(d_action_.leftCols(N), d_log_prob_.leftCols(N), nn::GradMode::overwrite);
  ab_.grad_norm = norm(actor_->grads());
  opt_.actor->step(actor_->params(), actor_->grads());
  forget_next_heads();

  // Temperature.
  ab_.alpha_loss = alpha * (entropy - target_entropy_);
  if (temp_mode_ != Temperature::fixed) {
    const float g = temperature_grad(temp_mode_, temp_x_, entropy, target_entropy_);
    opt_.temperature->step(&temp_x_, &g);
    temp_x_ = clip_temperature(temp_mode_, temp_x_, cfg_.alpha_min, cfg_.alpha_max);
    if (!std::isfinite(temp_x_)) numerical("alpha", temperature_alpha(temp_mode_, temp_x_));
  }
}

// ------------------------------------------------------------------------------------------------
// The iteration.
// ------------------------------------------------------------------------------------------------

std::vector<std::string> OnsacAgent::metric_names() const {
  std::vector<std::string> n = {"train_return", "train_length", "train_episodes"};
  for (int k = 0; k < K_; ++k) n.push_back("critic_loss_" + std::to_string(k));
  for (const char* s : {"critic_grad_norm", "q_mean", "actor_loss", "actor_grad_norm", "entropy",
                        "alpha", "alpha_loss", "critic_updates", "updates_per_s", "replay_size",
                        "time_collect", "time_critic", "time_actor"})
    n.emplace_back(s);
  return n;
}

void OnsacAgent::check_parameters() const {
  if (const auto i = first_nonfinite(std::span<const float>(actor_->params())))
    numerical("actor parameter " + std::to_string(*i), actor_->params()[*i]);
  if (const auto i = first_nonfinite(critics_->params()))
    numerical("critic parameter " + std::to_string(*i), critics_->params()[*i]);
}

void OnsacAgent::iterate(std::vector<double>& m) {
  std::fill(m.begin(), m.end(), kNaN);
  if (cfg_.clear_replay_each_iteration) replay_.clear();

  auto t0 = Clock::now();
  const Collected c = collect();
  const double t_collect = seconds_since(t0);
  last_train_return_ = c.return_mean;

  const bool learn = env_steps_ >= cfg_.update_after;
  int updates = 0;
  double t_critic = 0, t_actor = 0;
  std::fill(phase_loss_.begin(), phase_loss_.end(), 0.0);
  phase_q_ = phase_grad_ = 0;
  if (learn) {
    updates = critic_updates_for(c.steps);
    t0 = Clock::now();
    start_critic_phase();
    for (int u = 0; u < updates; ++u) {
      critic_update();
      for (int k = 0; k < K_; ++k)
        phase_loss_[static_cast<std::size_t>(k)] += cs_.loss[static_cast<std::size_t>(k)];
      phase_q_ += cs_.q_mean;
      phase_grad_ += cs_.grad_norm;
    }
    t_critic = seconds_since(t0);
  }
  const bool actor_step = learn || !cfg_.actor_waits_for_warmup;
  if (actor_step) {
    t0 = Clock::now();
    actor_update();
    t_actor = seconds_since(t0);
  }
  check_parameters();
  ++iterations_;

  std::size_t i = 0;
  m[i++] = c.return_mean;
  m[i++] = c.length_mean;
  m[i++] = c.episodes;
  for (int k = 0; k < K_; ++k, ++i)
    if (updates > 0) m[i] = phase_loss_[static_cast<std::size_t>(k)] / updates;
  if (updates > 0) {
    m[i] = phase_grad_ / updates;
    m[i + 1] = phase_q_ / updates;
  }
  i += 2;
  if (actor_step) {
    m[i] = ab_.loss;
    m[i + 1] = ab_.grad_norm;
    m[i + 2] = ab_.entropy;
  }
  i += 3;
  m[i++] = alpha();
  if (actor_step) m[i] = ab_.alpha_loss;
  ++i;
  m[i++] = updates;
  if (updates > 0 && t_critic > 0) m[i] = updates / t_critic;
  ++i;
  m[i++] = static_cast<double>(replay_.size());
  m[i++] = t_collect;
  m[i++] = t_critic;
  m[i++] = t_actor;
}

std::string OnsacAgent::progress_text() const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "train %.1f | alpha %.1e", last_train_return_, alpha());
  return buf;
}

// ------------------------------------------------------------------------------------------------
// Evaluation policy.
// ------------------------------------------------------------------------------------------------

train::Policy& OnsacAgent::policy() { return *eval_policy_; }

void OnsacAgent::act(const double* obs, double* action, bool deterministic, Rng& rng) {
  for (std::size_t i = 0; i < O_; ++i)
    one_obs_(static_cast<nn::Index>(i), 0) = static_cast<float>(obs[i]);
  if (deterministic) {
    const auto a = actor_->mean_action(one_obs_);
    for (std::size_t i = 0; i < A_; ++i) action_f_[i] = a(static_cast<nn::Index>(i), 0);
  } else {
    fill_normal(rng, one_eps_);
    actor_->sample(one_obs_, one_eps_, 1);
    const auto a = actor_->actions();
    for (std::size_t i = 0; i < A_; ++i) action_f_[i] = a(static_cast<nn::Index>(i), 0);
  }
  scaler_.to_env(action_f_.data(), action);
}

// ------------------------------------------------------------------------------------------------
// Checkpoints.
// ------------------------------------------------------------------------------------------------

namespace {
std::array<std::uint64_t, 8> dims_of(std::size_t O, std::size_t A, int K, std::size_t actor,
                                     std::size_t critic, std::size_t replay, bool target,
                                     int groups) {
  return {O,
          A,
          static_cast<std::uint64_t>(K),
          actor,
          critic,
          replay,
          target ? 1u : 0u,
          static_cast<std::uint64_t>(groups)};
}
}  // namespace

void OnsacAgent::save(train::Checkpoint& c) const {
  c.put_array<std::uint64_t>("onsac/dims",
                             dims_of(O_, A_, K_, actor_->params().size(), critics_->params().size(),
                                     replay_.capacity(), target_ != nullptr, G_));
  const std::array<std::uint64_t, 4> counters{env_steps_, iterations_, episodes_,
                                              critic_updates_total_};
  c.put_array<std::uint64_t>("onsac/counters", counters);
  c.put_value<double>("onsac/last_train_return", last_train_return_);
  c.put_array<float>("onsac/actor", actor_->params());
  c.put_array<float>("onsac/critics", critics_->params());
  if (target_) c.put_array<float>("onsac/target_critics", target_->params());
  c.put_value<float>("onsac/temperature", temp_x_);
  put_optimizer(c, "onsac/optimizer/actor", *opt_.actor);
  put_optimizer(c, "onsac/optimizer/critic", *opt_.critic);
  put_optimizer(c, "onsac/optimizer/temperature", *opt_.temperature);
  replay_.save(c, "onsac/replay");
  put_rng(c, "onsac/rng/warmup", rng_warmup_);
  put_rng(c, "onsac/rng/explore", rng_explore_);
  put_rng(c, "onsac/rng/minibatch", rng_minibatch_);
  put_rng(c, "onsac/rng/next_action", rng_next_);
  put_rng(c, "onsac/rng/actor", rng_actor_);
  put_rng(c, "onsac/rng/env_reset", env_->reset_rng());
}

void OnsacAgent::load(const train::Checkpoint& c) {
  std::array<std::uint64_t, 8> dims{};
  c.get_array<std::uint64_t>("onsac/dims", dims);
  if (dims != dims_of(O_, A_, K_, actor_->params().size(), critics_->params().size(),
                      replay_.capacity(), target_ != nullptr, G_))
    throw train::CheckpointError(
        "the checkpoint's ON-SAC agent has other dimensions (observation " +
        std::to_string(dims[0]) + ", action " + std::to_string(dims[1]) + ", critics " +
        std::to_string(dims[2]) + ") or network sizes than this run's configuration");
  std::array<std::uint64_t, 4> counters{};
  c.get_array<std::uint64_t>("onsac/counters", counters);
  c.get_array<float>("onsac/actor", actor_->params());
  forget_next_heads();
  c.get_array<float>("onsac/critics", critics_->params());
  if (target_) c.get_array<float>("onsac/target_critics", target_->params());
  temp_x_ = c.get_value<float>("onsac/temperature");
  get_optimizer(c, "onsac/optimizer/actor", *opt_.actor);
  get_optimizer(c, "onsac/optimizer/critic", *opt_.critic);
  get_optimizer(c, "onsac/optimizer/temperature", *opt_.temperature);
  replay_.load(c, "onsac/replay");
  get_rng(c, "onsac/rng/warmup", rng_warmup_);
  get_rng(c, "onsac/rng/explore", rng_explore_);
  get_rng(c, "onsac/rng/minibatch", rng_minibatch_);
  get_rng(c, "onsac/rng/next_action", rng_next_);
  get_rng(c, "onsac/rng/actor", rng_actor_);
  get_rng(c, "onsac/rng/env_reset", env_->reset_rng());
  last_train_return_ = c.get_value<double>("onsac/last_train_return");
  env_steps_ = counters[0];
  iterations_ = counters[1];
  episodes_ = counters[2];
  critic_updates_total_ = counters[3];
}

}  // namespace onsac::agents
