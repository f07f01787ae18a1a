#include <onsac/nn/policy.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
namespace t = onsac::nn::test;

namespace {

nn::PolicySpec small_spec(bool state_dependent, bool ln) {
  nn::PolicySpec s;
  s.obs_dim = 5;
  s.action_dim = 2;
  s.hidden = {8, 7};
  s.layer_norm = ln;
  s.state_dependent_std = state_dependent;
  s.initial_log_std = -0.3;
  s.output_gain = 0.5;  // larger than ON-SAC's 0.01 so that the test exercises tanh's curvature
  return s;
}

// L = sum(Ca .* a) + sum(cl .* log pi(a)), a = tanh(mu + sigma eps) with eps fixed: the pathwise
// gradient w.r.t. every network parameter (and the log-std vector) and w.r.t. the observations.
TEST(TanhGaussianPolicy, PathwiseGradientMatchesFiniteDifferences) {
  for (bool sd : {true, false}) {
    for (bool ln : {false, true}) {
      onsac::Rng rng(1);
      const auto spec = small_spec(sd, ln);
      const Index S = 4, R = 3, N = S * R;
      nn::TanhGaussianPolicy<double> pi(spec);
      pi.init(rng);
      t::randomize(pi.params(), rng, 0.4);
      Matrix<double> obs = t::random_matrix<double>(5, S, rng);
      const Matrix<double> eps = t::random_matrix<double>(2, N, rng),
                           Ca = t::random_matrix<double>(2, N, rng),
                           cl = t::random_matrix<double>(1, N, rng);
      auto loss = [&] {
        pi.sample(obs, eps, R);
        return t::probe(Ca, pi.actions()) + t::probe(cl, pi.log_prob());
      };
      loss();
      Matrix<double> dobs(5, S);
      pi.backward(Ca, cl, nn::GradMode::overwrite, dobs);
      const std::vector<double> g(pi.grads().begin(), pi.grads().end());
      const auto fd = t::numeric_gradient(pi.params(), loss, 1e-6);
      EXPECT_LT(t::relative_error(g, fd), 1e-6) << "state_dependent=" << sd << " ln=" << ln;
      EXPECT_GT(t::max_abs(fd), 1e-3);
      EXPECT_LT(
          t::relative_error(dobs.reshaped(), t::numeric_gradient(t::span_of(obs), loss, 1e-6)),
          1e-6);
      if (!sd) {
        EXPECT_EQ(pi.log_std().size(), 2u);
        EXPECT_GT(std::abs(pi.log_std_grad()[0]), 0.0);
      }
      // The action alone (the pathwise gradient of a sampled action, d a / d theta).
      auto action_only = [&] {
        pi.sample(obs, eps, R);
        return t::probe(Ca, pi.actions());
      };
      action_only();
      pi.backward(Ca, Matrix<double>(), nn::GradMode::overwrite);
      const std::vector<double> ga(pi.grads().begin(), pi.grads().end());
      EXPECT_LT(t::relative_error(ga, t::numeric_gradient(pi.params(), action_only, 1e-6)), 1e-6);
    }
  }
}

TEST(TanhGaussianPolicy, FloatGradientAgreesWithDouble) {
  onsac::Rng rng(2);
  nn::PolicySpec spec;
  spec.obs_dim = 11;
  spec.action_dim = 3;
  spec.hidden = {64, 64};
  spec.layer_norm = true;
  spec.output_gain = 0.3;
  const Index S = 20, R = 4, N = S * R;
  nn::TanhGaussianPolicy<double> pd(spec);
  nn::TanhGaussianPolicy<float> pf(spec);
  pf.init(rng);
  for (std::size_t i = 0; i < pf.params().size(); ++i) pd.params()[i] = pf.params()[i];
  const Matrix<float> obs = t::random_matrix<float>(11, S, rng),
                      eps = t::random_matrix<float>(3, N, rng),
                      Ca = t::random_matrix<float>(3, N, rng),
                      cl = t::random_matrix<float>(1, N, rng);
  pf.sample(obs, eps, R);
  pd.sample(obs.cast<double>(), eps.cast<double>(), R);
  EXPECT_LT((pf.actions().cast<double>() - pd.actions()).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((pf.log_prob().cast<double>() - pd.log_prob()).cwiseAbs().maxCoeff(), 1e-4);
  pf.backward(Ca, cl);
  pd.backward(Ca.cast<double>(), cl.cast<double>());
  EXPECT_LT(t::relative_error(pf.grads(), pd.grads()), 1e-4);
}

TEST(TanhGaussianPolicy, InitLayoutAndMeanAction) {
  nn::PolicySpec spec;
  spec.obs_dim = 11;
  spec.action_dim = 3;
  spec.hidden = {256, 256};
  spec.layer_norm = true;
  spec.state_dependent_std = false;
  spec.initial_log_std = -0.5;
  nn::TanhGaussianPolicy<float> pi(spec);
  EXPECT_EQ(pi.num_params(), nn::Mlp<float>::num_params(spec.mlp()) + 3);
  EXPECT_EQ(spec.mlp().output_dim, 3);
  onsac::Rng rng(3);
  pi.init(rng);
  for (float v : pi.log_std()) EXPECT_EQ(v, -0.5f);
  EXPECT_EQ(pi.log_std().data(), pi.params().data() + nn::Mlp<float>::num_params(spec.mlp()));
  onsac::Rng r2(4);
  const Matrix<float> obs = t::random_matrix<float>(11, 9, r2);
  const Matrix<float> mean = pi.mean_action(obs);
  const Matrix<float> mu = pi.network().forward(obs);
  EXPECT_LT((mean - mu.array().tanh().matrix()).cwiseAbs().maxCoeff(), 1e-7f);
  // Output gain 0.01: the initial means are small (|mu| <= 0.01 * |h| <= 0.01 * sqrt(256)).
  EXPECT_LT(mu.cwiseAbs().maxCoeff(), 0.16f);
}

// head_input() on any subset of the states (in any order, with repeats) and sample_from_head() on
// the gathered columns give the bits of sample() on all the states: each output column depends
// on its own state only (the agent memoizes the heads on s' this way).
TEST(TanhGaussianPolicy, SampleFromGatheredHeadsHasTheBitsOfSample) {
  for (const bool ln : {false, true}) {
    for (const bool state_dependent : {true, false}) {
      onsac::Rng rng(5);
      nn::PolicySpec spec;
      spec.obs_dim = 11;
      spec.action_dim = 3;
      spec.hidden = {40, 37};  // not multiples of the vector width: masked tails in every column
      spec.layer_norm = ln;
      spec.state_dependent_std = state_dependent;
      spec.output_gain = 0.5;
      nn::TanhGaussianPolicy<float> pi(spec), other(spec);
      pi.init(rng);
      other.set_params(pi.params());
      const Index S = 70;
      const Matrix<float> obs = t::random_matrix<float>(11, S, rng),
                          eps = t::random_matrix<float>(3, S, rng);
      other.sample(obs, eps, 1);
      const Matrix<float> a_ref = other.actions(), lp_ref = other.log_prob();
      // The heads in three forwards of different widths (1, 33 and 36 columns), the states
      // visited backwards, then gathered into one matrix in the original order.
      const Index rows = pi.head().head_rows();
      Matrix<float> heads(rows, S);
      const Index widths[] = {1, 33, 36};
      Index done = 0;
      for (const Index w : widths) {
        Matrix<float> part(11, w);
        for (Index c = 0; c < w; ++c) part.col(c) = obs.col(S - 1 - (done + c));
        const Matrix<float> h = pi.head_input(part);
        for (Index c = 0; c < w; ++c) heads.col(S - 1 - (done + c)) = h.col(c);
        done += w;
      }
      ASSERT_EQ(done, S);
      pi.sample_from_head(heads, eps, 1);
      for (Index j = 0; j < S; ++j) {
        for (Index i = 0; i < 3; ++i)
          ASSERT_EQ(pi.actions()(i, j), a_ref(i, j)) << "ln " << ln << " column " << j;
        ASSERT_EQ(pi.log_prob()(0, j), lp_ref(0, j)) << "ln " << ln << " column " << j;
      }
    }
  }
}

}  // namespace
