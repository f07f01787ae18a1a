// The actor-critic: parameter layout, initialisation, and the gradient of the whole PPO minibatch
// loss (surrogate, entropy bonus, clipped value loss) against central finite differences of an
// independent double-precision evaluation written here from the documented layout.
#include <onsac/agents/ppo/model.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace onsac::agents::ppo {
namespace {

using nn::Index;

// An MLP from flat parameters: per layer W (out x in, column-major) then b; tanh hidden layers.
std::vector<double> mlp_forward(const double* p, const std::vector<Index>& sizes,
                                const std::vector<double>& x) {
  std::vector<double> h = x;
  std::size_t off = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    const auto in = static_cast<std::size_t>(sizes[l]),
               out = static_cast<std::size_t>(sizes[l + 1]);
    std::vector<double> z(out, 0.0);
    for (std::size_t i = 0; i < out; ++i) {
      for (std::size_t c = 0; c < in; ++c) z[i] += p[off + i + c * out] * h[c];
    }
    off += in * out;
    for (std::size_t i = 0; i < out; ++i) z[i] += p[off + i];
    off += out;
    if (l + 2 < sizes.size())
      for (double& v : z) v = std::tanh(v);
    h = z;
  }
  return h;
}

std::size_t mlp_size(const std::vector<Index>& sizes) {
  std::size_t n = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l)
    n += static_cast<std::size_t>(sizes[l] * sizes[l + 1] + sizes[l + 1]);
  return n;
}

struct Batch {
  std::size_t m;
  std::vector<std::vector<double>> obs, act;
  std::vector<double> old_logp, adv, ret, old_v;
};

// The PPO loss of CleanRL (min-form surrogate, Normal log-prob and entropy, clipped value loss).
double reference_loss(const std::vector<double>& p, const ActorCriticSpec& s, const Batch& b,
                      const LossConfig& cfg) {
  std::vector<Index> as = {s.obs_dim}, cs = {s.obs_dim};
  for (Index h : s.actor_hidden) as.push_back(h);
  as.push_back(s.action_dim);
  for (Index h : s.critic_hidden) cs.push_back(h);
  cs.push_back(1);
  const std::size_t na = mlp_size(as), A = static_cast<std::size_t>(s.action_dim);
  const double* log_std = p.data() + na;
  const double* critic = p.data() + na + A;
  double pg = 0, vl = 0;
  for (std::size_t j = 0; j < b.m; ++j) {
    const auto mu = mlp_forward(p.data(), as, b.obs[j]);
    double lp = 0;
    for (std::size_t d = 0; d < A; ++d) {
      const double sd = std::exp(log_std[d]);
      const double z = (b.act[j][d] - mu[d]) / sd;
      lp += -0.5 * z * z - log_std[d] - 0.5 * std::log(2 * std::numbers::pi);
    }
    const double r = std::exp(lp - b.old_logp[j]);
    const double c = cfg.clip_coef;
    pg += -std::min(b.adv[j] * r, b.adv[j] * std::clamp(r, 1 - c, 1 + c));
    const double v = mlp_forward(critic, cs, b.obs[j])[0];
    const double u = (v - b.ret[j]) * (v - b.ret[j]);
    const double vc = b.old_v[j] + std::clamp(v - b.old_v[j], -c, c);
    vl += cfg.clip_value_loss ? std::max(u, (vc - b.ret[j]) * (vc - b.ret[j])) : u;
  }
  double ent = 0;
  for (std::size_t d = 0; d < A; ++d)
    ent += 0.5 + 0.5 * std::log(2 * std::numbers::pi) + log_std[d];
  const double m = static_cast<double>(b.m);
  return pg / m - cfg.ent_coef * ent + cfg.vf_coef * 0.5 * vl / m;
}

ActorCriticSpec small_spec() {
  ActorCriticSpec s;
  s.obs_dim = 3;
  s.action_dim = 2;
  s.actor_hidden = {5, 4};
  s.critic_hidden = {6};
  s.initial_log_std = -0.3;
  return s;
}

TEST(ActorCritic, LayoutIsActorThenLogStdThenCritic) {
  const ActorCriticSpec s = small_spec();
  ActorCritic<double> net(s);
  const std::size_t na = mlp_size({3, 5, 4, 2}), nc = mlp_size({3, 6, 1});
  ASSERT_EQ(net.params().size(), na + 2 + nc);
  EXPECT_EQ(static_cast<std::size_t>(ActorCritic<double>::num_params(s)), na + 2 + nc);
  Rng rng(3);
  for (double& v : net.params()) v = rng.normal(0.0, 0.5);
  EXPECT_EQ(net.log_std().data(), net.params().data() + na);
  const std::vector<double> x = {0.3, -1.2, 0.7};
  const Eigen::Map<const nn::Matrix<double>> X(x.data(), 3, 1);
  const auto mu = net.mean(X);
  const auto ref_mu = mlp_forward(net.params().data(), {3, 5, 4, 2}, x);
  EXPECT_NEAR(mu(0, 0), ref_mu[0], 1e-12);
  EXPECT_NEAR(mu(1, 0), ref_mu[1], 1e-12);
  const auto v = net.value(X);
  EXPECT_NEAR(v(0, 0), mlp_forward(net.params().data() + na + 2, {3, 6, 1}, x)[0], 1e-12);
}

