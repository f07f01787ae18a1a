#include <onsac/nn/gaussian.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace onsac::nn {

namespace {
template <class T>
void ensure(Matrix<T>& m, Index rows, Index cols) {
  if (m.rows() != rows || m.cols() < cols) m.resize(rows, std::max(cols, m.cols()));
}
}  // namespace

template <class T>
TanhGaussian<T>::TanhGaussian(Index action_dim, bool state_dependent_std, TanhGaussianConfig config)
    : A_(action_dim), state_dependent_(state_dependent_std), config_(config) {
  if (action_dim < 1) throw std::invalid_argument("nn::TanhGaussian: action_dim must be positive");
  if (!(config.log_std_min <= config.log_std_max))
    throw std::invalid_argument("nn::TanhGaussian: log_std_min > log_std_max");
}

template <class T>
void TanhGaussian<T>::reserve(Index max_states, Index max_samples) {
  ensure(ls_, A_, max_states);
  ensure(sigma_, A_, max_states);
  ensure(mask_, A_, max_states);
  ensure(a_, A_, max_samples);
  ensure(se_, A_, max_samples);
  ensure(tmp_, A_, max_samples);
}

template <class T>
void TanhGaussian<T>::sample(const ConstMatrixRef<T>& head, const ConstMatrixRef<T>& eps,
                             Index repeats, MatrixRef<T> action, MatrixRef<T> log_prob,
                             const T* log_std) {
  const Index S = head.cols();
  const Index N = S * repeats;
  if (head.rows() != head_rows() || repeats < 1 || eps.rows() != A_ || eps.cols() != N ||
      action.rows() != A_ || action.cols() != N || log_prob.rows() != 1 || log_prob.cols() != N)
    throw std::invalid_argument("nn::TanhGaussian::sample: shape mismatch");
  if (!state_dependent_ && log_std == nullptr)
    throw std::invalid_argument("nn::TanhGaussian::sample: state-independent std needs log_std");
  if (ls_.cols() < S || a_.cols() < N) reserve(std::max(S, ls_.cols()), std::max(N, a_.cols()));
  S_ = S;
  N_ = N;
  R_ = repeats;
  const T lo = static_cast<T>(config_.log_std_min), hi = static_cast<T>(config_.log_std_max);
  // Per state: clipped log-std, sigma, clip mask (element-wise over the A x S block).
  auto ls = ls_.leftCols(S).array();
  if (state_dependent_) {
    ls = head.bottomRows(A_).array();
  } else {
    ls = ConstVectorMap<T>(log_std, A_).array().replicate(1, S);
  }
  mask_.leftCols(S).array() = (ls >= lo && ls <= hi).template cast<T>();
  ls = ls.max(lo).min(hi);
  sigma_.leftCols(S).array() = ls.exp();
  // Per sample: se = sigma * eps, u = mu + se (kept in tmp), a = tanh(u).
  for (Index j = 0; j < N; ++j) {
    const Index s = j / repeats;
    se_.col(j).array() = sigma_.col(s).array() * eps.col(j).array();
    tmp_.col(j).array() = head.col(s).head(A_).array() + se_.col(j).array();
  }
  auto u = tmp_.leftCols(N).array();
  a_.leftCols(N).array() = u.tanh();
  action = a_.leftCols(N);
  // log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)), softplus(x) = max(x, 0) + log1p(e^-|x|).
  const T log2 = static_cast<T>(std::numbers::ln2);
  const T half_log_2pi = static_cast<T>(0.5 * std::log(2.0 * std::numbers::pi));
  u = T(2) * (log2 - u - ((T(-2) * u).max(T(0)) + (T(-2) * u.abs()).exp().log1p()));
  // tmp now holds the correction; per-sample log-prob.
  for (Index j = 0; j < N; ++j) {
    const Index s = j / repeats;
    log_prob(0, j) = (T(-0.5) * eps.col(j).array().square() - ls_.col(s).array() - half_log_2pi -
                      tmp_.col(j).array())
                         .sum();
  }
}

template <class T>
void TanhGaussian<T>::mean_action(const ConstMatrixRef<T>& head, MatrixRef<T> action) const {
  if (head.rows() != head_rows() || action.rows() != A_ || action.cols() != head.cols())
    throw std::invalid_argument("nn::TanhGaussian::mean_action: shape mismatch");
  action.array() = head.topRows(A_).array().tanh();
}

