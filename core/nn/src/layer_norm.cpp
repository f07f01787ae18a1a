#include <onsac/nn/dense.hpp>
#include <onsac/nn/layer_norm.hpp>

#include "simd.hpp"

#include <cmath>

namespace onsac::nn {

namespace {

#if ONSAC_NN_AVX512

using simd::Simd;

// mean and 1 / sqrt(var + eps) of one column (two passes: mean, then squared deviations).
template <class T>
inline T column_rstd(const T* z, Index n, T eps, T& mean) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  V s0 = S::zero(), s1 = S::zero();
  Index i = 0;
  for (; i + 2 * W <= n; i += 2 * W) {
    s0 = S::add(s0, S::load(z + i));
    s1 = S::add(s1, S::load(z + i + W));
  }
  for (; i + W <= n; i += W) s0 = S::add(s0, S::load(z + i));
  if (i < n) s1 = S::add(s1, S::load(z + i, S::mask(n - i)));
  mean = S::sum(S::add(s0, s1)) / T(n);
  const V m = S::set1(mean);
  s0 = S::zero();
  s1 = S::zero();
  for (i = 0; i + 2 * W <= n; i += 2 * W) {
    const V d0 = S::sub(S::load(z + i), m), d1 = S::sub(S::load(z + i + W), m);
    s0 = S::fma(d0, d0, s0);
    s1 = S::fma(d1, d1, s1);
  }
  for (; i + W <= n; i += W) {
    const V d = S::sub(S::load(z + i), m);
    s0 = S::fma(d, d, s0);
  }
  if (i < n) {
    const auto mk = S::mask(n - i);
    const V d = S::sub(S::load(z + i, mk), m, mk);
    s1 = S::fma(d, d, s1);
  }
  const T var = S::sum(S::add(s0, s1)) / T(n);
  return T(1) / std::sqrt(var + eps);
}

// xhat = (z - mean) * rstd (may overwrite z); y = gain * xhat + bias, then tanh when kTanh.
template <class T, bool kTanh>
inline T forward_column(const T* z, const T* gain, const T* bias, Index n, T eps, T* xhat,
                        T* y) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  T mean;
  const T r = column_rstd(z, n, eps, mean);
  const V m = S::set1(mean), rv = S::set1(r);
  // Full vectors use plain loads and stores (masked stores are slow on AMD); the tail is masked.
  auto step = [&](Index i, auto mk, auto load, auto store) {
    const V x = S::mul(S::sub(load(z + i, mk), m), rv);
    V out = S::fma(load(gain + i, mk), x, load(bias + i, mk));
    if constexpr (kTanh) out = S::tanh(out);
    store(xhat + i, x, mk);
    store(y + i, out, mk);
  };
  Index i = 0;
  for (; i + W <= n; i += W)
    step(
        i, 0, [](const T* p, int) { return S::load(p); }, [](T* p, V v, int) { S::store(p, v); });
  if (i < n)
    step(
        i, S::mask(n - i), [](const T* p, auto k) { return S::load(p, k); },
        [](T* p, V v, auto k) { S::store(p, v, k); });
  return r;
}

