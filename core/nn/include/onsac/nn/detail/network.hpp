// The engine behind Mlp (K = 1) and Ensemble (K >= 1): K MLPs of identical architecture evaluated
// on one shared input batch. Internal; use <onsac/nn/mlp.hpp> and <onsac/nn/ensemble.hpp>.
//
// Parameter layout in the flat buffer (offsets of slot(l, k)):
//   layer 0, all members fused: W0 (K*out0 x in0, member k = rows [k*out0, (k+1)*out0)), b0
//   (K*out0),
//                               [gain0 (K*out0), beta0 (K*out0)]
//   layer l >= 1, member k = 0..K-1 in turn: W (out x in), b (out), [gain (out), beta (out)]
// For K = 1 this is the plain per-layer order [W, b, gain, beta] of an MLP. The gradient buffer has
// the same layout.
//
// Parallel work (see README.md): forward = one parallel region over (member, column chunk) tasks,
// each worker owning a contiguous share of the members or every n-th chunk (WorkSplit); backward =
// (member, column chunk) tasks for the deltas (same owners), column chunks for the input gradient,
// then row blocks of the parameter gradients (same owners). Every task writes disjoint outputs with
// a fixed operation sequence.
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/nn/spec.hpp>
#include <onsac/nn/thread_pool.hpp>
#include <onsac/nn/types.hpp>