template <class T>
void TanhGaussian<T>::backward(const ConstMatrixRef<T>& d_action_in,
                               const ConstMatrixRef<T>& d_log_prob_in, MatrixRef<T> d_head,
                               T* d_log_std, GradMode log_std_mode) {
  const Index S = S_, N = N_, R = R_;
  const ConstMatrixRef<T>* d_action = d_action_in.cols() > 0 ? &d_action_in : nullptr;
  const ConstMatrixRef<T>* d_log_prob = d_log_prob_in.cols() > 0 ? &d_log_prob_in : nullptr;
  if (d_head.rows() != head_rows() || d_head.cols() != S ||
      (d_action && (d_action->rows() != A_ || d_action->cols() != N)) ||
      (d_log_prob && (d_log_prob->rows() != 1 || d_log_prob->cols() != N)))
    throw std::invalid_argument("nn::TanhGaussian::backward: shape mismatch");
  // tmp <- dL/du per sample.
  for (Index j = 0; j < N; ++j) {
    auto gu = tmp_.col(j).array();
    const auto a = a_.col(j).array();
    if (d_action) {
      gu = d_action->col(j).array() * (T(1) - a * a);
    } else {
      gu.setZero();
    }
    if (d_log_prob) gu += T(2) * (*d_log_prob)(0, j) * a;
  }
  auto dmu = d_head.topRows(A_);
  for (Index s = 0; s < S; ++s) {
    dmu.col(s) = tmp_.col(s * R);
    for (Index r = 1; r < R; ++r) dmu.col(s) += tmp_.col(s * R + r);
  }
  // dL/dlog_std per state (before the clip mask), summed over the state's samples.
  auto dls_state = [&](Index s, Index d) {
    T acc = 0;
    for (Index r = 0; r < R; ++r) {
      const Index j = s * R + r;
      acc += tmp_(d, j) * se_(d, j) - (d_log_prob ? (*d_log_prob)(0, j) : T(0));
    }
    return acc;
  };
  if (state_dependent_) {
    for (Index s = 0; s < S; ++s)
      for (Index d = 0; d < A_; ++d) d_head(A_ + d, s) = dls_state(s, d) * mask_(d, s);
  } else if (d_log_std && log_std_mode != GradMode::skip) {
    for (Index d = 0; d < A_; ++d) {
      T acc = 0;
      for (Index s = 0; s < S; ++s) acc += dls_state(s, d) * mask_(d, s);
      d_log_std[d] = log_std_mode == GradMode::accumulate ? d_log_std[d] + acc : acc;
    }
  }
}

template <class T>
void DiagonalGaussian<T>::reserve(Index max_samples) {
  ensure(z_, A_, max_samples);
  sigma_.resize(A_);
}

template <class T>
void DiagonalGaussian<T>::log_prob(const ConstMatrixRef<T>& mu, const T* log_std,
                                   const ConstMatrixRef<T>& actions, MatrixRef<T> log_prob) {
  const Index N = mu.cols();
  if (mu.rows() != A_ || actions.rows() != A_ || actions.cols() != N || log_prob.rows() != 1 ||
      log_prob.cols() != N)
    throw std::invalid_argument("nn::DiagonalGaussian::log_prob: shape mismatch");
  if (z_.cols() < N || sigma_.size() != A_) reserve(std::max(N, z_.cols()));
  N_ = N;
  const auto ls = ConstVectorMap<T>(log_std, A_).array();
  sigma_.array() = ls.exp();
  const T c = static_cast<T>(0.5 * std::log(2.0 * std::numbers::pi)) * T(A_) + ls.sum();
  for (Index j = 0; j < N; ++j) {
    z_.col(j).array() = (actions.col(j).array() - mu.col(j).array()) / sigma_.array();
    log_prob(0, j) = T(-0.5) * z_.col(j).squaredNorm() - c;
  }
}

template <class T>
void DiagonalGaussian<T>::backward(const ConstMatrixRef<T>& d_log_prob, MatrixRef<T> d_mu,
                                   T* d_log_std, GradMode log_std_mode) const {
  const Index N = N_;
  if (d_log_prob.rows() != 1 || d_log_prob.cols() != N || d_mu.rows() != A_ || d_mu.cols() != N)
    throw std::invalid_argument("nn::DiagonalGaussian::backward: shape mismatch");
  for (Index j = 0; j < N; ++j)
    d_mu.col(j).array() = d_log_prob(0, j) * z_.col(j).array() / sigma_.array();
  if (d_log_std && log_std_mode != GradMode::skip) {
    for (Index d = 0; d < A_; ++d) {
      T acc = 0;
      for (Index j = 0; j < N; ++j) acc += d_log_prob(0, j) * (z_(d, j) * z_(d, j) - T(1));
      d_log_std[d] = log_std_mode == GradMode::accumulate ? d_log_std[d] + acc : acc;
    }
  }
}

template <class T>
T DiagonalGaussian<T>::entropy(const T* log_std) const noexcept {
  return ConstVectorMap<T>(log_std, A_).sum() +
         T(A_) * static_cast<T>(0.5 * (1.0 + std::log(2.0 * std::numbers::pi)));
}

template <class T>
void DiagonalGaussian<T>::sample(const ConstMatrixRef<T>& mu, const T* log_std,
                                 const ConstMatrixRef<T>& eps, MatrixRef<T> action) const {
  if (mu.rows() != A_ || eps.rows() != A_ || eps.cols() != mu.cols() || action.rows() != A_ ||
      action.cols() != mu.cols())
    throw std::invalid_argument("nn::DiagonalGaussian::sample: shape mismatch");
  const auto ls = ConstVectorMap<T>(log_std, A_).array();
  for (Index j = 0; j < mu.cols(); ++j)
    action.col(j).array() = mu.col(j).array() + ls.exp() * eps.col(j).array();
}

template class TanhGaussian<float>;
template class TanhGaussian<double>;
template class DiagonalGaussian<float>;
template class DiagonalGaussian<double>;

}  // namespace onsac::nn
