#include <onsac/nn/activation.hpp>

namespace onsac::nn {

template <class T>
void tanh_forward(View<const T> Z, View<T> H) noexcept {
  for (Index j = 0; j < Z.cols; ++j)
    VectorMap<T>(H.col(j), Z.rows).array() = ConstVectorMap<T>(Z.col(j), Z.rows).array().tanh();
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
