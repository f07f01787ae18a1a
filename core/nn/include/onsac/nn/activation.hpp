// The tanh nonlinearity on column-major batches, applied column by column (so a result does not
// depend on how columns are split into tasks). float uses Eigen's vectorised rational tanh.
#pragma once

#include <onsac/nn/types.hpp>

namespace onsac::nn {

// H = tanh(Z); Z and H may be the same storage.
template <class T>
void tanh_forward(View<const T> Z, View<T> H) noexcept;

// dZ = dH * (1 - H^2) from the forward output H; dH and dZ may be the same storage.
template <class T>
void tanh_backward(View<const T> H, View<const T> dH, View<T> dZ) noexcept;

}  // namespace onsac::nn
