#include <onsac/nn/dense.hpp>
#include <onsac/nn/layer_norm.hpp>

#include "simd.hpp"

#include <algorithm>
#include <cmath>

namespace onsac::nn {

namespace {

#if ONSAC_NN_AVX512

using simd::Simd;

// mean and 1 / sqrt(var + eps) of G columns (two passes: mean, then squared deviations). The G
// columns are interleaved only to overlap their dependency chains; every column gets exactly the
// operations of G = 1, so results do not depend on the grouping.
template <class T, int G>
inline void columns_rstd(const T* const* z, Index n, T eps, T* mean, T* rstd) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  V s0[G], s1[G];
  for (int g = 0; g < G; ++g) s0[g] = s1[g] = S::zero();
  Index i = 0;
  for (; i + 2 * W <= n; i += 2 * W)
    for (int g = 0; g < G; ++g) {
      s0[g] = S::add(s0[g], S::load(z[g] + i));
      s1[g] = S::add(s1[g], S::load(z[g] + i + W));
    }
  for (; i + W <= n; i += W)
    for (int g = 0; g < G; ++g) s0[g] = S::add(s0[g], S::load(z[g] + i));
  const Index tail = i;
  if (tail < n)
    for (int g = 0; g < G; ++g) s1[g] = S::add(s1[g], S::load(z[g] + tail, S::mask(n - tail)));
  V m[G];
  for (int g = 0; g < G; ++g) {
    mean[g] = S::sum(S::add(s0[g], s1[g])) / T(n);
    m[g] = S::set1(mean[g]);
    s0[g] = s1[g] = S::zero();
  }
  for (i = 0; i + 2 * W <= n; i += 2 * W)
    for (int g = 0; g < G; ++g) {
      const V d0 = S::sub(S::load(z[g] + i), m[g]), d1 = S::sub(S::load(z[g] + i + W), m[g]);
      s0[g] = S::fma(d0, d0, s0[g]);
      s1[g] = S::fma(d1, d1, s1[g]);
    }
  for (; i + W <= n; i += W)
    for (int g = 0; g < G; ++g) {
      const V d = S::sub(S::load(z[g] + i), m[g]);
      s0[g] = S::fma(d, d, s0[g]);
    }
  if (tail < n) {
    const auto mk = S::mask(n - tail);
    for (int g = 0; g < G; ++g) {
      const V d = S::sub(S::load(z[g] + tail, mk), m[g], mk);
      s1[g] = S::fma(d, d, s1[g]);
    }
  }
  for (int g = 0; g < G; ++g) {
    const T var = S::sum(S::add(s0[g], s1[g])) / T(n);
    rstd[g] = T(1) / std::sqrt(var + eps);
  }
}

// xhat = (z - mean) * rstd (may overwrite z; stored only when kXhat); y = gain * xhat + bias, then
// tanh when kTanh. pfw (may be null): a column to prefetch for writing along the way (the output
// column G ahead). Four vectors at a time, each vector's operations in the order of one: the tanh's
// long dependency chains (a degree-13 polynomial and a division) then overlap, which the
// out-of-order window does not achieve one vector at a time.
template <class T, bool kTanh, bool kXhat>
inline void normalise_column(const T* z, const T* gain, const T* bias, Index n, T mean, T r,
                             T* xhat, T* y, const T* pfw) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  constexpr int U = 4;
  const V m = S::set1(mean), rv = S::set1(r);
  Index i = 0;
  for (; i + U * W <= n; i += U * W) {
    V x[U], out[U];
    for (int u = 0; u < U; ++u) {
      if (pfw) simd::prefetch_write(pfw + i + u * W);
      x[u] = S::mul(S::sub(S::load(z + i + u * W), m), rv);
      out[u] = S::fma(S::load(gain + i + u * W), x[u], S::load(bias + i + u * W));
    }
    if constexpr (kTanh) {
      for (int u = 0; u < U; ++u) out[u] = S::tanh(out[u]);
    }
    for (int u = 0; u < U; ++u) {
      if constexpr (kXhat) S::store(xhat + i + u * W, x[u]);
      S::store(y + i + u * W, out[u]);
    }
  }
  // Full vectors use plain loads and stores (masked stores are slow on AMD); the tail is masked.
  auto step = [&](Index i1, auto mk, auto load, auto store) {
    if (pfw) simd::prefetch_write(pfw + i1);
    const V x = S::mul(S::sub(load(z + i1, mk), m), rv);
    V out = S::fma(load(gain + i1, mk), x, load(bias + i1, mk));
    if constexpr (kTanh) out = S::tanh(out);
    if constexpr (kXhat) store(xhat + i1, x, mk);
    store(y + i1, out, mk);
  };
  for (; i + W <= n; i += W)
    step(
        i, 0, [](const T* p, int) { return S::load(p); }, [](T* p, V v, int) { S::store(p, v); });
  if (i < n)
    step(
        i, S::mask(n - i), [](const T* p, auto k) { return S::load(p, k); },
        [](T* p, V v, auto k) { S::store(p, v, k); });
}

