#include <onsac/nn/gaussian.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
namespace t = onsac::nn::test;

namespace {

const double kHalfLog2Pi = 0.5 * std::log(2 * std::numbers::pi);

// Head (2A x S): mu rows then raw log-std rows in [lo, hi].
Matrix<double> make_head(Index A, Index S, onsac::Rng& rng, double lo = -1.5, double hi = 1.0) {
  Matrix<double> h(2 * A, S);
  for (Index s = 0; s < S; ++s)
    for (Index d = 0; d < A; ++d) {
      h(d, s) = rng.normal();
      h(A + d, s) = rng.uniform(lo, hi);
    }
  return h;
}

TEST(TanhGaussian, LogProbMatchesTheChangeOfVariablesFormula) {
  onsac::Rng rng(1);
  const Index A = 3, S = 20;
  nn::TanhGaussian<double> g(A);
  const Matrix<double> head = make_head(A, S, rng), eps = t::random_matrix<double>(A, S, rng);
  Matrix<double> a(A, S), lp(1, S);
  g.sample(head, eps, 1, a, lp);
  for (Index s = 0; s < S; ++s) {
    double ref = 0;
    for (Index d = 0; d < A; ++d) {
      const double mu = head(d, s), sigma = std::exp(head(A + d, s));
      const double u = mu + sigma * eps(d, s);
      const double z = (u - mu) / sigma;
      ref +=
          -0.5 * z * z - std::log(sigma) - kHalfLog2Pi - std::log(1 - std::tanh(u) * std::tanh(u));
      EXPECT_NEAR(a(d, s), std::tanh(u), 1e-15);
    }
    EXPECT_NEAR(lp(0, s), ref, 1e-9 * (1 + std::abs(ref)));
  }
}

TEST(TanhGaussian, CorrectionIsStableForLargePreActivations) {
  nn::TanhGaussian<double> g(1);
  for (double mu : {-40.0, -20.0, 20.0, 40.0}) {
    Matrix<double> head(2, 1), eps(1, 1), a(1, 1), lp(1, 1);
    head << mu, -3.0;
    eps << 0.5;
    g.sample(head, eps, 1, a, lp);
    const double u = mu + std::exp(-3.0) * 0.5;
    // log(1 - tanh(u)^2) = log sech(u)^2 = 2 (log 2 - |u| - log(1 + e^{-2|u|}))
    const double log_sech2 =
        2 * (std::log(2.0) - std::abs(u) - std::log1p(std::exp(-2 * std::abs(u))));
    const double expected = -0.125 + 3.0 - kHalfLog2Pi - log_sech2;
    ASSERT_TRUE(std::isfinite(lp(0, 0)));
    EXPECT_NEAR(lp(0, 0), expected, 1e-9 * std::abs(expected));
    EXPECT_EQ(std::abs(a(0, 0)), 1.0);
  }
  // float as well
  nn::TanhGaussian<float> gf(1);
  Matrix<float> head(2, 1), eps(1, 1), a(1, 1), lp(1, 1);
  head << 30.f, 0.f;
  eps << 1.f;
  gf.sample(head, eps, 1, a, lp);
  const double expected = -0.5 - kHalfLog2Pi - 2 * (std::log(2.0) - 31.0);
  EXPECT_NEAR(lp(0, 0), expected, 1e-5 * expected);
}

// The density of a = tanh(u) integrates to one over (-1, 1): integral of p(tanh u) (1 - tanh^2 u)
// du.
TEST(TanhGaussian, DensityIntegratesToOne) {
  nn::TanhGaussian<double> g(1);
  for (auto [mu, ls] :
       {std::pair{0.3, std::log(0.8)}, std::pair{-1.2, 0.5}, std::pair{0.0, -2.0}}) {
    const double sigma = std::exp(ls), du = 1e-3;
    const Index n = static_cast<Index>(24.0 / du);
    Matrix<double> head(2, 1), eps(1, n), a(1, n), lp(1, n);
    head << mu, ls;
    for (Index i = 0; i < n; ++i) eps(0, i) = (mu - 12.0 + i * du - mu) / sigma;
    g.sample(head, eps, n, a, lp);
    double integral = 0;
    for (Index i = 0; i < n; ++i) integral += std::exp(lp(0, i)) * (1 - a(0, i) * a(0, i)) * du;
    EXPECT_NEAR(integral, 1.0, 1e-6) << mu << " " << ls;
  }
}

// L = sum(Ca .* a) + sum(cl .* logp) with eps fixed: the pathwise gradient w.r.t. the head, with
// some raw log-stds outside [-10, 2] (clipped: zero gradient, and L is flat there).
TEST(TanhGaussian, PathwiseGradientMatchesFiniteDifferencesIncludingClippedEntries) {
  onsac::Rng rng(2);
  const Index A = 4, S = 5, R = 3, N = S * R;
  nn::TanhGaussian<double> g(A);
  Matrix<double> head = make_head(A, S, rng);
  head(A + 0, 0) = 3.0;    // above log_std_max = 2
  head(A + 1, 2) = -12.0;  // below log_std_min = -10
  head(A + 2, 4) = 2.5;
  const Matrix<double> eps = t::random_matrix<double>(A, N, rng),
                       Ca = t::random_matrix<double>(A, N, rng),
                       cl = t::random_matrix<double>(1, N, rng);
  Matrix<double> a(A, N), lp(1, N);
  auto loss = [&] {
    g.sample(head, eps, R, a, lp);
    return t::probe(Ca, a) + t::probe(cl, lp);
  };
  loss();
  Matrix<double> dh(2 * A, S);
  g.backward(Ca, cl, dh);
  const auto fd = t::numeric_gradient(t::span_of(head), loss, 1e-6);
  EXPECT_LT(t::relative_error(dh.reshaped(), fd), 1e-7);
  EXPECT_EQ(dh(A + 0, 0), 0.0);
  EXPECT_EQ(dh(A + 1, 2), 0.0);
  EXPECT_EQ(dh(A + 2, 4), 0.0);
  EXPECT_NE(dh(A + 3, 0), 0.0);
  // Clipping takes effect in the value: log-std 3 acts as 2.
  Matrix<double> h2 = head;
  h2(A + 0, 0) = 2.0;
  Matrix<double> a2(A, N), lp2(1, N);
  g.sample(h2, eps, R, a2, lp2);
  g.sample(head, eps, R, a, lp);
  EXPECT_EQ(a, a2);
  EXPECT_EQ(lp, lp2);
  // Only one of the two inputs.
  Matrix<double> dh_a(2 * A, S), dh_l(2 * A, S);
  g.backward(Ca, Matrix<double>(), dh_a);
  g.backward(Matrix<double>(), cl, dh_l);
  EXPECT_LT((dh_a + dh_l - dh).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TanhGaussian, RepeatsEqualExplicitlyRepeatedStates) {
  onsac::Rng rng(3);
  const Index A = 2, S = 4, R = 5, N = S * R;
  nn::TanhGaussian<double> g(A);
  const Matrix<double> head = make_head(A, S, rng), eps = t::random_matrix<double>(A, N, rng),
                       Ca = t::random_matrix<double>(A, N, rng),
                       cl = t::random_matrix<double>(1, N, rng);
  Matrix<double> rep(2 * A, N);
  for (Index j = 0; j < N; ++j) rep.col(j) = head.col(j / R);
  Matrix<double> a1(A, N), l1(1, N), a2(A, N), l2(1, N), d1(2 * A, S), d2(2 * A, N);
  g.sample(head, eps, R, a1, l1);
  g.backward(Ca, cl, d1);
  g.sample(rep, eps, 1, a2, l2);
  g.backward(Ca, cl, d2);
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(l1, l2);
  for (Index s = 0; s < S; ++s)
    EXPECT_LT((d1.col(s) - d2.middleCols(s * R, R).rowwise().sum()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TanhGaussian, StateIndependentLogStdGradient) {
  onsac::Rng rng(4);
  const Index A = 3, S = 6, R = 2, N = S * R;
  nn::TanhGaussian<double> g(A, /*state_dependent_std=*/false);
  EXPECT_EQ(g.head_rows(), A);
  Matrix<double> mu = t::random_matrix<double>(A, S, rng), ls(A, 1);
  ls << -0.5, 0.3, 2.7;  // the last one clipped
  const Matrix<double> eps = t::random_matrix<double>(A, N, rng),
                       Ca = t::random_matrix<double>(A, N, rng),
                       cl = t::random_matrix<double>(1, N, rng);
  Matrix<double> a(A, N), lp(1, N);
  auto loss = [&] {
    g.sample(mu, eps, R, a, lp, ls.data());
    return t::probe(Ca, a) + t::probe(cl, lp);
  };
  loss();
  Matrix<double> dmu(A, S), dls(A, 1);
  g.backward(Ca, cl, dmu, dls.data());
  EXPECT_LT(t::relative_error(dmu.reshaped(), t::numeric_gradient(t::span_of(mu), loss, 1e-6)),
            1e-7);
  EXPECT_LT(t::relative_error(dls.reshaped(), t::numeric_gradient(t::span_of(ls), loss, 1e-6)),
            1e-7);
  EXPECT_EQ(dls(2, 0), 0.0);
  Matrix<double> acc = dls;
  g.backward(Ca, cl, dmu, acc.data(), nn::GradMode::accumulate);
  EXPECT_LT((acc - 2 * dls).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TanhGaussian, MeanActionAndFloatAgreement) {
  onsac::Rng rng(5);
  const Index A = 17, S = 33;
  const Matrix<double> head = make_head(A, S, rng), eps = t::random_matrix<double>(A, S, rng),
                       Ca = t::random_matrix<double>(A, S, rng),
                       cl = t::random_matrix<double>(1, S, rng);
  nn::TanhGaussian<double> g(A);
  Matrix<double> mean(A, S);
  g.mean_action(head, mean);
  EXPECT_LT((mean - head.topRows(A).array().tanh().matrix()).cwiseAbs().maxCoeff(), 1e-15);
  Matrix<double> a(A, S), lp(1, S), dh(2 * A, S);
  g.sample(head, eps, 1, a, lp);
  g.backward(Ca, cl, dh);
  nn::TanhGaussian<float> gf(A);
  Matrix<float> af(A, S), lpf(1, S), dhf(2 * A, S);
  gf.sample(head.cast<float>(), eps.cast<float>(), 1, af, lpf);
  gf.backward(Ca.cast<float>(), cl.cast<float>(), dhf);
  EXPECT_LT((af.cast<double>() - a).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((lpf.cast<double>() - lp).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(t::relative_error(dhf.reshaped(), dh.reshaped()), 1e-5);
}

TEST(DiagonalGaussian, LogProbEntropyAndGradients) {
  onsac::Rng rng(6);
  const Index A = 3, N = 8;
  nn::DiagonalGaussian<double> g(A);
  Matrix<double> mu = t::random_matrix<double>(A, N, rng), ls(A, 1);
  ls << -0.7, 0.0, 0.4;
  const Matrix<double> act = t::random_matrix<double>(A, N, rng),
                       c = t::random_matrix<double>(1, N, rng);
  Matrix<double> lp(1, N);
  g.log_prob(mu, ls.data(), act, lp);
  for (Index j = 0; j < N; ++j) {
    double ref = 0;
    for (Index d = 0; d < A; ++d) {
      const double s = std::exp(ls(d, 0));
      ref += -0.5 * std::pow((act(d, j) - mu(d, j)) / s, 2) - std::log(s) - kHalfLog2Pi;
    }
    EXPECT_NEAR(lp(0, j), ref, 1e-12);
  }
  auto loss = [&] {
    g.log_prob(mu, ls.data(), act, lp);
    return t::probe(c, lp);
  };
  loss();
  Matrix<double> dmu(A, N), dls(A, 1);
  g.backward(c, dmu, dls.data());
  EXPECT_LT(t::relative_error(dmu.reshaped(), t::numeric_gradient(t::span_of(mu), loss, 1e-6)),
            1e-7);
  EXPECT_LT(t::relative_error(dls.reshaped(), t::numeric_gradient(t::span_of(ls), loss, 1e-6)),
            1e-7);
  // Entropy: the closed form against a Monte-Carlo estimate -E[log p] from samples.
  const Index M = 200000;
  Matrix<double> mu0 = Matrix<double>::Zero(A, M), eps = t::random_matrix<double>(A, M, rng),
                 smp(A, M), lps(1, M);
  g.sample(mu0, ls.data(), eps, smp);
  g.log_prob(mu0, ls.data(), smp, lps);
  const double h = g.entropy(ls.data());
  EXPECT_NEAR(h, ls.sum() + A * 0.5 * (1 + std::log(2 * std::numbers::pi)), 1e-12);
  const double mc = -lps.mean();
  const double sd = std::sqrt((lps.array() + mc).square().mean() / M);
  EXPECT_NEAR(mc, h, 4 * sd);
  EXPECT_LT((smp.col(0) - (ls.array().exp() * eps.col(0).array()).matrix()).cwiseAbs().maxCoeff(),
            1e-15);
}

}  // namespace