// With kTanh, d holds dL/dh on entry and becomes dL/dy = dL/dh * (1 - h^2). Then
// dz = rstd * (g*d - mean(g*d) - xhat * mean(g*d*xhat)).
template <class T, bool kTanh>
inline void backward_column(T* d, const T* h, const T* xhat, T rstd, const T* gain, Index n,
                            T* dz) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  const V one = S::set1(T(1));
  V s1 = S::zero(), s2 = S::zero();
  auto pass1 = [&](Index i, auto mk, auto load, auto store) {
    V dv = load(d + i, mk);
    if constexpr (kTanh) {
      const V hv = load(h + i, mk);
      dv = S::mul(dv, S::sub(one, S::mul(hv, hv)));
      store(d + i, dv, mk);
    }
    const V gd = S::mul(load(gain + i, mk), dv);
    s1 = S::add(s1, gd);
    s2 = S::fma(gd, load(xhat + i, mk), s2);
  };
  const auto load_full = [](const T* p, int) { return S::load(p); };
  const auto store_full = [](T* p, V v, int) { S::store(p, v); };
  const auto load_tail = [](const T* p, typename S::Mask k) { return S::load(p, k); };
  const auto store_tail = [](T* p, V v, typename S::Mask k) { S::store(p, v, k); };
  Index i = 0;
  for (; i + W <= n; i += W) pass1(i, 0, load_full, store_full);
  if (i < n) pass1(i, S::mask(n - i), load_tail, store_tail);
  const V m1 = S::set1(S::sum(s1) / T(n)), m2 = S::set1(S::sum(s2) / T(n)), rv = S::set1(rstd);
  auto pass2 = [&](Index i, auto mk, auto load, auto store) {
    const V gd = S::mul(load(gain + i, mk), load(d + i, mk));
    const V v = S::sub(S::sub(gd, m1), S::mul(load(xhat + i, mk), m2));
    store(dz + i, S::mul(rv, v), mk);
  };
  for (i = 0; i + W <= n; i += W) pass2(i, 0, load_full, store_full);
  if (i < n) pass2(i, S::mask(n - i), load_tail, store_tail);
}

#else  // portable Eigen-expression versions (same formulas)

template <class T, bool kTanh>
inline T forward_column(const T* z, const T* gain, const T* bias, Index n, T eps, T* xhat,
                        T* y) noexcept {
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

#endif

}  // namespace

template <class T>
void layer_norm_forward(View<const T> Z, const T* gain, const T* bias, T eps, View<T> xhat, T* rstd,
                        View<T> Y) noexcept {
  for (Index j = 0; j < Z.cols; ++j)
    rstd[j] = forward_column<T, false>(Z.col(j), gain, bias, Z.rows, eps, xhat.col(j), Y.col(j));
}

template <class T>
void layer_norm_backward_input(View<const T> dY, View<const T> xhat, const T* rstd, const T* gain,
                               View<T> dZ) noexcept {
  for (Index j = 0; j < dY.cols; ++j)
    backward_column<T, false>(const_cast<T*>(dY.col(j)), nullptr, xhat.col(j), rstd[j], gain,
                              dY.rows, dZ.col(j));
}

template <class T>
void layer_norm_backward_params(View<const T> dY, View<const T> xhat, T* dgain, T* dbias,
                                GradMode mode) noexcept {
  row_sum_and_dot(dY, xhat, dbias, dgain, mode);
}

template <class T>
void layer_norm_tanh_forward(View<T> Zx, const T* gain, const T* bias, T eps, T* rstd,
                             View<T> H) noexcept {
  for (Index j = 0; j < Zx.cols; ++j)
    rstd[j] = forward_column<T, true>(Zx.col(j), gain, bias, Zx.rows, eps, Zx.col(j), H.col(j));
}

template <class T>
void layer_norm_tanh_backward(View<T> D, View<const T> H, View<const T> xhat, const T* rstd,
                              const T* gain, View<T> dZ) noexcept {
  for (Index j = 0; j < D.cols; ++j)
    backward_column<T, true>(D.col(j), H.col(j), xhat.col(j), rstd[j], gain, D.rows, dZ.col(j));
}

#define ONSAC_NN_INSTANTIATE(T)                                                                   \
  template void layer_norm_forward<T>(View<const T>, const T*, const T*, T, View<T>, T*,          \
                                      View<T>) noexcept;                                          \
  template void layer_norm_backward_input<T>(View<const T>, View<const T>, const T*, const T*,    \
                                             View<T>) noexcept;                                   \
  template void layer_norm_backward_params<T>(View<const T>, View<const T>, T*, T*,               \
                                              GradMode) noexcept;                                 \
  template void layer_norm_tanh_forward<T>(View<T>, const T*, const T*, T, T*, View<T>) noexcept; \
  template void layer_norm_tanh_backward<T>(View<T>, View<const T>, View<const T>, const T*,      \
                                            const T*, View<T>) noexcept;
ONSAC_NN_INSTANTIATE(float)
ONSAC_NN_INSTANTIATE(double)
#undef ONSAC_NN_INSTANTIATE

}  // namespace onsac::nn
