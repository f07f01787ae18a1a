#include <onsac/nn/layer_norm.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
using nn::View;
namespace t = onsac::nn::test;

namespace {

template <class T>
View<T> v(Matrix<T>& m) {
  return {m.data(), m.rows(), m.cols(), m.rows()};
}

// Independent per-column computation in long double.
Matrix<double> reference_ln(const Matrix<double>& Z, const Matrix<double>& g,
                            const Matrix<double>& b, double eps) {
  Matrix<double> Y(Z.rows(), Z.cols());
  for (Index j = 0; j < Z.cols(); ++j) {
    long double mean = 0, var = 0;
    for (Index i = 0; i < Z.rows(); ++i) mean += Z(i, j);
    mean /= Z.rows();
    for (Index i = 0; i < Z.rows(); ++i) var += (Z(i, j) - mean) * (Z(i, j) - mean);
    var /= Z.rows();
    for (Index i = 0; i < Z.rows(); ++i)
      Y(i, j) = static_cast<double>(g(i, 0) * (Z(i, j) - mean) / std::sqrt(var + eps) + b(i, 0));
  }
  return Y;
}

struct Case {
  Index n, B;
  double eps;
};

TEST(LayerNorm, ForwardMatchesReferenceAndNormalises) {
  onsac::Rng rng(1);
  for (Case c : {Case{256, 7, 1e-6}, Case{5, 3, 1e-5}, Case{37, 4, 0.5}}) {
    Matrix<double> Z = t::random_matrix<double>(c.n, c.B, rng, 2.0);
    Z.array() += 3.0;  // a non-zero mean
    Matrix<double> g = t::random_matrix<double>(c.n, 1, rng),
                   b = t::random_matrix<double>(c.n, 1, rng);
    Matrix<double> xhat(c.n, c.B), rstd(c.B, 1), Y(c.n, c.B);
    nn::layer_norm_forward<double>(v(Z), g.data(), b.data(), c.eps, v(xhat), rstd.data(), v(Y));
    EXPECT_LT((Y - reference_ln(Z, g, b, c.eps)).cwiseAbs().maxCoeff(), 1e-12);
    if (c.eps < 1e-4) {
      for (Index j = 0; j < c.B; ++j) {
        EXPECT_NEAR(xhat.col(j).mean(), 0.0, 1e-12);
        EXPECT_NEAR(xhat.col(j).squaredNorm() / c.n, 1.0, 1e-4);
      }
    }
    // float
    Matrix<float> Zf = Z.cast<float>(), gf = g.cast<float>(), bf = b.cast<float>(), xf(c.n, c.B),
                  rf(c.B, 1), Yf(c.n, c.B);
    nn::layer_norm_forward<float>(v(Zf), gf.data(), bf.data(), float(c.eps), v(xf), rf.data(),
                                  v(Yf));
    EXPECT_LT((Yf.cast<double>() - reference_ln(Z, g, b, c.eps)).cwiseAbs().maxCoeff(), 2e-5);
  }
}

// L = sum(C .* LayerNorm(Z; g, b)): gradients w.r.t. Z, gain and bias against central differences.
TEST(LayerNorm, BackwardMatchesFiniteDifferences) {
  onsac::Rng rng(2);
  for (Case c : {Case{256, 3, 1e-6}, Case{6, 5, 1e-6}, Case{17, 4, 0.3}}) {
    Matrix<double> Z = t::random_matrix<double>(c.n, c.B, rng, 1.7),
                   C = t::random_matrix<double>(c.n, c.B, rng);
    Matrix<double> g = t::random_matrix<double>(c.n, 1, rng),
                   b = t::random_matrix<double>(c.n, 1, rng);
    Matrix<double> xhat(c.n, c.B), rstd(c.B, 1), Y(c.n, c.B);
    auto loss = [&] {
      nn::layer_norm_forward<double>(v(Z), g.data(), b.data(), c.eps, v(xhat), rstd.data(), v(Y));
      return t::probe(C, Y);
    };
    loss();
    Matrix<double> dZ(c.n, c.B), dg(c.n, 1), db(c.n, 1);
    nn::layer_norm_backward_input<double>(v(C), v(xhat), rstd.data(), g.data(), v(dZ));
    nn::layer_norm_backward_params<double>(v(C), v(xhat), dg.data(), db.data(),
                                           nn::GradMode::overwrite);
    const double h = 1e-6;
    EXPECT_LT(t::relative_error(dZ.reshaped(), t::numeric_gradient(t::span_of(Z), loss, h)), 1e-6)
        << c.n;
    EXPECT_LT(t::relative_error(dg.reshaped(), t::numeric_gradient(t::span_of(g), loss, h)), 1e-7);
    EXPECT_LT(t::relative_error(db.reshaped(), t::numeric_gradient(t::span_of(b), loss, h)), 1e-7);
    // A column's input gradient is orthogonal to 1, and to xhat up to eps, when gain = 1 (the
    // normalisation's shift and scale invariances): properties, independent of the formula.
    Matrix<double> ones = Matrix<double>::Ones(c.n, 1), dZ1(c.n, c.B);
    nn::layer_norm_backward_input<double>(v(C), v(xhat), rstd.data(), ones.data(), v(dZ1));
    for (Index j = 0; j < c.B; ++j) {
      EXPECT_NEAR(dZ1.col(j).sum(), 0.0, 1e-10);
      // Scale invariance holds up to eps: dZ . xhat = rstd (dY . xhat) (1 - |xhat|^2 / n), where
      // |xhat|^2 / n = var / (var + eps) (0 without eps).
      const double xx = xhat.col(j).squaredNorm();
      const double want =
          rstd(j, 0) * C.col(j).dot(xhat.col(j)) * (1.0 - xx / static_cast<double>(c.n));
      EXPECT_NEAR(dZ1.col(j).dot(xhat.col(j)), want, 1e-10 * (1.0 + std::abs(want)));
    }
  }
}

// The fused block tanh(LayerNorm(z)) against the composition of the pieces, and its gradient
// against finite differences (double) and the double gradient (float).
TEST(LayerNorm, FusedTanhBlockMatchesPiecesAndFiniteDifferences) {
  onsac::Rng rng(3);
  const Index n = 40, B = 6;
  const double eps = 1e-6;
  Matrix<double> Z = t::random_matrix<double>(n, B, rng, 1.3),
                 C = t::random_matrix<double>(n, B, rng);
  Matrix<double> g = t::random_matrix<double>(n, 1, rng), b = t::random_matrix<double>(n, 1, rng);
  Matrix<double> Zx(n, B), rstd(B, 1), H(n, B);
  auto loss = [&] {
    Zx = Z;
    nn::layer_norm_tanh_forward<double>(v(Zx), g.data(), b.data(), eps, rstd.data(), v(H));
    return t::probe(C, H);
  };
  loss();
  Matrix<double> xhat(n, B), r2(B, 1), Y(n, B);
  nn::layer_norm_forward<double>(v(Z), g.data(), b.data(), eps, v(xhat), r2.data(), v(Y));
  EXPECT_LT((H - Y.array().tanh().matrix()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((Zx - xhat).cwiseAbs().maxCoeff(), 1e-14);
  Matrix<double> D = C, dZ(n, B);
  nn::layer_norm_tanh_backward<double>(v(D), v(H), v(Zx), rstd.data(), g.data(), v(dZ));
  EXPECT_LT(t::relative_error(dZ.reshaped(), t::numeric_gradient(t::span_of(Z), loss, 1e-6)), 1e-6);
  loss();
  EXPECT_LT((D - (C.array() * (1 - H.array().square())).matrix()).cwiseAbs().maxCoeff(), 1e-14);

  Matrix<float> Zf = Z.cast<float>(), gf = g.cast<float>(), bf = b.cast<float>(), rf(B, 1),
                Hf(n, B), Df = C.cast<float>(), dZf(n, B);
  nn::layer_norm_tanh_forward<float>(v(Zf), gf.data(), bf.data(), float(eps), rf.data(), v(Hf));
  nn::layer_norm_tanh_backward<float>(v(Df), v(Hf), v(Zf), rf.data(), gf.data(), v(dZf));
  EXPECT_LT(t::relative_error(dZf.reshaped(), dZ.reshaped()), 1e-4);

  // With the parameter-gradient sums in the same pass: dZ and D unchanged, the sums bitwise
  // those of layer_norm_backward_params on D (float and double; 40 rows: a masked tail).
  Matrix<float> Df2 = C.cast<float>(), dZf2(n, B), sb(n, 1), sg(n, 1), rb(n, 1), rg(n, 1);
  nn::layer_norm_tanh_backward<float>(v(Df2), v(Hf), v(Zf), rf.data(), gf.data(), v(dZf2),
                                      sb.data(), sg.data());
  EXPECT_EQ(dZf2, dZf);
  EXPECT_EQ(Df2, Df);
  nn::layer_norm_backward_params<float>(v(Df), v(Zf), rg.data(), rb.data(),
                                        nn::GradMode::overwrite);
  EXPECT_EQ(sb, rb);
  EXPECT_EQ(sg, rg);
  Matrix<double> D2 = C, dZ2(n, B), db(n, 1), dg(n, 1), eb(n, 1), eg(n, 1);
  nn::layer_norm_tanh_backward<double>(v(D2), v(H), v(Zx), rstd.data(), g.data(), v(dZ2), db.data(),
                                       dg.data());
  EXPECT_EQ(dZ2, dZ);
  nn::layer_norm_backward_params<double>(v(D2), v(Zx), eg.data(), eb.data(),
                                         nn::GradMode::overwrite);
  EXPECT_EQ(db, eb);
  EXPECT_EQ(dg, eg);
}

// keep_xhat = false (the bootstrap columns of the critic step, which no backward reads): the same
// H and rstd bit for bit; with keep_xhat Zx holds xhat. 256 rows: the four-vector loop only; 72:
// one four-vector block, a single vector and a masked tail.
TEST(LayerNorm, FusedTanhForwardWithoutXhatGivesTheSameOutput) {
  onsac::Rng rng(11);
  for (const Index n : {Index(256), Index(72)}) {
    const Index B = 9;
    Matrix<float> Z = t::random_matrix<double>(n, B, rng, 1.7).cast<float>();
    Matrix<float> g = t::random_matrix<double>(n, 1, rng).cast<float>();
    Matrix<float> b = t::random_matrix<double>(n, 1, rng).cast<float>();
    Matrix<float> Z1 = Z, Z2 = Z, H1(n, B), H2(n, B), r1(B, 1), r2(B, 1), xhat(n, B), r3(B, 1),
                  Y(n, B);
    nn::layer_norm_tanh_forward<float>(v(Z1), g.data(), b.data(), 1e-5f, r1.data(), v(H1));
    nn::layer_norm_tanh_forward<float>(v(Z2), g.data(), b.data(), 1e-5f, r2.data(), v(H2), false);
    EXPECT_EQ(H1, H2) << n;
    EXPECT_EQ(r1, r2) << n;
    nn::layer_norm_forward<float>(v(Z), g.data(), b.data(), 1e-5f, v(xhat), r3.data(), v(Y));
    EXPECT_EQ(Z1, xhat) << n;
    EXPECT_EQ(r1, r3) << n;
    EXPECT_LT((H1 - Y.array().tanh().matrix()).cwiseAbs().maxCoeff(), 1e-6f) << n;
  }
}

}  // namespace