TEST(ActorCritic, OrthogonalInitHasCleanRLGainsAndZeroBiases) {
  ActorCriticSpec s = small_spec();
  s.actor_hidden = {8, 8};
  s.critic_hidden = {8, 8};
  ActorCritic<double> net(s);
  Rng a(1), c(2);
  net.init(a, c);
  for (const double v : net.log_std()) EXPECT_EQ(v, -0.3);
  auto check = [](nn::Mlp<double>& mlp, Index l, double gain) {
    const nn::Matrix<double> W = mlp.weight(l);
    // rows <= cols: W W^T = gain^2 I; otherwise W^T W = gain^2 I.
    const nn::Matrix<double> G = W.rows() <= W.cols() ? nn::Matrix<double>(W * W.transpose())
                                                      : nn::Matrix<double>(W.transpose() * W);
    const nn::Matrix<double> I = gain * gain * nn::Matrix<double>::Identity(G.rows(), G.cols());
    EXPECT_LT((G - I).cwiseAbs().maxCoeff(), 1e-10) << "layer " << l << " gain " << gain;
    EXPECT_EQ(mlp.bias(l).cwiseAbs().maxCoeff(), 0.0);
  };
  for (Index l = 0; l < 2; ++l) {
    check(net.actor(), l, std::sqrt(2.0));
    check(net.critic(), l, std::sqrt(2.0));
  }
  check(net.actor(), 2, 0.01);
  check(net.critic(), 2, 1.0);
}

TEST(ActorCritic, PytorchDefaultInitIsUniformInTheFanInBound) {
  ActorCriticSpec s = small_spec();
  s.orthogonal_init = false;
  ActorCritic<double> net(s);
  Rng a(1), c(2);
  net.init(a, c);
  for (auto* mlp : {&net.actor(), &net.critic()}) {
    for (Index l = 0; l < mlp->spec().num_layers(); ++l) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(mlp->spec().layer_in(l)));
      const auto W = mlp->weight(l);
      const auto b = mlp->bias(l);
      EXPECT_LE(W.cwiseAbs().maxCoeff(), bound);
      EXPECT_LE(b.cwiseAbs().maxCoeff(), bound);
      EXPECT_GT(W.cwiseAbs().maxCoeff(), 0.3 * bound);  // spread over the range, not tiny
      EXPECT_GT(b.cwiseAbs().maxCoeff(), 0.0);          // biases are drawn too
    }
  }
}

void fd_check(const LossConfig& cfg, std::uint64_t seed) {
  const ActorCriticSpec s = small_spec();
  ActorCritic<double> net(s);
  Rng rng(seed);
  for (double& v : net.params()) v = rng.normal(0.0, 0.6);
  const std::size_t m = 24, A = 2;
  Batch b;
  b.m = m;
  nn::Matrix<double> X(3, static_cast<Index>(m)), U(2, static_cast<Index>(m));
  for (std::size_t j = 0; j < m; ++j) {
    std::vector<double> o(3), a(2);
    for (auto& x : o) x = rng.normal();
    for (auto& x : a) x = rng.normal();
    for (Index k = 0; k < 3; ++k) X(k, static_cast<Index>(j)) = o[static_cast<std::size_t>(k)];
    for (Index k = 0; k < 2; ++k) U(k, static_cast<Index>(j)) = a[static_cast<std::size_t>(k)];
    b.obs.push_back(o);
    b.act.push_back(a);
  }
  // Old log-probs and values near the current ones, so that some ratios and values are clipped
  // and some are not.
  nn::Matrix<double> lp(1, static_cast<Index>(m));
  net.log_prob(X, U, lp);
  const auto v = net.value(X);
  for (std::size_t j = 0; j < m; ++j) {
    b.old_logp.push_back(lp(0, static_cast<Index>(j)) + rng.uniform(-0.5, 0.5));
    b.adv.push_back(rng.normal());
    b.old_v.push_back(v(0, static_cast<Index>(j)) + rng.uniform(-0.5, 0.5));
    b.ret.push_back(v(0, static_cast<Index>(j)) + rng.normal());
  }
  (void)A;
  const LossStats st = net.loss_and_grad(X, U, b.old_logp, b.adv, b.ret, b.old_v, cfg);
  const std::vector<double> p0(net.params().begin(), net.params().end());
  EXPECT_NEAR(st.loss, reference_loss(p0, s, b, cfg), 1e-12);
  EXPECT_GT(st.clipfrac, 0.0);
  EXPECT_LT(st.clipfrac, 1.0);
  const std::vector<double> g(net.grads().begin(), net.grads().end());
  const double h = 1e-6;
  double worst = 0;
  for (std::size_t k = 0; k < p0.size(); ++k) {
    auto plus = p0, minus = p0;
    plus[k] += h;
    minus[k] -= h;
    const double fd =
        (reference_loss(plus, s, b, cfg) - reference_loss(minus, s, b, cfg)) / (2 * h);
    worst = std::max(worst, std::abs(fd - g[k]));
    EXPECT_NEAR(g[k], fd, 1e-7 * std::max(1.0, std::abs(fd))) << "parameter " << k;
  }
  ::testing::Test::RecordProperty("max_abs_gradient_error", std::to_string(worst));
}

TEST(ActorCritic, LossGradientMatchesFiniteDifferencesClippedValueLoss) {
  fd_check({0.2, true, 0.0, 0.5}, 21);
}
TEST(ActorCritic, LossGradientMatchesFiniteDifferencesWithEntropyBonus) {
  fd_check({0.2, true, 0.01, 0.5}, 22);
}
TEST(ActorCritic, LossGradientMatchesFiniteDifferencesUnclippedValueLoss) {
  fd_check({0.3, false, 0.05, 1.0}, 23);
}

}  // namespace
}  // namespace onsac::agents::ppo
