#include <onsac/nn/activation.hpp>
#include <onsac/nn/dense.hpp>
#include <onsac/nn/detail/network.hpp>
#include <onsac/nn/gemm.hpp>
#include <onsac/nn/init.hpp>
#include <onsac/nn/layer_norm.hpp>

#include <algorithm>
#include <cassert>
#include <stdexcept>

namespace onsac::nn::detail {

namespace {
constexpr Index kRowBlock = 64;  // rows of a parameter-gradient task
}

template <class T>
Network<T>::Network(const MlpSpec& spec, Index members) : spec_(spec), K_(members) {
  if (members < 1) throw std::invalid_argument("nn: an ensemble needs at least one member");
  if (spec.input_dim < 1 || spec.output_dim < 1)
    throw std::invalid_argument("nn: input and output dimensions must be positive");
  for (Index h : spec.hidden)
    if (h < 1) throw std::invalid_argument("nn: hidden layer sizes must be positive");
  L_ = spec.num_layers();
  for (Index l = 0; l < L_; ++l) {
    in_.push_back(spec.layer_in(l));
    out_.push_back(spec.layer_out(l));
  }
  slots_.resize(static_cast<std::size_t>(L_ * K_));
  Index off = 0;
  for (Index l = 0; l < L_; ++l) {
    const bool ln = spec.layer_norm && spec.layer_hidden(l);
    if (l == 0) {
      const Index rows = K_ * out_[0];
      const Index w = off;
      off += rows * in_[0];
      const Index b = off;
      off += rows;
      Index g = -1, be = -1;
      if (ln) {
        g = off;
        off += rows;
        be = off;
        off += rows;
      }
      for (Index k = 0; k < K_; ++k) {
        const Index r = k * out_[0];
        slots_[static_cast<std::size_t>(k)] =
            Slot{w + r, rows, b + r, ln ? g + r : -1, ln ? be + r : -1};
      }
    } else {
      for (Index k = 0; k < K_; ++k) {
        Slot s;
        s.W = off;
        s.ldW = out_[l];
        off += out_[l] * in_[l];
        s.b = off;
        off += out_[l];
        if (ln) {
          s.gain = off;
          off += out_[l];
          s.beta = off;
          off += out_[l];
        }
        slots_[static_cast<std::size_t>(l * K_ + k)] = s;
      }
    }
  }
  n_params_ = off;
  assert(n_params_ == param_count(spec, members));

  for (Index r0 = 0; r0 < K_ * out_[0]; r0 += kRowBlock)
    row_tasks_.push_back({0, -1, r0, std::min(K_ * out_[0], r0 + kRowBlock)});
  for (Index l = 1; l < L_; ++l)
    for (Index k = 0; k < K_; ++k)
      for (Index r0 = 0; r0 < out_[l]; r0 += kRowBlock)
        row_tasks_.push_back({l, k, r0, std::min(out_[l], r0 + kRowBlock)});
  // One-member mode: member k's row blocks of every layer (its layer-0 rows of the fused matrix
  // in blocks of their own, so that no block spans two members).
  solo_rows_.resize(static_cast<std::size_t>(K_));
  for (Index k = 0; k < K_; ++k) {
    auto& tasks = solo_rows_[static_cast<std::size_t>(k)];
    for (Index r0 = 0; r0 < out_[0]; r0 += kRowBlock)
      tasks.push_back({0, -1, k * out_[0] + r0, k * out_[0] + std::min(out_[0], r0 + kRowBlock)});
    for (Index l = 1; l < L_; ++l)
      for (Index r0 = 0; r0 < out_[l]; r0 += kRowBlock)
        tasks.push_back({l, k, r0, std::min(out_[l], r0 + kRowBlock)});
  }

  wt_off_.resize(static_cast<std::size_t>(L_ + 1));
  Index woff = 0;
  for (Index l = 1; l < L_; ++l) {
    wt_off_[static_cast<std::size_t>(l)] = woff;
    woff += K_ * in_[static_cast<std::size_t>(l)] * out_[static_cast<std::size_t>(l)];
  }
  wt_off_[0] = woff;
  wt_off_[static_cast<std::size_t>(L_)] = woff + K_ * in_[0] * out_[0];
  size_wt(1);
  zx_.resize(static_cast<std::size_t>(L_));
  h_.resize(static_cast<std::size_t>(L_));
  d_.resize(static_cast<std::size_t>(L_));
  dz_.resize(static_cast<std::size_t>(L_));
  rstd_.resize(static_cast<std::size_t>(L_));
  ln_part_.resize(static_cast<std::size_t>(L_));
}

template <class T>
Index Network<T>::param_count(const MlpSpec& spec, Index members) {
  Index n = 0;
  for (Index l = 0; l < spec.num_layers(); ++l) {
    const Index out = spec.layer_out(l);
    n += members * out * (spec.layer_in(l) + 1);
    if (spec.layer_norm && spec.layer_hidden(l)) n += members * 2 * out;
  }
  return n;
}

template <class T>
void Network<T>::attach(T* params, T* grads) noexcept {
  params_ = params;
  grads_ = grads;
}

template <class T>
void Network<T>::init(Rng& rng) {
  for (Index k = 0; k < K_; ++k) {
    for (Index l = 0; l < L_; ++l) {
      orthogonal_init(weight(l, k), spec_.layer_hidden(l) ? spec_.hidden_gain : spec_.output_gain,
                      rng);
      std::fill_n(bias(l, k), out_[l], T(0));
      if (T* g = ln_gain(l, k)) std::fill_n(g, out_[l], T(1));
      if (T* b = ln_bias(l, k)) std::fill_n(b, out_[l], T(0));
    }
  }
}

template <class T>
void Network<T>::reserve(Index max_cols) {
  if (max_cols <= cap_) return;
  cap_ = max_cols;
  const auto n = [&](Index rows) { return static_cast<std::size_t>(rows * cap_); };
  for (Index l = 0; l + 1 < L_; ++l) {
    const auto i = static_cast<std::size_t>(l);
    const Index rows = K_ * out_[l];
    h_[i].assign(n(rows), T(0));
    // With LayerNorm, dL/dh is a per-chunk temporary (bwd_scratch_); without, it is dz.
    if (!spec_.layer_norm) d_[i].assign(n(rows), T(0));
    if (spec_.layer_norm) {
      zx_[i].assign(n(rows), T(0));
      dz_[i].assign(n(rows), T(0));
      rstd_[i].assign(n(K_), T(0));
    }
  }
  y_.assign(n(K_ * out_[static_cast<std::size_t>(L_ - 1)]), T(0));
  x_copy_.assign(n(in_[0]), T(0));
  size_ln_partials();
}

template <class T>
void Network<T>::size_ln_partials() {
  ln_part_chunks_ = (cap_ + chunk_ - 1) / chunk_;
  if (!spec_.layer_norm) return;
  for (Index l = 0; l + 1 < L_; ++l)
    ln_part_[static_cast<std::size_t>(l)].assign(
        static_cast<std::size_t>(ln_part_chunks_ * 2 * K_ * out_[static_cast<std::size_t>(l)]),
        T(0));
}

template <class T>
void Network<T>::set_chunk_cols(Index c) {
  chunk_ = c < 1 ? 1 : c;
  size_ln_partials();
}

template <class T>
View<T> Network<T>::act(Ws w, Index l, Index k, Index j0, Index nc, int share) const noexcept {
  const auto i = static_cast<std::size_t>(l);
  const Index o = out_[i];
  // One-member mode: every member's activations go through the same out_l x cap buffers (one
  // set per share), except a member split between shares, whose parts must all stay until
  // end_members: it keeps the K-member workspaces of the normal mode.
  const bool one = solo_ && !split_member_[static_cast<std::size_t>(k)];
  const Index rows = one ? o : K_ * o;
  const Index r0 = one ? 0 : k * o;
  const std::vector<Buffer>* set;
  if (one) {
    const auto s = static_cast<std::size_t>(share);
    const std::vector<std::vector<Buffer>>* const sets[4] = {&zx1_, &h1_, &d1_, &dz1_};
    set = &(*sets[static_cast<int>(w)])[s];
  } else {
    const std::vector<Buffer>* const sets[4] = {&zx_, &h_, &d_, &dz_};
    set = sets[static_cast<int>(w)];
  }
  T* base = const_cast<T*>((*set)[i].data());
  return {base + r0 + j0 * rows, o, nc, rows};
}

template <class T>
View<const T> Network<T>::output() const noexcept {
  const Index rows = K_ * out_.back();
  return {y_.data(), rows, fwd_cols_, rows};
}

template <class T>
View<T> Network<T>::weight(Index l, Index k, bool grad) const noexcept {
  const Slot& s = slot(l, k);
  return {(grad ? grads_ : params_) + s.W, out_[static_cast<std::size_t>(l)],
          in_[static_cast<std::size_t>(l)], s.ldW};
}
template <class T>
T* Network<T>::bias(Index l, Index k, bool grad) const noexcept {
  return (grad ? grads_ : params_) + slot(l, k).b;
}
template <class T>
T* Network<T>::ln_gain(Index l, Index k, bool grad) const noexcept {
  const Index o = slot(l, k).gain;
  return o < 0 ? nullptr : (grad ? grads_ : params_) + o;
}
template <class T>
T* Network<T>::ln_bias(Index l, Index k, bool grad) const noexcept {
  const Index o = slot(l, k).beta;
  return o < 0 ? nullptr : (grad ? grads_ : params_) + o;
}

template <class T>
void Network<T>::start_forward(View<const T> X, Index keep, int workers, WorkSplit split) {
  if (X.rows != in_[0])
    throw std::invalid_argument("nn: forward input has the wrong number of rows");
  if (X.cols > cap_) reserve(X.cols);
  x_ = {x_copy_.data(), in_[0], X.cols, in_[0]};
  x_in_ = X;
  fwd_cols_ = X.cols;
  split_ = split;
  const Index chunk = chunk_;
  fwd_chunks_ = (X.cols + chunk - 1) / chunk;
  // Chunks [0, fwd_keep_) keep their activations.
  fwd_keep_ = keep < 0 ? fwd_chunks_ : std::min(fwd_chunks_, (keep + chunk - 1) / chunk);
  kept_cols_ = std::min(X.cols, fwd_keep_ * chunk);
  if (fwd_keep_ < fwd_chunks_) ensure_scratch(fwd_scratch_, workers, 2);
}

template <class T>
void Network<T>::copy_input(Index j0, Index nc) noexcept {
  for (Index j = j0; j < j0 + nc; ++j)
    std::copy_n(x_in_.col(j), in_[0], x_copy_.data() + j * in_[0]);
}

template <class T>
View<const T> Network<T>::forward(View<const T> X, ThreadPool* pool, Index keep, WorkSplit split) {
  start_forward(X, keep, pool_size(pool), split);
  solo_ = solo_fwd_ = false;
  // (member, column chunk) tasks, each worker taking its tasks (chunk_plan(): its share of the
  // members, or every nw-th chunk) member by member: the member's weights stay in that core's L2
  // cache over its chunks (all members' do not fit), and the backward, which uses the same split,
  // finds the activations where they were written. Layer 0 reads the caller's X; the task of
  // member 0 copies its chunk of X for backward.
  const Index chunk = chunk_, n_chunks = fwd_chunks_, n_keep = fwd_keep_;
  const std::vector<Index>& plan = chunk_plan(fwd_plan_, n_chunks, n_keep, pool_size(pool), split);
  parallel_for(pool, static_cast<Index>(plan.size()), [&](Index t, int worker) {
    const Index item = plan[static_cast<std::size_t>(t)];
    if (item < 0) return;
    const Index k = item / n_chunks, c = item % n_chunks;
    const Index j0 = c * chunk, nc = std::min(chunk, X.cols - j0);
    if (k == 0) copy_input(j0, nc);
    forward_member_chunk(worker, k, j0, nc, c < n_keep);
  });
  return output();
}

template <class T>
void Network<T>::ensure_scratch(Scratch& s, int workers, Index blocks) {
  if (static_cast<Index>(s.per_worker.size()) >= workers && s.cols == chunk_) return;
  Index rows = 0;
  for (Index l = 0; l + 1 < L_; ++l) rows = std::max(rows, out_[static_cast<std::size_t>(l)]);
  s.per_worker.resize(static_cast<std::size_t>(workers));
  for (auto& b : s.per_worker) b.assign(static_cast<std::size_t>(blocks * rows * chunk_), T(0));
  s.cols = chunk_;
}

template <class T>
void Network<T>::forward_member_chunk(int worker, Index k, Index j0, Index nc, bool keep) noexcept {
  const bool ln = spec_.layer_norm;
  const T eps = static_cast<T>(spec_.layer_norm_eps);
  // Hidden layer l of member k: where its pre-activation z (xhat after LayerNorm) and its output
  // h go. Kept columns: the workspaces. Scratch columns: block A holds z, block B h (z of layer
  // l + 1 may overwrite z of layer l, h of layer l + 1 the h of layer l: the product between them
  // reads only h of layer l); without LayerNorm h alternates between the blocks.
  T* scratch = keep ? nullptr : fwd_scratch_.per_worker[static_cast<std::size_t>(worker)].data();
  const Index half = keep ? 0 : static_cast<Index>(fwd_scratch_.per_worker[0].size()) / 2;
  auto z_of = [&](Index l, Index k) -> View<T> {
    if (keep) return act(ln ? Ws::zx : Ws::h, l, k, j0, nc, worker);
    const Index o = out_[static_cast<std::size_t>(l)];
    return {scratch + (ln ? 0 : (l % 2) * half), o, nc, o};
  };
  auto h_of = [&](Index l, Index k) -> View<T> {
    if (keep) return act(Ws::h, l, k, j0, nc, worker);
    const Index o = out_[static_cast<std::size_t>(l)];
    return {scratch + (ln ? half : (l % 2) * half), o, nc, o};
  };
  auto hidden_forward = [&](Index l, Index k) {
    const auto i = static_cast<std::size_t>(l);
    if (ln) {
      layer_norm_tanh_forward<T>(z_of(l, k), ln_gain(l, k), ln_bias(l, k), eps,
                                 rstd_[i].data() + k * cap_ + j0, h_of(l, k), keep);
    } else {
      const View<T> h = h_of(l, k);
      tanh_forward<T>(h, h);
    }
  };
  // Each layer right after the one before (its output is still in L1). Layer 0 is stored fused
  // ((K*out0) x in0); member k's rows of it are a product of their own, which computes every
  // element exactly as the fused product would (gemm.hpp).
  for (Index l = 0; l < L_; ++l) {
    const auto i = static_cast<std::size_t>(l);
    const bool last = l + 1 == L_;
    View<const T> prev;
    if (l == 0) {
      prev = {x_in_.data + j0 * x_in_.ld, in_[0], nc, x_in_.ld};
    } else {
      const View<T> h = h_of(l - 1, k);
      prev = {h.data, h.rows, h.cols, h.ld};
    }
    View<T> dst;
    if (last) {
      const Index rows = K_ * out_[i];
      dst = {y_.data() + k * out_[i] + j0 * rows, out_[i], nc, rows};
    } else {
      dst = z_of(l, k);
    }
    const Slot& s = slot(l, k);
    gemm::nn(out_[i], nc, in_[i], params_ + s.W, s.ldW, prev.data, prev.ld, dst.data, dst.ld,
             gemm::Init::bias, params_ + s.b);
    if (!last) hidden_forward(l, k);
  }
}

template <class T>
void Network<T>::backward(View<const T> dY, GradMode mode, const View<T>* dX, ThreadPool* pool) {
  if (dY.rows != K_ * out_.back() || dY.cols > kept_cols_)
    throw std::invalid_argument("nn: backward gradient does not match the last forward");
  if (solo_fwd_)
    throw std::logic_error("nn: backward after begin_members (use backward_one, or forward again)");
  if (dX && (dX->rows != in_[0] || dX->cols != dY.cols))
    throw std::invalid_argument("nn: backward input-gradient matrix has the wrong shape");
  if (mode == GradMode::skip && dX == nullptr) return;
  dy_ = dY;
  mode_ = mode;
  want_dx_ = dX != nullptr;
  if (want_dx_) dx_ = *dX;
  const Index B = dY.cols;
  if (B == 0) {
    if (mode == GradMode::overwrite) std::fill_n(grads_, n_params_, T(0));
    return;
  }
  // 1. The transposed weights W^T for the deltas are made by each worker for itself on first use
  //    (wt()): shared copies written by one core and read by the other measured 3x slower.
  if (static_cast<Index>(wt_.size()) < pool_size(pool)) size_wt(pool_size(pool));
  if (spec_.layer_norm && L_ > 1) ensure_scratch(bwd_scratch_, pool_size(pool), 1);
  ++call_;
  // 2. Deltas of every layer, by (member, column chunk), with the forward's split (the same owners
  //    when the backward covers all kept chunks, as the critic step's does: the activations are in
  //    that core's cache), member by member (reusing one member's transposed weights). Then the
  //    input gradient by chunks (it sums over the members).
  const Index chunk = chunk_;
  const Index n_chunks = (B + chunk - 1) / chunk;
  if (L_ > 1) {
    const std::vector<Index>& plan =
        chunk_plan(bwd_plan_, n_chunks, n_chunks, pool_size(pool), split_);
    parallel_for(pool, static_cast<Index>(plan.size()), [&](Index t, int worker) {
      const Index item = plan[static_cast<std::size_t>(t)];
      if (item < 0) return;
      const Index k = item / n_chunks, c = item % n_chunks;
      const Index j0 = c * chunk;
      backward_member_chunk(worker, k, j0, std::min(chunk, B - j0), dy_);
    });
  }
  if (want_dx_) {
    parallel_for(pool, n_chunks, [&](Index t, int worker) {
      const Index j0 = t * chunk;
      input_grad_chunk(worker, j0, std::min(chunk, B - j0));
    });
  }
  // 3. Parameter gradients, by row blocks, each on the core that owns the member.
  if (mode != GradMode::skip) {
    const std::vector<Index>& plan = row_plan(pool_size(pool));
    parallel_for(pool, static_cast<Index>(plan.size()), [&](Index t, int) {
      const Index item = plan[static_cast<std::size_t>(t)];
      if (item >= 0) param_task(row_tasks_[static_cast<std::size_t>(item)]);
    });
  }
}

template <class T>
const std::vector<Index>& Network<T>::chunk_plan(Plan& p, Index n_chunks, Index n_keep, int nw,
                                                 WorkSplit split) {
  if (p.n == n_chunks && p.keep == n_keep && p.nw == nw && p.split == split) return p.tasks;
  p.split = split;
  p.n = n_chunks;
  p.keep = n_keep;
  p.nw = nw;
  // The longest plan for any width up to capacity(): nw times the busiest worker's items, at most
  // K * (chunks + nw) (columns) or K * chunks + 2 nw (members: two contiguous shares).
  const Index max_chunks = std::max((cap_ + chunk_ - 1) / chunk_, n_chunks);
  const auto bound = static_cast<std::size_t>(K_ * (max_chunks + nw) + 2 * nw);
  if (p.tasks.capacity() < bound) p.tasks.reserve(bound);
  // Kept and other chunks are shared out separately (the same members' share of each).
  const bool cols = split == WorkSplit::columns;
  owner_plan(
      K_ * n_chunks, nw,
      [&](Index item) {
        const Index k = item / n_chunks, c = item % n_chunks;
        if (cols) return static_cast<int>(c % nw);  // member by member, every nw-th chunk
        if (c < n_keep) return contiguous_owner(k * n_keep + c, K_ * n_keep, nw);
        const Index rest = n_chunks - n_keep;
        return contiguous_owner(k * rest + (c - n_keep), K_ * rest, nw);
      },
      p.tasks);
  return p.tasks;
}

template <class T>
const std::vector<Index>& Network<T>::row_plan(int nw) {
  if (row_plan_.nw == nw) return row_plan_.tasks;
  row_plan_.nw = nw;
  // Each layer's row blocks in member-major order (layer 0's fused rows are member-major).
  owner_plan(
      static_cast<Index>(row_tasks_.size()), nw,
      [&](Index item) {
        const RowTask& t = row_tasks_[static_cast<std::size_t>(item)];
        const Index rows = t.k < 0 ? K_ * out_[0] : out_[static_cast<std::size_t>(t.l)];
        const Index blocks = (rows + kRowBlock - 1) / kRowBlock;
        const Index b = t.r0 / kRowBlock;
        return t.k < 0 ? contiguous_owner(b, blocks, nw)
                       : contiguous_owner(t.k * blocks + b, K_ * blocks, nw);
      },
      row_plan_.tasks);
  return row_plan_.tasks;
}

template <class T>
void Network<T>::size_wt(int workers) {
  wt_.resize(static_cast<std::size_t>(workers));
  for (auto& b : wt_) b.assign(static_cast<std::size_t>(wt_off_.back()), T(0));
  wt_done_.assign(static_cast<std::size_t>(workers * (K_ + 1)), 0);
}

template <class T>
const T* Network<T>::wt(int w, Index l, Index k) noexcept {
  T* buf = wt_[static_cast<std::size_t>(w)].data();
  std::uint64_t& done = wt_done_[static_cast<std::size_t>(w * (K_ + 1) + (l == 0 ? K_ : k))];
  if (l == 0) {
    const Index rows = K_ * out_[0];
    if (done != call_)
      gemm::transpose(rows, in_[0], params_ + slot(0, 0).W, rows, buf + wt_off_[0], in_[0]);
    done = call_;
    return buf + wt_off_[0];
  }
  if (done != call_) {
    for (Index m = 1; m < L_; ++m) {
      const auto i = static_cast<std::size_t>(m);
      const Slot& s = slot(m, k);
      gemm::transpose(out_[i], in_[i], params_ + s.W, s.ldW,
                      buf + wt_off_[i] + k * in_[i] * out_[i], in_[i]);
    }
    done = call_;
  }
  const auto i = static_cast<std::size_t>(l);
  return buf + wt_off_[i] + k * in_[i] * out_[i];
}

template <class T>
void Network<T>::backward_member_chunk(int worker, Index k, Index j0, Index nc,
                                       View<const T> dy) noexcept {
  const bool ln = spec_.layer_norm;
  for (Index l = L_ - 1; l >= 1; --l) {
    const auto i = static_cast<std::size_t>(l);
    {
      View<const T> dz;
      if (l + 1 == L_) {
        dz = {dy.data + k * out_[i] + j0 * dy.ld, out_[i], nc, dy.ld};
      } else {
        dz = act(ln ? Ws::dz : Ws::d, l, k, j0, nc, worker);
      }
      // dL/dh of layer l - 1: with LayerNorm a temporary that stays in this core's cache (the
      // LayerNorm backward turns it into dz at once), otherwise the kept dz.
      const Index o = out_[i - 1];
      const View<T> dh =
          ln ? View<T>{bwd_scratch_.per_worker[static_cast<std::size_t>(worker)].data(), o, nc, o}
             : act(Ws::d, l - 1, k, j0, nc, worker);
      gemm::nn(in_[i], nc, out_[i], wt(worker, l, k), in_[i], dz.data, dz.ld, dh.data, dh.ld,
               gemm::Init::zero);
      const View<const T> h = act(Ws::h, l - 1, k, j0, nc, worker);
      if (ln) {
        const View<T> xh = act(Ws::zx, l - 1, k, j0, nc, worker);
        // With parameter gradients, also this chunk's share of the LayerNorm gain/bias gradients
        // (in the same pass over dY and xhat).
        T* part = nullptr;
        const Index rows = K_ * out_[i - 1];
        if (mode_ != GradMode::skip)
          part = ln_part_[i - 1].data() + (j0 / chunk_) * 2 * rows + k * out_[i - 1];
        layer_norm_tanh_backward<T>(dh, h, xh, rstd_[i - 1].data() + k * cap_ + j0,
                                    ln_gain(l - 1, k), act(Ws::dz, l - 1, k, j0, nc, worker), part,
                                    part ? part + rows : nullptr);
      } else {
        tanh_backward<T>(h, dh, dh);
      }
    }
  }
}

template <class T>
void Network<T>::input_grad_chunk(int worker, Index j0, Index nc) noexcept {
  const bool ln = spec_.layer_norm;
  {
    const Index rows = K_ * out_[0];
    const T* dz;
    Index ld;
    if (L_ == 1) {
      dz = dy_.data + j0 * dy_.ld;
      ld = dy_.ld;
    } else {
      dz = (ln ? dz_[0] : d_[0]).data() + j0 * rows;
      ld = rows;
    }
    gemm::nn(in_[0], nc, rows, wt(worker, 0, 0), in_[0], dz, ld, dx_.data + j0 * dx_.ld, dx_.ld,
             gemm::Init::zero);
  }
}

template <class T>
void Network<T>::param_cols(const RowTask& t, View<const T> dy, int share, GradMode mode) noexcept {
  const bool ln = spec_.layer_norm;
  const Index nc = dy.cols;
  const Index rb = t.r1 - t.r0;
  const auto i = static_cast<std::size_t>(t.l);
  const bool last = t.l + 1 == L_;
  View<const T> dz, x;
  View<T> dw;
  T* db;
  if (t.l == 0) {
    const Index rows = K_ * out_[0];
    if (last) {
      dz = {dy.data + t.r0, rb, nc, dy.ld};
    } else if (solo_ && !split_member_[static_cast<std::size_t>(t.r0 / out_[0])]) {
      // One-member mode: the block lies in one member's rows (solo_rows_), whose deltas are in
      // the share's one-member buffer.
      const Index o = out_[0];
      const auto s = static_cast<std::size_t>(share);
      dz = {(ln ? dz1_[s][0] : d1_[s][0]).data() + t.r0 % o, rb, nc, o};
    } else {
      dz = {(ln ? dz_[0] : d_[0]).data() + t.r0, rb, nc, rows};
    }
    x = {x_.data, in_[0], nc, x_.ld};
    dw = {grads_ + slot(0, 0).W + t.r0, rb, in_[0], rows};
    db = grads_ + slot(0, 0).b + t.r0;
  } else {
    if (last) {
      dz = {dy.data + t.k * out_[i] + t.r0, rb, nc, dy.ld};
    } else {
      const View<T> a = act(ln ? Ws::dz : Ws::d, t.l, t.k, 0, nc, share);
      dz = {a.data + t.r0, rb, nc, a.ld};
    }
    x = act(Ws::h, t.l - 1, t.k, 0, nc, share);
    const Slot& s = slot(t.l, t.k);
    dw = {grads_ + s.W + t.r0, rb, in_[i], s.ldW};
    db = grads_ + s.b + t.r0;
  }
  dense_backward_params<T>(dz, x, dw, db, mode);
}

template <class T>
void Network<T>::ln_param_sums(const RowTask& t, Index n_chunks, GradMode mode) noexcept {
  if (!spec_.layer_norm || t.l + 1 == L_ || mode == GradMode::skip) return;
  // LayerNorm gain/bias gradients: the per-chunk partial sums of backward_member_chunk, added in
  // chunk order. Rows: member k's block (layer >= 1) or the fused rows (layer 0).
  const auto i = static_cast<std::size_t>(t.l);
  const Index rb = t.r1 - t.r0;
  const Index rows = K_ * out_[i];
  const Index r0 = (t.k < 0 ? 0 : t.k * out_[i]) + t.r0;
  VectorMap<T> dbeta(grads_ + (t.k < 0 ? slot(0, 0).beta : slot(t.l, t.k).beta) + t.r0, rb);
  VectorMap<T> dgain(grads_ + (t.k < 0 ? slot(0, 0).gain : slot(t.l, t.k).gain) + t.r0, rb);
  if (mode == GradMode::overwrite) {
    dbeta.setZero();
    dgain.setZero();
  }
  const T* part = ln_part_[i].data();
  for (Index c = 0; c < n_chunks; ++c) {
    dbeta += ConstVectorMap<T>(part + c * 2 * rows + r0, rb);
    dgain += ConstVectorMap<T>(part + c * 2 * rows + rows + r0, rb);
  }
}

template <class T>
void Network<T>::param_task(const RowTask& t) noexcept {
  const Index B = dy_.cols;
  param_cols(t, dy_, 0, mode_);
  ln_param_sums(t, (B + chunk_ - 1) / chunk_, mode_);
}

template <class T>
int Network<T>::chunk_share(Index k, Index c) const noexcept {
  return shares_ <= 1 ? 0 : contiguous_owner(k * fwd_keep_ + c, K_ * fwd_keep_, shares_);
}

template <class T>
void Network<T>::solo_param_task(const RowTask& t, View<const T> dy) noexcept {
  const Index k = t.k < 0 ? t.r0 / out_[0] : t.k;
  // A whole member's activations are in its share's one-member buffers, a split member's in the
  // K-member ones (act()).
  param_cols(t, dy, chunk_share(k, 0), GradMode::overwrite);
  ln_param_sums(t, (dy.cols + chunk_ - 1) / chunk_, GradMode::overwrite);
}

template <class T>
bool Network<T>::members_shareable(Index cols, Index keep, int shares) const noexcept {
  return shares == 1 ||
         (shares > 1 && keep > 0 && keep % chunk_ == 0 && (cols == 2 * keep || cols == keep));
}

template <class T>
void Network<T>::begin_members(View<const T> X, Index keep, int shares) {
  if (shares < 1) throw std::invalid_argument("nn: begin_members needs at least one share");
  if (!members_shareable(X.cols, keep, shares))
    throw std::invalid_argument(
        "nn: begin_members with several shares needs whole kept chunks and X = [keep | keep] or "
        "[keep] columns (members_shareable)");
  start_forward(X, keep, shares, WorkSplit::members);
  const bool ln = spec_.layer_norm;
  if (solo_cap_ != cap_ || solo_sets_ < shares) {
    solo_cap_ = cap_;
    solo_sets_ = std::max(solo_sets_, shares);
    for (auto* sets : {&zx1_, &h1_, &d1_, &dz1_}) {
      sets->resize(static_cast<std::size_t>(solo_sets_));
      for (auto& set : *sets) set.assign(static_cast<std::size_t>(L_), Buffer());
    }
    for (int s = 0; s < solo_sets_; ++s) {
      const auto si = static_cast<std::size_t>(s);
      for (Index l = 0; l + 1 < L_; ++l) {
        const auto i = static_cast<std::size_t>(l);
        const auto n = static_cast<std::size_t>(out_[i] * cap_);
        h1_[si][i].assign(n, T(0));
        if (ln) {
          zx1_[si][i].assign(n, T(0));
          dz1_[si][i].assign(n, T(0));
        } else {
          d1_[si][i].assign(n, T(0));
        }
      }
    }
  }
  if (ln && L_ > 1) ensure_scratch(bwd_scratch_, shares, 1);
  if (static_cast<Index>(wt_.size()) < shares) size_wt(shares);
  keep_req_ = keep < 0 ? X.cols : std::min(keep, X.cols);
  // The plan: share s takes the (member, kept chunk) pairs [ceil(s N / n), ceil((s + 1) N / n))
  // of the N = K * kept chunks in member-major order (as forward's WorkSplit::members).
  if (plan_keep_ != fwd_keep_ || plan_chunk_ != chunk_ || shares_ != shares) {
    plan_keep_ = fwd_keep_;
    plan_chunk_ = chunk_;
    shares_ = shares;
    parts_.assign(static_cast<std::size_t>(shares), {});
    split_rows_.clear();
    split_member_.assign(static_cast<std::size_t>(K_), 0);
    for (Index k = 0; k < K_; ++k) {
      bool split = false;
      for (Index c = 0; c < fwd_keep_;) {
        const int s = chunk_share(k, c);
        Index e = c + 1;
        while (e < fwd_keep_ && chunk_share(k, e) == s) ++e;
        split = split || c > 0 || e < fwd_keep_;
        parts_[static_cast<std::size_t>(s)].push_back(
            {k, c, e, c * chunk_, std::min(keep_req_, e * chunk_), c == 0 && e == fwd_keep_});
        c = e;
      }
      if (split) {
        split_member_[static_cast<std::size_t>(k)] = 1;
        const auto& rows = solo_rows_[static_cast<std::size_t>(k)];
        split_rows_.insert(split_rows_.end(), rows.begin(), rows.end());
      }
    }
    solo_cursor_.assign(static_cast<std::size_t>(shares), 0);
    solo_forwarded_.assign(static_cast<std::size_t>(shares), 0);
  }
  for (auto& parts : parts_)  // the kept columns asked for (the chunks are the same)
    for (MemberPart& p : parts) p.j1 = std::min(keep_req_, p.c1 * chunk_);
  std::fill(solo_cursor_.begin(), solo_cursor_.end(), 0);
  std::fill(solo_forwarded_.begin(), solo_forwarded_.end(), 0);
  // The input for the parameter gradients, before any share runs (a share's layer-0 weight
  // gradients read every column).
  copy_input(0, kept_cols_);
  mode_ = GradMode::overwrite;
  want_dx_ = false;
  ++call_;  // the transposed weights are made afresh in this step
  solo_ = solo_fwd_ = true;
}

template <class T>
void Network<T>::forward_part(int share, const MemberPart& p) {
  const auto s = static_cast<std::size_t>(share);
  if (!solo_ || share < 0 || share >= shares_ || solo_forwarded_[s] ||
      solo_cursor_[s] >= static_cast<Index>(parts_[s].size()))
    throw std::logic_error(
        "nn: forward_part out of order (begin_members, then each part of the share in turn)");
  const MemberPart& q = parts_[s][static_cast<std::size_t>(solo_cursor_[s])];
  if (p.k != q.k || p.c0 != q.c0 || p.c1 != q.c1)
    throw std::logic_error("nn: forward_part: not the share's next part (member_parts order)");
  // The columns without kept activations first: the kept ones are then the most recent writes
  // when the backward reads them, last chunk first. One share: every bootstrap chunk; several:
  // those that pair with the part's kept chunks (keep + j, members_shareable).
  const Index chunk = chunk_;
  auto run = [&](Index c) {
    const Index j0 = c * chunk, nc = std::min(chunk, fwd_cols_ - j0);
    forward_member_chunk(share, q.k, j0, nc, c < fwd_keep_);
  };
  if (shares_ == 1) {
    for (Index c = fwd_keep_; c < fwd_chunks_; ++c) run(c);
  } else if (fwd_chunks_ > fwd_keep_) {
    for (Index c = fwd_keep_ + q.c0; c < fwd_keep_ + q.c1; ++c) run(c);
  }
  for (Index c = q.c0; c < q.c1; ++c) run(c);
  solo_forwarded_[s] = 1;
}

template <class T>
void Network<T>::backward_part(int share, const MemberPart& p, View<const T> dY) {
  const auto s = static_cast<std::size_t>(share);
  if (!solo_ || share < 0 || share >= shares_ || !solo_forwarded_[s])
    throw std::logic_error("nn: backward_part out of order (forward_part first)");
  const MemberPart& q = parts_[s][static_cast<std::size_t>(solo_cursor_[s])];
  if (p.k != q.k || p.c0 != q.c0 || p.c1 != q.c1)
    throw std::logic_error("nn: backward_part: not the part forward_part ran");
  if (dY.rows != K_ * out_.back() || dY.cols > kept_cols_ || dY.cols < 1 ||
      (shares_ > 1 && dY.cols != kept_cols_))
    throw std::invalid_argument("nn: backward gradient does not match the last forward");
  const Index chunk = chunk_;
  const Index c1 = std::min(q.c1, (dY.cols + chunk - 1) / chunk);
  if (L_ > 1)
    for (Index c = c1 - 1; c >= q.c0; --c) {
      const Index j0 = c * chunk;
      backward_member_chunk(share, q.k, j0, std::min(chunk, dY.cols - j0), dY);
    }
  if (q.whole)
    for (const RowTask& t : solo_rows_[static_cast<std::size_t>(q.k)]) solo_param_task(t, dY);
  solo_forwarded_[s] = 0;
  ++solo_cursor_[s];
}

template <class T>
void Network<T>::end_members(View<const T> dY, ThreadPool* pool) {
  if (!solo_) throw std::logic_error("nn: end_members without begin_members");
  for (int s = 0; s < shares_; ++s)
    if (solo_cursor_[static_cast<std::size_t>(s)] !=
        static_cast<Index>(parts_[static_cast<std::size_t>(s)].size()))
      throw std::logic_error("nn: end_members before every part's backward_part");
  if (dY.rows != K_ * out_.back() || dY.cols > kept_cols_ || dY.cols < 1)
    throw std::invalid_argument("nn: backward gradient does not match the last forward");
  parallel_for(pool, static_cast<Index>(split_rows_.size()), [&](Index t, int) {
    solo_param_task(split_rows_[static_cast<std::size_t>(t)], dY);
  });
  solo_ = false;
}

template <class T>
View<const T> Network<T>::forward_one(Index k) {
  if (!solo_ || shares_ != 1 || solo_cursor_[0] != k)
    throw std::logic_error(
        "nn: forward_one out of order (begin_members, then each member in turn)");
  forward_part(0, parts_[0][static_cast<std::size_t>(k)]);
  const Index rows = K_ * out_.back();
  return {y_.data() + k * out_.back(), out_.back(), fwd_cols_, rows};
}

template <class T>
void Network<T>::backward_one(Index k, View<const T> dY) {
  if (!solo_ || shares_ != 1 || solo_cursor_[0] != k || !solo_forwarded_[0])
    throw std::logic_error("nn: backward_one out of order (forward_one(k) first)");
  backward_part(0, parts_[0][static_cast<std::size_t>(k)], dY);
  if (k + 1 == K_) end_members(dY, nullptr);
}

template <class T>
void Network<T>::copy_member_to(Index k, Network& single, bool grads) const noexcept {
  for (Index l = 0; l < L_; ++l) {
    const View<T> src = weight(l, k, grads);
    const View<T> dst = single.weight(l, 0, grads);
    for (Index j = 0; j < src.cols; ++j)
      for (Index r = 0; r < src.rows; ++r) dst(r, j) = src(r, j);
    const Index n = out_[static_cast<std::size_t>(l)];
    std::copy_n(bias(l, k, grads), n, single.bias(l, 0, grads));
    if (ln_gain(l, k)) {
      std::copy_n(ln_gain(l, k, grads), n, single.ln_gain(l, 0, grads));
      std::copy_n(ln_bias(l, k, grads), n, single.ln_bias(l, 0, grads));
    }
  }
}

template <class T>
void Network<T>::copy_member_from(Index k, const Network& single) noexcept {
  for (Index l = 0; l < L_; ++l) {
    const View<T> src = single.weight(l, 0);
    const View<T> dst = weight(l, k);
    for (Index j = 0; j < src.cols; ++j)
      for (Index r = 0; r < src.rows; ++r) dst(r, j) = src(r, j);
    const Index n = out_[static_cast<std::size_t>(l)];
    std::copy_n(single.bias(l, 0), n, bias(l, k));
    if (ln_gain(l, k)) {
      std::copy_n(single.ln_gain(l, 0), n, ln_gain(l, k));
      std::copy_n(single.ln_bias(l, 0), n, ln_bias(l, k));
    }
  }
}

template class Network<float>;
template class Network<double>;

}  // namespace onsac::nn::detail
