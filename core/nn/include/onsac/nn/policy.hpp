// The squashed-Gaussian actor: an MLP obs -> head followed by a TanhGaussian (gaussian.hpp).
//
// State-dependent std (ON-SAC): the MLP outputs (mu, raw log-std), 2A values per state.
// State-independent std (the PPO-style variant): the MLP outputs mu (A values) and the log-std is a
// parameter vector stored after the MLP's parameters. Either way ALL parameters are one flat buffer
// params() = [MLP parameters | log-std vector (state-independent only)], gradients in grads().
//
//   policy.sample(obs, eps, repeats);             // obs: obs_dim x S, eps: A x (S*repeats)
//   policy.actions(), policy.log_prob();          // A x N, 1 x N (sample j is state j / repeats)
//   policy.backward(dL_da, dL_dlogp, mode);     // pathwise gradient into grads()
//
// Repeating states (ON-SAC's actor step draws 10 actions per state) runs the MLP once per state;
// the head sums the samples' gradients per state before the MLP backward.
#pragma once

#include <onsac/nn/gaussian.hpp>
#include <onsac/nn/mlp.hpp>

#include <cmath>
#include <span>
#include <vector>

namespace onsac::nn {

struct PolicySpec {
  Index obs_dim = 0;
  Index action_dim = 0;
  std::vector<Index> hidden{256, 256};
  bool layer_norm = false;
  double layer_norm_eps = 1e-6;
  double hidden_gain = std::sqrt(2.0);
  double output_gain = 0.01;  // ON-SAC reference: 0.01 for the policy head
  bool state_dependent_std = true;
  double initial_log_std = 0.0;  // state-independent log-std vector at init()
  TanhGaussianConfig log_std{};  // clipping range

  MlpSpec mlp() const {
    MlpSpec s;
    s.input_dim = obs_dim;
    s.hidden = hidden;
    s.output_dim = state_dependent_std ? 2 * action_dim : action_dim;
    s.layer_norm = layer_norm;
    s.layer_norm_eps = layer_norm_eps;
    s.hidden_gain = hidden_gain;
    s.output_gain = output_gain;
    return s;
  }
};

template <class T>
class TanhGaussianPolicy {
 public:
  explicit TanhGaussianPolicy(const PolicySpec& spec, ThreadPool* pool = nullptr)
      : spec_(spec),
        params_(static_cast<std::size_t>(num_params(spec)), T(0)),
        grads_(params_.size(), T(0)),
        net_(spec.mlp(), mlp_span(params_, spec), mlp_span(grads_, spec), pool),
        head_(spec.action_dim, spec.state_dependent_std, spec.log_std) {}
  TanhGaussianPolicy(const TanhGaussianPolicy&) = delete;
  TanhGaussianPolicy& operator=(const TanhGaussianPolicy&) = delete;

  static Index num_params(const PolicySpec& spec) {
    return Mlp<T>::num_params(spec.mlp()) + (spec.state_dependent_std ? 0 : spec.action_dim);
  }

  const PolicySpec& spec() const noexcept { return spec_; }
  Index num_params() const noexcept { return static_cast<Index>(params_.size()); }
  std::span<T> params() noexcept { return params_; }
  std::span<const T> params() const noexcept { return params_; }
  std::span<T> grads() noexcept { return grads_; }
  std::span<const T> grads() const noexcept { return grads_; }
  void zero_grad() noexcept { std::fill(grads_.begin(), grads_.end(), T(0)); }
  void set_params(std::span<const T> p) { copy_params(p, params()); }
  void get_params(std::span<T> out) const { copy_params(params(), out); }
  void copy_params_from(const TanhGaussianPolicy& o) { set_params(o.params()); }
  void polyak_update(const TanhGaussianPolicy& o, T tau) {
    nn::polyak_update(params(), o.params(), tau);
  }

  Mlp<T>& network() noexcept { return net_; }
  const Mlp<T>& network() const noexcept { return net_; }
  const TanhGaussian<T>& head() const noexcept { return head_; }
  // The log-std parameter vector (empty with state-dependent std) and its gradient.
  std::span<T> log_std() noexcept { return tail(params_); }
  std::span<T> log_std_grad() noexcept { return tail(grads_); }

  void set_thread_pool(ThreadPool* pool) noexcept { net_.set_thread_pool(pool); }

  void init(Rng& rng) {
    net_.init(rng);
    for (T& v : log_std()) v = static_cast<T>(spec_.initial_log_std);
  }

  void reserve(Index max_states, Index max_samples) {
    net_.reserve(max_states);
    head_.reserve(max_states, max_samples);
    grow(max_states, max_samples);
  }