// Columns [0, cols) of Z: statistics four columns at a time, then the normalisation per column.
template <class T, bool kTanh, bool kXhat = true>
inline void forward_columns(View<const T> Z, const T* gain, const T* bias, T eps, View<T> xhat,
                            T* rstd, View<T> Y) noexcept {
  constexpr int G = 4;
  Index j = 0;
  for (; j + G <= Z.cols; j += G) {
    const T* z[G];
    T mean[G], r[G];
    for (int g = 0; g < G; ++g) z[g] = Z.col(j + g);
    columns_rstd<T, G>(z, Z.rows, eps, mean, r);
    // The next group's output columns are prefetched for writing while this group is normalised:
    // the kept activations are megabytes, so H's lines come from L3 (with the backward's prefetch:
    // 1.4 % of the critic step, docs/performance.md).
    const bool pf = j + 2 * G <= Z.cols;
    for (int g = 0; g < G; ++g) {
      rstd[j + g] = r[g];
      normalise_column<T, kTanh, kXhat>(z[g], gain, bias, Z.rows, mean[g], r[g], xhat.col(j + g),
                                        Y.col(j + g), pf ? Y.col(j + G + g) : nullptr);
    }
  }
  for (; j < Z.cols; ++j) {
    const T* z = Z.col(j);
    T mean, r;
    columns_rstd<T, 1>(&z, Z.rows, eps, &mean, &r);
    rstd[j] = r;
    normalise_column<T, kTanh, kXhat>(z, gain, bias, Z.rows, mean, r, xhat.col(j), Y.col(j),
                                      nullptr);
  }
}

// With kTanh, d holds dL/dh on entry and becomes dL/dy = dL/dh * (1 - h^2). Then
// dz = rstd * (g*d - mean(g*d) - xhat * mean(g*d*xhat)). G columns are interleaved in the first
// pass (its two sums are dependency chains) with exactly the per-column operations of G = 1.
// kPart: also psum += dL/dy, pdot += dL/dy * xhat per row, the G columns in order (the
// LayerNorm bias and gain gradients of these columns; the operations of row_sum_and_dot).
template <class T, bool kTanh, bool kPart, int G>
inline void backward_group(T* const* d, const T* const* h, const T* const* xhat, const T* rstd,
                           const T* gain, Index n, T* const* dz, T* psum, T* pdot,
                           const T* const* pf, int npf) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  const V one = S::set1(T(1));
  V s1[G], s2[G];
  for (int g = 0; g < G; ++g) s1[g] = s2[g] = S::zero();
  auto pass1 = [&](Index i, auto mk, auto load, auto store) {
    for (int q = 0; q < npf; ++q) simd::prefetch(pf[q] + i);
    const V gv = load(gain + i, mk);
    V ps, pd;
    if constexpr (kPart) {
      ps = load(psum + i, mk);
      pd = load(pdot + i, mk);
    }
    for (int g = 0; g < G; ++g) {
      V dv = load(d[g] + i, mk);
      if constexpr (kTanh) {
        const V hv = load(h[g] + i, mk);
        dv = S::mul(dv, S::sub(one, S::mul(hv, hv)));
        store(d[g] + i, dv, mk);
      }
      const V xv = load(xhat[g] + i, mk);
      if constexpr (kPart) {
        ps = S::add(ps, dv);
        pd = S::add(pd, S::mul(dv, xv));
      }
      const V gd = S::mul(gv, dv);
      s1[g] = S::add(s1[g], gd);
      s2[g] = S::fma(gd, xv, s2[g]);
    }
    if constexpr (kPart) {
      store(psum + i, ps, mk);
      store(pdot + i, pd, mk);
    }
  };
  const auto load_full = [](const T* p, int) { return S::load(p); };
  const auto store_full = [](T* p, V v, int) { S::store(p, v); };
  const auto load_tail = [](const T* p, typename S::Mask k) { return S::load(p, k); };
  const auto store_tail = [](T* p, V v, typename S::Mask k) { S::store(p, v, k); };
  Index i = 0;
  for (; i + W <= n; i += W) pass1(i, 0, load_full, store_full);
  if (i < n) pass1(i, S::mask(n - i), load_tail, store_tail);
  for (int g = 0; g < G; ++g) {
    const V m1 = S::set1(S::sum(s1[g]) / T(n)), m2 = S::set1(S::sum(s2[g]) / T(n));
    const V rv = S::set1(rstd[g]);
    auto pass2 = [&](Index i2, auto mk, auto load, auto store) {
      const V gd = S::mul(load(gain + i2, mk), load(d[g] + i2, mk));
      const V v = S::sub(S::sub(gd, m1), S::mul(load(xhat[g] + i2, mk), m2));
      store(dz[g] + i2, S::mul(rv, v), mk);
    };
    for (i = 0; i + W <= n; i += W) pass2(i, 0, load_full, store_full);
    if (i < n) pass2(i, S::mask(n - i), load_tail, store_tail);
  }
}

