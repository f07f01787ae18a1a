// An ensemble of K MLPs with identical architecture evaluated on one shared input batch (ON-SAC's
// K critics). The first layers of all members are fused into a single product
// (K*H x in) * (in x B); the remaining layers run per member. Outputs are stacked by member:
// rows [k*out, (k+1)*out) of the (K*out x B) output belong to member k (K x B for critics).
//
// All K members' parameters live in ONE flat buffer (layout in detail/network.hpp), so one
// optimizer call updates the whole ensemble; an element-wise optimizer such as Adam or RMSProp then
// behaves exactly like K independent optimizers. backward() gives the parameter gradients and,
// optionally, the gradient w.r.t. the input (dQ/da for the actor step: it sums over members).
//
// The critic TD step: evaluate (s, a) and (s', a') in ONE forward over 2B columns, build the
// targets from the last B columns, then backward() with the (K x B) loss gradient of the first B
// columns only (backward covers a prefix of the forward batch). See self_bootstrap_mse() below.
#pragma once

#include <onsac/nn/mlp.hpp>

#include <span>
#include <stdexcept>
#include <vector>

namespace onsac::nn {

template <class T>
class Ensemble {
 public:
  Ensemble(const MlpSpec& spec, Index members, ThreadPool* pool = nullptr)
      : own_params_(static_cast<std::size_t>(num_params(spec, members)), T(0)),
        own_grads_(own_params_.size(), T(0)),
        net_(spec, members),
        pool_(pool) {
    net_.attach(own_params_.data(), own_grads_.data());
  }
  Ensemble(const Ensemble&) = delete;
  Ensemble& operator=(const Ensemble&) = delete;

  static Index num_params(const MlpSpec& spec, Index members) {
    return detail::Network<T>::param_count(spec, members);
  }

  const MlpSpec& spec() const noexcept { return net_.spec(); }
  Index members() const noexcept { return net_.members(); }
  Index num_params() const noexcept { return net_.num_params(); }

  std::span<T> params() noexcept { return {net_.params(), size()}; }
  std::span<const T> params() const noexcept { return {net_.params(), size()}; }
  std::span<T> grads() noexcept { return {net_.grads(), size()}; }
  std::span<const T> grads() const noexcept { return {net_.grads(), size()}; }
  void zero_grad() noexcept { std::fill_n(net_.grads(), size(), T(0)); }
  void set_params(std::span<const T> p) { copy_params(p, params()); }
  void get_params(std::span<T> out) const { copy_params(params(), out); }
  void copy_params_from(const Ensemble& other) { set_params(other.params()); }
  void polyak_update(const Ensemble& source, T tau) {
    nn::polyak_update(params(), source.params(), tau);
  }

  // Members are initialised in order 0..K-1, each exactly as Mlp::init would with the same rng.
  void init(Rng& rng) { net_.init(rng); }
  void reserve(Index max_batch) { net_.reserve(max_batch); }
  Index capacity() const noexcept { return net_.capacity(); }
  void set_thread_pool(ThreadPool* pool) noexcept { pool_ = pool; }
  ThreadPool* thread_pool() const noexcept { return pool_; }
  void set_chunk_cols(Index c) { net_.set_chunk_cols(c); }

  // (K*out x B) for X (in x B). keep >= 0: only the first keep columns may be backpropagated
  // (their activations are kept; the others, e.g. the (s', a') half of the critic step, run
  // through a scratch that stays in the cache). The output does not depend on keep. `split`: how
  // the threads share this forward and the next backward (WorkSplit in types.hpp: members when
  // the backward wants parameter gradients, columns when it wants only dX); same bits either way.
  ConstMatrixMap<T> forward(const ConstMatrixRef<T>& X, Index keep = -1,
                            WorkSplit split = WorkSplit::members) {
    return map(net_.forward(view_of<T>(X), pool_, keep, split));
  }
  ConstMatrixMap<T> output() const noexcept { return map(net_.output()); }

  // dY: (K*out x B'), B' <= B of the last forward (its first B' columns; B' <= keep).
  void backward(const ConstMatrixRef<T>& dY, GradMode mode = GradMode::overwrite) {
    net_.backward(view_of<T>(dY), mode, nullptr, pool_);
  }
  // Also dX = dL/dX (in x B'), summed over members. mode = skip computes only dX.
  void backward(const ConstMatrixRef<T>& dY, GradMode mode, MatrixRef<T> dX) {
    const View<T> dx = view_of<T>(dX);
    net_.backward(view_of<T>(dY), mode, &dx, pool_);
  }