#include <onsac/nn/detail/eigen.hpp>

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace onsac::nn::detail {

template <class T>
class Network {
 public:
  struct Slot {
    Index W = -1, ldW = 0, b = -1, gain = -1, beta = -1;  // offsets into the parameter buffer
  };

  Network(const MlpSpec& spec, Index members);
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  static Index param_count(const MlpSpec& spec, Index members);

  // Parameter and gradient storage (param_count values each), owned by the caller.
  void attach(T* params, T* grads) noexcept;
  T* params() const noexcept { return params_; }
  T* grads() const noexcept { return grads_; }
  Index num_params() const noexcept { return n_params_; }

  const MlpSpec& spec() const noexcept { return spec_; }
  Index members() const noexcept { return K_; }
  Index layers() const noexcept { return L_; }
  const Slot& slot(Index l, Index k) const noexcept {
    return slots_[static_cast<std::size_t>(l * K_ + k)];
  }

  // Orthogonal weights (hidden_gain / output_gain), zero biases, LayerNorm gain 1 and bias 0;
  // members in order 0..K-1, layers in order, each drawing from rng.
  void init(Rng& rng);

  // Sizes the workspaces for batches of up to max_cols columns (allocates).
  void reserve(Index max_cols);
  Index capacity() const noexcept { return cap_; }

  // Column-chunk width of the parallel forward/backward (default 32). Outputs, deltas and weight
  // gradients do not depend on it; the LayerNorm gain/bias gradients are summed per chunk and
  // then over chunks in order, so they depend on it (never on the thread count). Allocates.
  void set_chunk_cols(Index c);

  // Y = f(X) for X (in0 x B); grows the workspace when B exceeds capacity(). X is copied into
  // the workspace (backward needs it), so the caller's matrix may change or go away afterwards.
  // Returns the output (K*out x B). With keep >= 0 only the first keep columns (rounded up to a
  // whole column chunk) keep their activations for backward; the others run through a small
  // per-worker scratch that stays in the cache (the bootstrap half of the critic step, whose
  // activations are never needed). The output is the same either way, bit for bit.
  // `split`: how this forward and the next backward share the work among the pool's threads.
  View<const T> forward(View<const T> X, ThreadPool* pool, Index keep = -1,
                        WorkSplit split = WorkSplit::members);
  View<const T> output() const noexcept;
  Index forward_cols() const noexcept { return fwd_cols_; }
  Index backward_cols() const noexcept { return kept_cols_; }

  // Backpropagates dY (K*out x Bb, Bb <= backward_cols(): the first Bb columns of the last
  // forward). Parameter gradients per `mode`; dX (in0 x Bb) when dX != nullptr (overwritten).
  void backward(View<const T> dY, GradMode mode, const View<T>* dX, ThreadPool* pool);

  // The critic training step member by member, on `shares` threads (one is allowed), for the
  // critic update. begin_members(X, keep, shares) takes the input as forward() would, and shares
  // the (member, kept column chunk) pairs out as forward(WorkSplit::members) does: share s gets a
  // contiguous run of them, member_parts(s), each a member's run of chunks [c0, c1) (a member can
  // be split between two shares). Then each share, on its own thread, for each of its parts in
  // turn: forward_part(s, p) writes member p.k's output on the part's columns [p.j0, p.j1) and on
  // the bootstrap columns that pair with them (keep + j; with one share, on every column of X);
  // backward_part(s, p, dY) backpropagates dY's member-k rows on the part's columns (the other
  // rows and columns are not read; dY keeps its columns until end_members) and, for a whole
  // member, overwrites its parameter gradients. When every share is done, end_members(dY, pool)
  // computes the gradients of the split members (row blocks on the pool) and returns to normal
  // mode. Bit for bit the outputs and gradients of forward(X, nullptr, keep) + backward(dY,
  // overwrite): the same kernels on the same operands. Each share's activations go through ONE
  // out x cap workspace per layer, which stays in that core's cache from member to member (the
  // K-member workspaces are 5x larger and come from memory); a split member's parts go to the
  // K-member workspaces (they must all stay until end_members). More than one share needs
  // members_shareable(): whole chunks kept (keep a multiple of the chunk width) and X = [keep
  // columns | keep bootstrap columns] or the keep columns alone. forward_one(k) / backward_one(k,
  // dY): the one-share form (begin_members(X, keep)), member k's whole part; backward_one(K - 1)
  // ends the step (B' <= keep columns of dY may be passed).
  struct MemberPart {
    Index k = 0;           // member
    Index c0 = 0, c1 = 0;  // kept column chunks [c0, c1)
    Index j0 = 0, j1 = 0;  // their columns, [j0, j1) within [0, keep)
    bool whole = false;    // all of member k's kept chunks
  };
  bool members_shareable(Index cols, Index keep, int shares) const noexcept;
  void begin_members(View<const T> X, Index keep, int shares = 1);
  // Throws std::out_of_range for a share the last begin_members did not make.
  const std::vector<MemberPart>& member_parts(int share) const {
    if (share < 0 || share >= shares_)
      throw std::out_of_range("nn: member_parts: no such share (begin_members first)");
    return parts_[static_cast<std::size_t>(share)];
  }
  void forward_part(int share, const MemberPart& p);
  void backward_part(int share, const MemberPart& p, View<const T> dY);
  void end_members(View<const T> dY, ThreadPool* pool);
  View<const T> forward_one(Index k);
  void backward_one(Index k, View<const T> dY);

  // Copies member k's parameters (or gradients) to / from a single network of the same spec.
  void copy_member_to(Index k, Network& single, bool grads = false) const noexcept;
  void copy_member_from(Index k, const Network& single) noexcept;

  // Views of member k's parameters of layer l (into params() or grads()).
  View<T> weight(Index l, Index k, bool grad = false) const noexcept;
  T* bias(Index l, Index k, bool grad = false) const noexcept;
  T* ln_gain(Index l, Index k, bool grad = false) const noexcept;  // null without LayerNorm
  T* ln_bias(Index l, Index k, bool grad = false) const noexcept;

 private:
  struct RowTask {
    Index l, k, r0, r1;  // k = -1: layer 0 fused over all members
  };
  // Activation views of hidden layer l, member k: rows of the fused K*out_l workspaces, or in
  // one-member mode the out_l x cap ones.
  enum class Ws { zx, h, d, dz };  // the order of the sets in act()
  // `share`: whose one-member workspaces (one-member mode only).
  View<T> act(Ws w, Index l, Index k, Index j0, Index nc, int share = 0) const noexcept;

  // What forward() and begin_members() share: the input checks and copies, the chunk counts, the
  // kept columns and the scratch for `workers`.
  void start_forward(View<const T> X, Index keep, int workers, WorkSplit split);
  // Columns [j0, j0 + nc) of the forward input into x_copy_ (for the parameter gradients).
  void copy_input(Index j0, Index nc) noexcept;
  // Member k's layers on columns [j0, j0 + nc) of the forward input; keep: into the workspaces.
  // In one-member mode `worker` is the share.
  void forward_member_chunk(int worker, Index k, Index j0, Index nc, bool keep) noexcept;
  // The transposed weights of member k (k = K: layer 0, all members) in worker w's own copy,
  // made on first use in this backward call (so they stay in the cache of the core that uses them).
  const T* wt(int w, Index l, Index k) noexcept;
  void size_wt(int workers);
  void backward_member_chunk(int worker, Index k, Index j0, Index nc, View<const T> dy) noexcept;
  void input_grad_chunk(int worker, Index j0, Index nc) noexcept;
  // Row block t's weight and bias gradients over the dy.cols columns (`mode`), reading share's
  // one-member workspaces in one-member mode (act()).
  void param_cols(const RowTask& t, View<const T> dy, int share, GradMode mode) noexcept;
  // Row block t's LayerNorm gain/bias gradients: the per-chunk partial sums of the first n_chunks
  // chunks, in chunk order.
  void ln_param_sums(const RowTask& t, Index n_chunks, GradMode mode) noexcept;
  void param_task(const RowTask& t) noexcept;  // normal mode: all columns of dy_
  // One-member mode: row block t of the member it belongs to, over the first dy.cols columns.
  void solo_param_task(const RowTask& t, View<const T> dy) noexcept;
  int chunk_share(Index k, Index c) const noexcept;  // the share of member k's kept chunk c

  // Task plans (owner_plan() in thread_pool.hpp). WorkSplit::members: worker w of n takes the
  // (member, chunk) items at member-major positions [w/n, (w+1)/n) of the kept chunks and the same
  // share of the other chunks, so that a member's weights, activations and deltas are written
  // and read by one core (the member in the middle of an odd split is shared); columns: every
  // n-th chunk of every member. The parameter-gradient row blocks always go by members (the same
  // share of each layer's blocks). The forward and the backward each rebuild their plan when the
  // shape changes (a few hundred integer operations), into a list whose capacity covers every
  // width up to capacity(), so that no batch width allocates once the workspaces are sized.
  struct Plan {
    Index n = -1, keep = -1;
    int nw = 0;
    WorkSplit split = WorkSplit::members;
    std::vector<Index> tasks;  // item k * n + c, or -1
  };
  const std::vector<Index>& chunk_plan(Plan& p, Index n_chunks, Index n_keep, int nw,
                                       WorkSplit split);
  const std::vector<Index>& row_plan(int nw);
  Plan fwd_plan_, bwd_plan_, row_plan_;

  MlpSpec spec_;
  Index K_ = 1;
  Index L_ = 1;
  std::vector<Index> in_, out_;
  std::vector<Slot> slots_;
  Index n_params_ = 0;
  T* params_ = nullptr;
  T* grads_ = nullptr;
  std::vector<RowTask> row_tasks_;

  Index cap_ = 0;
  Index chunk_ = 32;
  // Workspaces, per hidden layer l: Z/xhat (LayerNorm only), H, dH = dZ (without LayerNorm only),
  // dZ (LayerNorm only), each K*out_l x cap;
  // rstd (K x cap, member-major); output Y (K*out x cap).
  using Buffer = std::vector<T, Eigen::aligned_allocator<T>>;
  std::vector<Buffer> zx_, h_, d_, dz_, rstd_;
  // One-member mode (begin_members): per share, the same per layer, out_l x cap (sized at first
  // use for solo_cap_ columns and solo_sets_ shares; a member split between shares uses the
  // K-member workspaces instead); member k's parameter-gradient row blocks;
  // the plan (parts per share, the row blocks of split members) for plan_keep_ chunks and
  // shares_; and the call's state: each share's next part and whether it is forwarded.
  std::vector<std::vector<Buffer>> zx1_, h1_, d1_, dz1_;  // [share][layer]
  Index solo_cap_ = 0;
  int solo_sets_ = 0;
  std::vector<std::vector<RowTask>> solo_rows_;
  std::vector<std::vector<MemberPart>> parts_;
  std::vector<RowTask> split_rows_;
  std::vector<char> split_member_;  // [k]: member k is split between shares
  Index plan_keep_ = -1, plan_chunk_ = -1;
  int shares_ = 0;
  Index keep_req_ = 0;  // begin_members' keep (columns)
  std::vector<Index> solo_cursor_;
  std::vector<char> solo_forwarded_;
  bool solo_ = false;      // act() maps to the one-member workspaces
  bool solo_fwd_ = false;  // the last forward was begin_members (backward() would read stale data)
  // LayerNorm parameter-gradient partial sums per column chunk, per hidden layer:
  // [chunk][beta sums (K*out) | gain sums (K*out)].
  std::vector<Buffer> ln_part_;
  Index ln_part_chunks_ = 0;
  void size_ln_partials();
  Buffer y_;
  Buffer x_copy_;  // the forward input (in0 x cap)
  // Per pool worker: transposed weights, for each layer l >= 1 K blocks of in_l x out_l, then
  // layer 0 (in0 x K*out0); wt_done_[w * (K + 1) + k] == backward call id when ready.
  std::vector<Buffer> wt_;
  std::vector<Index> wt_off_;  // offset of layer l's blocks in a worker's buffer
  std::vector<std::uint64_t> wt_done_;
  std::uint64_t call_ = 0;
  // Per pool worker, blocks of (max hidden width x chunk) values that stay in that core's cache:
  // fwd_scratch_ two (z/xhat and h of the member and layer in progress) for the columns of a
  // forward that keep no activations; bwd_scratch_ one, with LayerNorm, for dL/dh of the
  // (member, chunk, layer) in progress in the backward (d_ is used only without LayerNorm).
  // ensure_scratch() sizes them when there are fewer than `workers` or the chunk width changed.
  struct Scratch {
    std::vector<Buffer> per_worker;
    Index cols = 0;  // the chunk width they were sized for
  };
  Scratch fwd_scratch_, bwd_scratch_;
  void ensure_scratch(Scratch& s, int workers, Index blocks);

  // State of the current call.
  View<const T> x_{};     // the forward input as kept for backward (x_copy_)
  View<const T> x_in_{};  // the caller's forward input (valid during forward only)
  Index fwd_cols_ = 0;
  Index fwd_chunks_ = 0, fwd_keep_ = 0;  // column chunks of the forward, and those kept
  WorkSplit split_ = WorkSplit::members;
  Index kept_cols_ = 0;
  View<const T> dy_{};
  View<T> dx_{};
  bool want_dx_ = false;
  GradMode mode_ = GradMode::overwrite;
};

extern template class Network<float>;
extern template class Network<double>;

}  // namespace onsac::nn::detail