template <class T, bool kTanh, bool kPart>
inline void backward_columns(View<T> D, View<const T> H, View<const T> xhat, const T* rstd,
                             const T* gain, View<T> dZ, T* psum, T* pdot) noexcept {
  constexpr int G = 4;
  if constexpr (kPart) {
    std::fill_n(psum, D.rows, T(0));
    std::fill_n(pdot, D.rows, T(0));
  }
  Index j = 0;
  for (; j + G <= D.cols; j += G) {
    T* d[G];
    T* dz[G];
    const T* h[G];
    const T* x[G];
    // The next group's xhat and h columns (written by the forward, megabytes earlier: in L3)
    // are prefetched during this group's first pass.
    const T* pf[2 * G];
    int npf = 0;
    if (j + 2 * G <= D.cols) {
      for (int g = 0; g < G; ++g) {
        pf[npf++] = xhat.col(j + G + g);
        if (kTanh) pf[npf++] = H.col(j + G + g);
      }
    }
    for (int g = 0; g < G; ++g) {
      d[g] = D.col(j + g);
      dz[g] = dZ.col(j + g);
      h[g] = kTanh ? H.col(j + g) : nullptr;
      x[g] = xhat.col(j + g);
    }
    backward_group<T, kTanh, kPart, G>(d, h, x, rstd + j, gain, D.rows, dz, psum, pdot, pf, npf);
  }
  for (; j < D.cols; ++j) {
    T* d = D.col(j);
    T* dz = dZ.col(j);
    const T* h = kTanh ? H.col(j) : nullptr;
    const T* x = xhat.col(j);
    backward_group<T, kTanh, kPart, 1>(&d, &h, &x, rstd + j, gain, D.rows, &dz, psum, pdot, nullptr,
                                       0);
  }
}

#else  // portable Eigen-expression versions (same formulas)

template <class T, bool kTanh>
inline T forward_column(const T* z, const T* gain, const T* bias, Index n, T eps, T* xhat,
                        T* y) noexcept {  // (xhat is always stored here)
  const auto zc = ConstVectorMap<T>(z, n).array();
  const T mean = zc.sum() / T(n);
  const T var = (zc - mean).square().sum() / T(n);
  const T r = T(1) / std::sqrt(var + eps);
  auto x = VectorMap<T>(xhat, n).array();
  x = (zc - mean) * r;
  auto out = VectorMap<T>(y, n).array();
  out = ConstVectorMap<T>(gain, n).array() * x + ConstVectorMap<T>(bias, n).array();
  if constexpr (kTanh) out = out.tanh();
  return r;
}

template <class T, bool kTanh, bool kXhat = true>
inline void forward_columns(View<const T> Z, const T* gain, const T* bias, T eps, View<T> xhat,
                            T* rstd, View<T> Y) noexcept {
  for (Index j = 0; j < Z.cols; ++j)
    rstd[j] = forward_column<T, kTanh>(Z.col(j), gain, bias, Z.rows, eps, xhat.col(j), Y.col(j));
}

