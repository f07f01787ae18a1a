#include <onsac/nn/init.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
using nn::View;

namespace {

template <class T>
View<T> v(Matrix<T>& m) {
  return {m.data(), m.rows(), m.cols(), m.rows()};
}

struct Shape {
  Index rows, cols;
  double gain;
};

TEST(OrthogonalInit, RowsOrColumnsAreOrthonormalTimesGain) {
  onsac::Rng rng(5);
  for (Shape s :
       {Shape{256, 256, std::sqrt(2.0)}, Shape{256, 14, std::sqrt(2.0)}, Shape{6, 256, 0.01},
        Shape{1, 256, 1.0}, Shape{365, 256, 1.0}, Shape{3, 3, 2.5}}) {
    Matrix<double> W(s.rows, s.cols);
    nn::orthogonal_init<double>(v(W), s.gain, rng);
    const Index small = std::min(s.rows, s.cols);
    const Matrix<double> G =
        s.rows <= s.cols ? Matrix<double>(W * W.transpose()) : Matrix<double>(W.transpose() * W);
    const Matrix<double> expected = s.gain * s.gain * Matrix<double>::Identity(small, small);
    EXPECT_LT((G - expected).cwiseAbs().maxCoeff(), 1e-12 * s.gain * s.gain)
        << s.rows << "x" << s.cols;
    // float: the same matrix rounded
    Matrix<float> Wf(s.rows, s.cols);
    onsac::Rng again = rng;
    Matrix<double> Wd(s.rows, s.cols);
    nn::orthogonal_init<double>(v(Wd), s.gain, again);
    again = rng;
    nn::orthogonal_init<float>(v(Wf), s.gain, again);
    EXPECT_LT((Wf.cast<double>() - Wd).cwiseAbs().maxCoeff(), 1e-6 * s.gain);
  }
}

TEST(OrthogonalInit, ReproducibleBitForBitAndSeedDependent) {
  Matrix<float> a(64, 30), b(64, 30), c(64, 30);
  onsac::Rng r1 = onsac::Rng::derive(7, "init"), r2 = onsac::Rng::derive(7, "init"),
             r3 = onsac::Rng::derive(8, "init");
  nn::orthogonal_init<float>(v(a), 1.0, r1);
  nn::orthogonal_init<float>(v(b), 1.0, r2);
  nn::orthogonal_init<float>(v(c), 1.0, r3);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - c).cwiseAbs().maxCoeff(), 0.05f);
  EXPECT_TRUE(r1 == r2);  // the same number of draws
  // Consecutive draws from one stream differ.
  nn::orthogonal_init<float>(v(b), 1.0, r1);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 0.05f);
}

// Haar-distributed orthogonal matrices: no preferred sign on the diagonal, and entries of an
// n x n matrix have variance 1/n. Over many 4x4 draws the mean diagonal entry is ~0 (it would be
// clearly positive without folding R's signs into Q).
TEST(OrthogonalInit, DiagonalHasNoSignBias) {
  onsac::Rng rng(9);
  double diag_sum = 0;
  const int draws = 4000;
  for (int d = 0; d < draws; ++d) {
    Matrix<double> W(4, 4);
    nn::orthogonal_init<double>(v(W), 1.0, rng);
    diag_sum += W.diagonal().sum();
  }
  // Each diagonal entry has mean 0 and variance 1/4: the mean of 16000 of them has sd ~ 0.004.
  EXPECT_LT(std::abs(diag_sum / (4.0 * draws)), 0.02);
}

}  // namespace
