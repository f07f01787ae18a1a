#include <onsac/nn/dense.hpp>
#include <onsac/nn/layer_norm.hpp>

#include <cmath>

namespace onsac::nn {

namespace {

// Normalises one column in place-compatible fashion; returns rstd.
template <class T>
inline T normalise_column(const T* z, Index n, T eps, T* xhat) noexcept {
  const auto zc = ConstVectorMap<T>(z, n).array();
  const T mean = zc.sum() / T(n);
  auto x = VectorMap<T>(xhat, n).array();
  x = zc - mean;  // safe when xhat == z: elementwise
  const T var = x.square().sum() / T(n);
  const T r = T(1) / std::sqrt(var + eps);
  x *= r;
  return r;
}

template <class T>
inline void backward_column(const T* dy, const T* xhat, T rstd, const T* gain, Index n,
                            T* dz) noexcept {
  const auto g = ConstVectorMap<T>(gain, n).array();
  const auto d = ConstVectorMap<T>(dy, n).array();
  const auto x = ConstVectorMap<T>(xhat, n).array();
  const T m1 = (g * d).sum() / T(n);
  const T m2 = (g * d * x).sum() / T(n);
  VectorMap<T>(dz, n).array() = rstd * ((g * d - m1) - x * m2);
}

}  // namespace

template <class T>
void layer_norm_forward(View<const T> Z, const T* gain, const T* bias, T eps, View<T> xhat, T* rstd,
                        View<T> Y) noexcept {
  const Index n = Z.rows;
  const auto g = ConstVectorMap<T>(gain, n).array();
  const auto b = ConstVectorMap<T>(bias, n).array();
  for (Index j = 0; j < Z.cols; ++j) {
    rstd[j] = normalise_column(Z.col(j), n, eps, xhat.col(j));
    VectorMap<T>(Y.col(j), n).array() = g * ConstVectorMap<T>(xhat.col(j), n).array() + b;
  }
}

template <class T>
void layer_norm_backward_input(View<const T> dY, View<const T> xhat, const T* rstd, const T* gain,
                               View<T> dZ) noexcept {
  for (Index j = 0; j < dY.cols; ++j)
    backward_column(dY.col(j), xhat.col(j), rstd[j], gain, dY.rows, dZ.col(j));
}

template <class T>
void layer_norm_backward_params(View<const T> dY, View<const T> xhat, T* dgain, T* dbias,
                                GradMode mode) noexcept {
  row_dot(dY, xhat, dgain, mode);
  row_sum(dY, dbias, mode);
}

template <class T>
void layer_norm_tanh_forward(View<T> Zx, const T* gain, const T* bias, T eps, T* rstd,
                             View<T> H) noexcept {
  const Index n = Zx.rows;
  const auto g = ConstVectorMap<T>(gain, n).array();
  const auto b = ConstVectorMap<T>(bias, n).array();
  for (Index j = 0; j < Zx.cols; ++j) {
    rstd[j] = normalise_column(Zx.col(j), n, eps, Zx.col(j));
    VectorMap<T>(H.col(j), n).array() = (g * ConstVectorMap<T>(Zx.col(j), n).array() + b).tanh();
  }
}

template <class T>
void layer_norm_tanh_backward(View<T> D, View<const T> H, View<const T> xhat, const T* rstd,
                              const T* gain, View<T> dZ) noexcept {
  const Index n = D.rows;
  for (Index j = 0; j < D.cols; ++j) {
    const auto h = ConstVectorMap<T>(H.col(j), n).array();
    auto d = VectorMap<T>(D.col(j), n).array();
    d = d * (T(1) - h * h);
    backward_column(D.col(j), xhat.col(j), rstd[j], gain, n, dZ.col(j));
  }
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
