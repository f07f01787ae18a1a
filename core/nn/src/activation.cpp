#include <onsac/nn/activation.hpp>

#include "simd.hpp"

namespace onsac::nn {

template <class T>
void tanh_forward(View<const T> Z, View<T> H) noexcept {
#if ONSAC_NN_AVX512
  using S = simd::Simd<T>;
  for (Index j = 0; j < Z.cols; ++j) {
    const T* z = Z.col(j);
    T* h = H.col(j);
    Index i = 0;
    for (; i + S::W <= Z.rows; i += S::W) S::store(h + i, S::tanh(S::load(z + i)));
    if (i < Z.rows) {
      const auto mk = S::mask(Z.rows - i);  // masked only in the tail (masked stores are slow)
      S::store(h + i, S::tanh(S::load(z + i, mk)), mk);
    }
  }
#else
  for (Index j = 0; j < Z.cols; ++j)
    VectorMap<T>(H.col(j), Z.rows).array() = ConstVectorMap<T>(Z.col(j), Z.rows).array().tanh();
#endif
}

template <class T>
void tanh_backward(View<const T> H, View<const T> dH, View<T> dZ) noexcept {
  for (Index j = 0; j < H.cols; ++j) {
    const auto h = ConstVectorMap<T>(H.col(j), H.rows).array();
    VectorMap<T>(dZ.col(j), H.rows).array() =
        ConstVectorMap<T>(dH.col(j), H.rows).array() * (T(1) - h * h);
  }
}

template void tanh_forward<float>(View<const float>, View<float>) noexcept;
template void tanh_forward<double>(View<const double>, View<double>) noexcept;
template void tanh_backward<float>(View<const float>, View<const float>, View<float>) noexcept;
template void tanh_backward<double>(View<const double>, View<const double>, View<double>) noexcept;

}  // namespace onsac::nn
