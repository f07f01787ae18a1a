// Gaussian policy heads.
//
// TanhGaussian: the tanh-squashed diagonal Gaussian of SAC / ON-SAC. Per action dimension d:
//   log_std = clip(raw_log_std, log_std_min, log_std_max),  sigma = exp(log_std)
//   u = mu + sigma * eps  (eps ~ N(0, 1) supplied by the caller: reparameterised),  a = tanh(u)
//   log pi(a) = sum_d [ -eps^2 / 2 - log_std - log(2 pi) / 2 - log(1 - tanh(u)^2) ]
//   with log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)) (stable for large |u|).
// The head input is the network output: mu in rows [0, A) and raw log-std in rows [A, 2A)
// (state-dependent std), or mu only (A rows) plus a log-std parameter vector (state-independent).
// Each of the S states can be sampled `repeats` times: sample column j belongs to state j /
// repeats. backward() takes dL/da and dL/dlog pi per sample and returns dL/d(head input), summed
// over the samples of each state: the pathwise (reparameterisation) gradient, eps held fixed:
//   dL/du = dL/da (1 - a^2) + 2 a dL/dlogpi,  dL/dmu = dL/du,
//   dL/dlog_std = (dL/du * sigma * eps - dL/dlogpi) * [log_std_min <= raw <= log_std_max].
//
// DiagonalGaussian: the unsquashed Gaussian with a state-independent log-std vector used by PPO
// (log-probabilities of given actions, entropy, gradients w.r.t. mu and log-std).
//
// Workspaces are sized by reserve(); the calls allocate nothing once the sizes are covered.
#pragma once

#include <onsac/nn/types.hpp>

namespace onsac::nn {

struct TanhGaussianConfig {
  double log_std_min = -10.0;
  double log_std_max = 2.0;
};

template <class T>
class TanhGaussian {
 public:
  explicit TanhGaussian(Index action_dim, bool state_dependent_std = true,
                        TanhGaussianConfig config = {});

  Index action_dim() const noexcept { return A_; }
  bool state_dependent_std() const noexcept { return state_dependent_; }
  // Rows of the head input: 2A (state-dependent std) or A.
  Index head_rows() const noexcept { return state_dependent_ ? 2 * A_ : A_; }
  const TanhGaussianConfig& config() const noexcept { return config_; }

  void reserve(Index max_states, Index max_samples);

  // head: head_rows() x S; eps: A x (S * repeats); log_std: the A-vector in the state-independent
  // mode (ignored otherwise). Writes action (A x N) and log_prob (1 x N), N = S * repeats.
  void sample(const ConstMatrixRef<T>& head, const ConstMatrixRef<T>& eps, Index repeats,
              MatrixRef<T> action, MatrixRef<T> log_prob, const T* log_std = nullptr);

  // Deterministic action tanh(mu) (A x S).
  void mean_action(const ConstMatrixRef<T>& head, MatrixRef<T> action) const;

  // For the last sample(): d_action (A x N) and d_log_prob (1 x N); a matrix with no columns
  // stands for zero. Writes d_head (head_rows() x S, overwritten). In the state-independent mode
  // also d_log_std (A values; overwrite or accumulate per log_std_mode).
  void backward(const ConstMatrixRef<T>& d_action, const ConstMatrixRef<T>& d_log_prob,
                MatrixRef<T> d_head, T* d_log_std = nullptr,
                GradMode log_std_mode = GradMode::overwrite);

 private:
  Index A_;
  bool state_dependent_;
  TanhGaussianConfig config_;
  Index S_ = 0, N_ = 0, R_ = 1;
  Matrix<T> ls_, sigma_, mask_;  // A x S: clipped log-std, sigma, 1 where the clip passes gradient
  Matrix<T> a_, se_, tmp_;       // A x N: tanh(u), sigma * eps, scratch
};

template <class T>
class DiagonalGaussian {
 public:
  explicit DiagonalGaussian(Index action_dim) : A_(action_dim) {}
  Index action_dim() const noexcept { return A_; }
  void reserve(Index max_samples);

  // log N(actions; mu, diag(exp(log_std))^2) per column: mu, actions A x N; log_std A values.
  void log_prob(const ConstMatrixRef<T>& mu, const T* log_std, const ConstMatrixRef<T>& actions,
                MatrixRef<T> log_prob);
  // For the last log_prob(): d_mu (A x N, overwritten) and d_log_std (A, per mode).
  void backward(const ConstMatrixRef<T>& d_log_prob, MatrixRef<T> d_mu, T* d_log_std,
                GradMode log_std_mode = GradMode::overwrite) const;
  // Entropy of the distribution (the same for every state): sum log_std + A (1 + log 2 pi) / 2.
  // Its gradient w.r.t. every log_std entry is 1.
  T entropy(const T* log_std) const noexcept;
  // a = mu + exp(log_std) * eps.
  void sample(const ConstMatrixRef<T>& mu, const T* log_std, const ConstMatrixRef<T>& eps,
              MatrixRef<T> action) const;

 private:
  Index A_;
  Index N_ = 0;
  Matrix<T> z_;  // (a - mu) / sigma
  Vector<T> sigma_;
};

extern template class TanhGaussian<float>;
extern template class TanhGaussian<double>;
extern template class DiagonalGaussian<float>;
extern template class DiagonalGaussian<double>;

}  // namespace onsac::nn
