// The K critics Q_i(s, a) of ON-SAC, in one flat parameter buffer (one optimizer updates them all;
// an elementwise optimizer then acts exactly like K independent ones).
//
// Two layouts, fixed at construction:
//   fused:    nn::Ensemble, the K members evaluated on ONE shared input batch with a fused first
//             layer: the fast path of the reference setting (one minibatch for every critic).
//   separate: K nn::Mlp on consecutive slices of the buffer, each fed its own input (independent
//             minibatches); forward() still evaluates all of them on one input.
// Both initialise member k identically from the same generator (members in order 0..K-1), so the
// two layouts hold the same networks for the same seed.
//
// Outputs are K x N (row i = critic i). Nothing allocates once reserve() covers the batch.
#pragma once

#include <onsac/nn/ensemble.hpp>
#include <onsac/nn/mlp.hpp>

#include <memory>
#include <span>
#include <vector>

namespace onsac::agents {

class Critics {
 public:
  Critics(const nn::MlpSpec& spec, int members, bool fused, nn::ThreadPool* pool);
  Critics(const Critics&) = delete;
  Critics& operator=(const Critics&) = delete;

  int members() const noexcept { return K_; }
  bool fused() const noexcept { return ensemble_ != nullptr; }
  const nn::MlpSpec& spec() const noexcept { return spec_; }

  std::span<float> params() noexcept { return {params_ptr(), n_}; }
  std::span<const float> params() const noexcept { return {params_ptr(), n_}; }
  std::span<float> grads() noexcept { return {grads_ptr(), n_}; }
  std::span<const float> grads() const noexcept { return {grads_ptr(), n_}; }

  void init(Rng& rng);
  void reserve(nn::Index cols);

  // Every critic on X ((obs + action) x N); the K x N result is valid until the next forward.
  // keep >= 0: a later backward covers at most the first keep columns (the others keep no
  // activations; same result). split (fused layout only; the separate critics are single
  // networks): nn::WorkSplit::columns before backward_input() (the actor step), members before
  // backward() (same result, faster).
  nn::ConstMatrixMap<float> forward(const nn::ConstMatrixRef<float>& X, nn::Index keep = -1,
                                    nn::WorkSplit split = nn::WorkSplit::members);
  // Critic k alone on its own X_k (separate layout only): writes row k of output().
  void forward_member(int k, const nn::ConstMatrixRef<float>& X, nn::Index keep = -1);
  // The K x N output of the last forward() / forward_member() calls.
  nn::ConstMatrixMap<float> output() const noexcept;

  // Parameter gradients (overwritten) for dL/dQ = dY (K x B', the first B' columns of the last
  // forward of each member).
  void backward(const nn::ConstMatrixRef<float>& dY);
  // dX = sum_i dY_i dQ_i/dX ((obs + action) x B'), parameter gradients untouched.
  void backward_input(const nn::ConstMatrixRef<float>& dY, nn::MatrixRef<float> dX);

  // The critic step member by member (fused layout only; nn::Ensemble::begin_members), on
  // `shares` threads: begin_members(X, keep, shares); then share s, on its own thread, for each
  // p in member_parts(s): forward_part(s, p) (writes row p.k of output() on the part's columns
  // and their bootstrap columns), backward_part(s, p, dY) (reads row p.k of dY on the part's
  // columns); then end_members(dY). Critic k's gradients are overwritten. The same bits as
  // forward(X, keep) + backward(dY). shares > 1 needs members_shareable(). The one-share form:
  // forward_one(k), backward_one(k, dY) for k = 0..K-1.
  using MemberPart = nn::Ensemble<float>::MemberPart;
  bool members_shareable(nn::Index cols, nn::Index keep, int shares) const noexcept;
  void begin_members(const nn::ConstMatrixRef<float>& X, nn::Index keep, int shares = 1);
  const std::vector<MemberPart>& member_parts(int share) const;
  void forward_part(int share, const MemberPart& p);
  void backward_part(int share, const MemberPart& p, const nn::ConstMatrixRef<float>& dY);
  void end_members(const nn::ConstMatrixRef<float>& dY);
  void forward_one(int k);
  void backward_one(int k, const nn::ConstMatrixRef<float>& dY);

  // Critic k as a stand-alone network of spec() (a copy; for tests and export).
  void get_member(int k, nn::Mlp<float>& out) const;
  // Critic k's gradient (of the last backward), in the layout of a stand-alone network.
  void get_member_grads(int k, std::span<float> out) const;
  // Polyak averaging of the flat buffers: this <- (1 - tau) this + tau source.
  void polyak_update(const Critics& source, float tau);
  void copy_params_from(const Critics& source);

 private:
  float* params_ptr() const noexcept;
  float* grads_ptr() const noexcept;

  nn::MlpSpec spec_;
  int K_;
  std::size_t n_ = 0;
  std::unique_ptr<nn::Ensemble<float>> ensemble_;  // fused layout
  std::vector<float> params_, grads_;              // separate layout storage
  std::vector<std::unique_ptr<nn::Mlp<float>>> mlps_;
  nn::Matrix<float> out_;   // separate layout: K x cap outputs
  nn::Matrix<float> drow_;  // separate layout: 1 x cap gradient of one member
  nn::Matrix<float> dx_;    // separate layout: one member's input gradient
  nn::Index cols_ = 0;      // columns of the last forward
};

}  // namespace onsac::agents