  // The critic step member by member (detail/network.hpp, begin_members): the same bits as
  // forward(X, keep) then backward(dY), with one member's workspace in each core's cache.
  // begin_members(X, keep, shares); then share s (on its own thread) runs forward_part(s, p) and
  // backward_part(s, p, dY) for each p in member_parts(s); then end_members(dY) (the split
  // members' gradients, on the thread pool). shares > 1 needs members_shareable(). The one-share
  // form: forward_one(k) returns member k's output (out x B); backward_one(K - 1) ends the step.
  using MemberPart = typename detail::Network<T>::MemberPart;
  bool members_shareable(Index cols, Index keep, int shares) const noexcept {
    return net_.members_shareable(cols, keep, shares);
  }
  void begin_members(const ConstMatrixRef<T>& X, Index keep, int shares = 1) {
    net_.begin_members(view_of<T>(X), keep, shares);
  }
  const std::vector<MemberPart>& member_parts(int share) const { return net_.member_parts(share); }
  void forward_part(int share, const MemberPart& p) { net_.forward_part(share, p); }
  void backward_part(int share, const MemberPart& p, const ConstMatrixRef<T>& dY) {
    net_.backward_part(share, p, view_of<T>(dY));
  }
  void end_members(const ConstMatrixRef<T>& dY) { net_.end_members(view_of<T>(dY), pool_); }
  ConstMatrixMap<T> forward_one(Index k) { return map(net_.forward_one(k)); }
  void backward_one(Index k, const ConstMatrixRef<T>& dY) { net_.backward_one(k, view_of<T>(dY)); }

  // Member k as a stand-alone MLP of spec() (copies; for tests, export and target networks):
  // get_member fills out.params(), get_member_grads fills out.grads(), set_member reads
  // in.params().
  void get_member(Index k, Mlp<T>& out) const { net_.copy_member_to(k, out.net_); }
  void get_member_grads(Index k, Mlp<T>& out) const { net_.copy_member_to(k, out.net_, true); }
  void set_member(Index k, const Mlp<T>& in) { net_.copy_member_from(k, in.net_); }

 private:
  std::size_t size() const noexcept { return static_cast<std::size_t>(net_.num_params()); }
  static ConstMatrixMap<T> map(View<const T> v) noexcept {
    return {v.data, v.rows, v.cols, Eigen::OuterStride<>(v.ld)};
  }
  ParamBuffer<T> own_params_, own_grads_;
  detail::Network<T> net_;
  ThreadPool* pool_ = nullptr;
};

// ON-SAC's critic loss (spec §2) from ONE ensemble forward over 2B columns [(s, a) | (s', a')]:
//   y_k(j)  = r_j + gamma * m_j * (Q_k(s'_j, a'_j) - alpha * logp_next_j)   (each critic bootstraps
//             from itself; y is a constant: no gradient through it)
//   loss_k  = mean_j (y_k(j) - Q_k(s_j, a_j))^2
// Writes dQ (K x B) = d(sum_k loss_k) / dQ_k(s_j, a_j), ready for Ensemble::backward on the first B
// columns, and loss_k into losses (K values). Q is the (K x 2B) output; r, m, logp_next are 1 x B.
template <class T>
void self_bootstrap_mse(const ConstMatrixRef<T>& Q, const ConstMatrixRef<T>& r,
                        const ConstMatrixRef<T>& m, const ConstMatrixRef<T>& logp_next, T gamma,
                        T alpha, MatrixRef<T> dQ, std::span<T> losses) {
  const Index K = Q.rows(), B = Q.cols() / 2;
  if (Q.cols() != 2 * B || r.cols() != B || m.cols() != B || logp_next.cols() != B ||
      dQ.rows() != K || dQ.cols() != B || static_cast<Index>(losses.size()) != K)
    throw std::invalid_argument("nn::self_bootstrap_mse: shape mismatch");
  for (Index k = 0; k < K; ++k) losses[static_cast<std::size_t>(k)] = T(0);
  const T scale = T(2) / T(B);
  for (Index j = 0; j < B; ++j) {
    const T base = r(0, j) - gamma * m(0, j) * alpha * logp_next(0, j);
    const T disc = gamma * m(0, j);
    for (Index k = 0; k < K; ++k) {
      const T y = base + disc * Q(k, B + j);
      const T diff = Q(k, j) - y;
      dQ(k, j) = scale * diff;
      losses[static_cast<std::size_t>(k)] += diff * diff;
    }
  }
  for (Index k = 0; k < K; ++k) losses[static_cast<std::size_t>(k)] /= T(B);
}

}  // namespace onsac::nn
