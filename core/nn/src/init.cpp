#include <onsac/nn/init.hpp>

#include <Eigen/QR>

#include <algorithm>

namespace onsac::nn {

template <class T>
void orthogonal_init(View<T> W, double gain, Rng& rng) {
  if (W.rows == 0 || W.cols == 0) return;
  const Index big = std::max(W.rows, W.cols);
  const Index small = std::min(W.rows, W.cols);
  Eigen::MatrixXd a(big, small);
  for (Index j = 0; j < small; ++j)
    for (Index i = 0; i < big; ++i) a(i, j) = rng.normal();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(big, small);
  const Eigen::MatrixXd& r = qr.matrixQR();
  for (Index j = 0; j < small; ++j)
    if (r(j, j) < 0) q.col(j) = -q.col(j);
  for (Index j = 0; j < W.cols; ++j)
    for (Index i = 0; i < W.rows; ++i)
      W(i, j) = static_cast<T>(gain * (W.rows >= W.cols ? q(i, j) : q(j, i)));
}

template void orthogonal_init<float>(View<float>, double, Rng&);
template void orthogonal_init<double>(View<double>, double, Rng&);

}  // namespace onsac::nn