template <class T, bool kTanh>
inline void backward_column(T* d_in, const T* h_in, const T* xhat, T rstd, const T* gain, Index n,
                            T* dz) noexcept {
  auto d = VectorMap<T>(d_in, n).array();
  if constexpr (kTanh) {
    const auto h = ConstVectorMap<T>(h_in, n).array();
    d = d * (T(1) - h * h);
  }
  const auto g = ConstVectorMap<T>(gain, n).array();
  const auto x = ConstVectorMap<T>(xhat, n).array();
  const T m1 = (g * d).sum() / T(n);
  const T m2 = (g * d * x).sum() / T(n);
  VectorMap<T>(dz, n).array() = rstd * ((g * d - m1) - x * m2);
}

template <class T, bool kTanh, bool kPart>
inline void backward_columns(View<T> D, View<const T> H, View<const T> xhat, const T* rstd,
                             const T* gain, View<T> dZ, T* psum, T* pdot) noexcept {
  for (Index j = 0; j < D.cols; ++j)
    backward_column<T, kTanh>(D.col(j), kTanh ? H.col(j) : nullptr, xhat.col(j), rstd[j], gain,
                              D.rows, dZ.col(j));
  if constexpr (kPart) row_sum_and_dot<T>(D, xhat, psum, pdot, GradMode::overwrite);
}

#endif

}  // namespace

template <class T>
void layer_norm_forward(View<const T> Z, const T* gain, const T* bias, T eps, View<T> xhat, T* rstd,
                        View<T> Y) noexcept {
  forward_columns<T, false>(Z, gain, bias, eps, xhat, rstd, Y);
}

template <class T>
void layer_norm_backward_input(View<const T> dY, View<const T> xhat, const T* rstd, const T* gain,
                               View<T> dZ) noexcept {
  // Without the tanh step the first pass only reads dY.
  const View<T> d{const_cast<T*>(dY.data), dY.rows, dY.cols, dY.ld};
  backward_columns<T, false, false>(d, View<const T>{}, xhat, rstd, gain, dZ, nullptr, nullptr);
}

template <class T>
void layer_norm_backward_params(View<const T> dY, View<const T> xhat, T* dgain, T* dbias,
                                GradMode mode) noexcept {
  row_sum_and_dot(dY, xhat, dbias, dgain, mode);
}

template <class T>
void layer_norm_tanh_forward(View<T> Zx, const T* gain, const T* bias, T eps, T* rstd, View<T> H,
                             bool keep_xhat) noexcept {
  if (keep_xhat)
    forward_columns<T, true, true>(Zx, gain, bias, eps, Zx, rstd, H);
  else
    forward_columns<T, true, false>(Zx, gain, bias, eps, Zx, rstd, H);
}

template <class T>
void layer_norm_tanh_backward(View<T> D, View<const T> H, View<const T> xhat, const T* rstd,
                              const T* gain, View<T> dZ, T* dbias, T* dgain) noexcept {
  if (dbias)
    backward_columns<T, true, true>(D, H, xhat, rstd, gain, dZ, dbias, dgain);
  else
    backward_columns<T, true, false>(D, H, xhat, rstd, gain, dZ, nullptr, nullptr);
}

#define ONSAC_NN_INSTANTIATE(T)                                                                \
  template void layer_norm_forward<T>(View<const T>, const T*, const T*, T, View<T>, T*,       \
                                      View<T>) noexcept;                                       \
  template void layer_norm_backward_input<T>(View<const T>, View<const T>, const T*, const T*, \
                                             View<T>) noexcept;                                \
  template void layer_norm_backward_params<T>(View<const T>, View<const T>, T*, T*,            \
                                              GradMode) noexcept;                              \
  template void layer_norm_tanh_forward<T>(View<T>, const T*, const T*, T, T*, View<T>,        \
                                           bool) noexcept;                                     \
  template void layer_norm_tanh_backward<T>(View<T>, View<const T>, View<const T>, const T*,   \
                                            const T*, View<T>, T*, T*) noexcept;
ONSAC_NN_INSTANTIATE(float)
ONSAC_NN_INSTANTIATE(double)
#undef ONSAC_NN_INSTANTIATE

}  // namespace onsac::nn