  // Samples `repeats` actions per state with the caller's standard normals eps (A x S*repeats).
  void sample(const ConstMatrixRef<T>& obs, const ConstMatrixRef<T>& eps, Index repeats = 1) {
    sample_from_head(net_.forward(obs), eps, repeats);
  }
  // The two halves of sample(), for callers that reuse the MLP's output: head_input(obs) is the
  // MLP's output on obs (head rows x S; a view valid until the next forward) computed without
  // keeping activations, so no backward may follow it; sample_from_head(head, eps, repeats) is
  // sample() on head inputs computed earlier with the same parameters. Every column of the
  // output depends on its own state only (never on the other columns or their number), so
  // head_input() on any subset of the states followed by sample_from_head() on the gathered
  // columns gives the bits of sample() on all of them. A backward() after sample_from_head() is
  // undefined.
  ConstMatrixMap<T> head_input(const ConstMatrixRef<T>& obs) { return net_.forward(obs, 0); }
  void sample_from_head(const ConstMatrixRef<T>& head, const ConstMatrixRef<T>& eps,
                        Index repeats = 1) {
    const Index S = head.cols(), N = S * repeats;
    grow(S, N);
    n_ = N;
    head_.sample(head, eps, repeats, actions_.leftCols(N), logp_.leftCols(N),
                 spec_.state_dependent_std ? nullptr : log_std().data());
  }

  ConstMatrixMap<T> actions() const noexcept {
    return {actions_.data(), spec_.action_dim, n_, Eigen::OuterStride<>(spec_.action_dim)};
  }
  ConstMatrixMap<T> log_prob() const noexcept {
    return {logp_.data(), 1, n_, Eigen::OuterStride<>(1)};
  }

  // Deterministic action tanh(mu) for obs (A x S); runs a forward (invalidates a pending backward).
  ConstMatrixMap<T> mean_action(const ConstMatrixRef<T>& obs) {
    const Index S = obs.cols();
    grow(S, S);
    head_.mean_action(net_.forward(obs), mean_.leftCols(S));
    return {mean_.data(), spec_.action_dim, S, Eigen::OuterStride<>(spec_.action_dim)};
  }

  // Pathwise gradient of a loss L(a, log pi) of the last sample(): d_action = dL/da (A x N),
  // d_log_prob = dL/dlog pi (1 x N); a matrix with no columns stands for zero.
  void backward(const ConstMatrixRef<T>& d_action, const ConstMatrixRef<T>& d_log_prob,
                GradMode mode = GradMode::overwrite) {
    const Index S = net_.output().cols();
    head_backward(d_action, d_log_prob, mode, S);
    net_.backward(dhead_.leftCols(S), mode);
  }
  // Also dL/dobs (obs_dim x S).
  void backward(const ConstMatrixRef<T>& d_action, const ConstMatrixRef<T>& d_log_prob,
                GradMode mode, MatrixRef<T> d_obs) {
    const Index S = net_.output().cols();
    head_backward(d_action, d_log_prob, mode, S);
    net_.backward(dhead_.leftCols(S), mode, d_obs);
  }

 private:
  static std::span<T> mlp_span(ParamBuffer<T>& v, const PolicySpec& spec) {
    return {v.data(), static_cast<std::size_t>(Mlp<T>::num_params(spec.mlp()))};
  }
  std::span<T> tail(ParamBuffer<T>& v) noexcept {
    const auto p = static_cast<std::size_t>(Mlp<T>::num_params(spec_.mlp()));
    return {v.data() + p, v.size() - p};
  }
  void grow(Index S, Index N) {
    if (actions_.cols() < N) {
      actions_.resize(spec_.action_dim, N);
      logp_.resize(1, N);
    }
    if (dhead_.cols() < S) {
      dhead_.resize(spec_.mlp().output_dim, S);
      mean_.resize(spec_.action_dim, S);
    }
  }
  void head_backward(const ConstMatrixRef<T>& d_action, const ConstMatrixRef<T>& d_log_prob,
                     GradMode mode, Index S) {
    head_.backward(d_action, d_log_prob, dhead_.leftCols(S),
                   spec_.state_dependent_std ? nullptr : log_std_grad().data(), mode);
  }

  PolicySpec spec_;
  ParamBuffer<T> params_, grads_;
  Mlp<T> net_;
  TanhGaussian<T> head_;
  Matrix<T> actions_, logp_, dhead_, mean_;
  Index n_ = 0;
};

}  // namespace onsac::nn
