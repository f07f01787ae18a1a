#include <onsac/nn/dense.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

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

template <class T>
class DenseTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DenseTest, Scalars);

TYPED_TEST(DenseTest, ForwardIsWxPlusB) {
  using T = TypeParam;
  onsac::Rng rng(1);
  const Index in = 37, out = 19, B = 13;
  Matrix<T> W = t::random_matrix<T>(out, in, rng), X = t::random_matrix<T>(in, B, rng),
            b = t::random_matrix<T>(out, 1, rng), Y(out, B);
  nn::dense_forward<T>(v(W), b.data(), v(X), v(Y));
  for (Index j = 0; j < B; ++j)
    for (Index i = 0; i < out; ++i) {
      double s = b(i, 0);
      for (Index p = 0; p < in; ++p) s += double(W(i, p)) * double(X(p, j));
      EXPECT_NEAR(Y(i, j), s, (std::is_same_v<T, float> ? 1e-4 : 1e-12));
    }
}

// Finite differences of L = sum(C .* (W X + b)) w.r.t. W, b and X (double: tight).
TEST(DenseGradient, MatchesFiniteDifferences) {
  using T = double;
  onsac::Rng rng(2);
  const Index in = 9, out = 35, B = 6;
  Matrix<T> W = t::random_matrix<T>(out, in, rng), X = t::random_matrix<T>(in, B, rng),
            b = t::random_matrix<T>(out, 1, rng), C = t::random_matrix<T>(out, B, rng), Y(out, B);
  auto loss = [&] {
    nn::dense_forward<T>(v(W), b.data(), v(X), v(Y));
    return t::probe(C, Y);
  };
  Matrix<T> Wt = W.transpose(), dW(out, in), db(out, 1), dX(in, B);
  nn::dense_backward_params<T>(v(C), v(X), v(dW), db.data(), nn::GradMode::overwrite);
  nn::dense_backward_input<T>(v(Wt), v(C), v(dX));
  const double h = 1e-6;
  EXPECT_LT(t::relative_error(dW.reshaped(), t::numeric_gradient(t::span_of(W), loss, h)), 1e-7);
  EXPECT_LT(t::relative_error(db.reshaped(), t::numeric_gradient(t::span_of(b), loss, h)), 1e-7);
  EXPECT_LT(t::relative_error(dX.reshaped(), t::numeric_gradient(t::span_of(X), loss, h)), 1e-7);
}

// float gradients against the double finite differences of the same layer (loose tolerance).
TEST(DenseGradient, FloatAgreesWithDoubleFiniteDifferences) {
  onsac::Rng rng(3);
  const Index in = 14, out = 40, B = 7;
  Matrix<double> W = t::random_matrix<double>(out, in, rng),
                 X = t::random_matrix<double>(in, B, rng),
                 b = t::random_matrix<double>(out, 1, rng),
                 C = t::random_matrix<double>(out, B, rng), Y(out, B);
  auto loss = [&] {
    nn::dense_forward<double>(v(W), b.data(), v(X), v(Y));
    return t::probe(C, Y);
  };
  const auto gW = t::numeric_gradient(t::span_of(W), loss, 1e-6);
  Matrix<float> Cf = C.cast<float>(), Xf = X.cast<float>(), dW(out, in), db(out, 1);
  nn::dense_backward_params<float>(v(Cf), v(Xf), v(dW), db.data(), nn::GradMode::overwrite);
  EXPECT_LT(t::relative_error(dW.reshaped(), gW), 1e-5);
}

TYPED_TEST(DenseTest, ParameterGradientsAccumulateAndSplitByRows) {
  using T = TypeParam;
  onsac::Rng rng(4);
  const Index in = 21, out = 70, B = 33;
  Matrix<T> dY = t::random_matrix<T>(out, B, rng), X = t::random_matrix<T>(in, B, rng);
  Matrix<T> dW(out, in), db(out, 1);
  nn::dense_backward_params<T>(v(dY), v(X), v(dW), db.data(), nn::GradMode::overwrite);
  // Row blocks computed separately are bitwise equal to the whole.
  Matrix<T> dW2(out, in), db2(out, 1);
  for (Index r0 = 0; r0 < out; r0 += 16) {
    const Index rb = std::min<Index>(16, out - r0);
    nn::dense_backward_params<T>(View<const T>{dY.data() + r0, rb, B, out}, v(X),
                                 View<T>{dW2.data() + r0, rb, in, out}, db2.data() + r0,
                                 nn::GradMode::overwrite);
  }
  EXPECT_EQ(dW, dW2);
  EXPECT_EQ(db, db2);
  // accumulate adds; skip leaves the buffers alone.
  nn::dense_backward_params<T>(v(dY), v(X), v(dW2), db2.data(), nn::GradMode::accumulate);
  EXPECT_LT(double((dW2 - 2 * dW).cwiseAbs().maxCoeff()), 1e-5);
  EXPECT_LT(double((db2 - 2 * db).cwiseAbs().maxCoeff()), 1e-5);
  const Matrix<T> keep = dW2;
  nn::dense_backward_params<T>(v(dY), v(X), v(dW2), db2.data(), nn::GradMode::skip);
  EXPECT_EQ(dW2, keep);
  // row_sum / row_dot against direct sums.
  Matrix<T> s(out, 1), d(out, 1);
  nn::row_sum<T>(v(dY), s.data(), nn::GradMode::overwrite);
  Matrix<T> Z = t::random_matrix<T>(out, B, rng);
  nn::row_dot<T>(v(dY), v(Z), d.data(), nn::GradMode::overwrite);
  for (Index i = 0; i < out; ++i) {
    EXPECT_NEAR(s(i, 0), dY.row(i).sum(), 1e-4);
    EXPECT_NEAR(d(i, 0), dY.row(i).dot(Z.row(i)), 1e-4);
  }
}

}  // namespace
