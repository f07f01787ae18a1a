// Layer normalisation over the features of each column (sample), with a learnable gain and bias:
//   xhat = (z - mean(z)) * rstd,  rstd = 1 / sqrt(var(z) + eps)  (biased variance, as in
//   PyTorch and Flax),  y = gain * xhat + bias.
// Backward, per column, with g = gain * dy:
//   dz = rstd * (g - mean(g) - xhat * mean(g * xhat)),  dgain = sum_j dy * xhat,  dbias = sum_j dy.
// The fused variants compute the hidden block h = tanh(LayerNorm(z)) of an MLP in one pass per
// column. Columns are processed independently; rstd holds one value per column.
#pragma once

#include <onsac/nn/types.hpp>

namespace onsac::nn {

// Z may alias xhat. Writes xhat, rstd (Z.cols values) and Y.
template <class T>
void layer_norm_forward(View<const T> Z, const T* gain, const T* bias, T eps, View<T> xhat, T* rstd,
                        View<T> Y) noexcept;

// dZ from dY; dY may alias dZ.
template <class T>
void layer_norm_backward_input(View<const T> dY, View<const T> xhat, const T* rstd, const T* gain,
                               View<T> dZ) noexcept;

// dgain, dbias (rows of the views; rows may be split across tasks).
template <class T>
void layer_norm_backward_params(View<const T> dY, View<const T> xhat, T* dgain, T* dbias,
                                GradMode mode) noexcept;

// Fused hidden block: Zx holds z on entry and xhat on exit; H = tanh(gain * xhat + bias).
// keep_xhat = false, for columns that no backward will read: Zx's contents on exit are
// unspecified (the vectorised path leaves z, skipping one store per element); H and rstd are the
// same bit for bit.
template <class T>
void layer_norm_tanh_forward(View<T> Zx, const T* gain, const T* bias, T eps, T* rstd, View<T> H,
                             bool keep_xhat = true) noexcept;

// Fused backward: D holds dL/dH on entry and dL/dy (y = the LayerNorm output, before tanh) on
// exit (kept for layer_norm_backward_params); writes dZ. With dbias != null also the LayerNorm
// parameter gradients of these columns, dbias = sum_j dL/dy, dgain = sum_j dL/dy * xhat
// (overwritten; bitwise what layer_norm_backward_params(D, xhat, ..., overwrite) gives on exit).
template <class T>
void layer_norm_tanh_backward(View<T> D, View<const T> H, View<const T> xhat, const T* rstd,
                              const T* gain, View<T> dZ, T* dbias = nullptr,
                              T* dgain = nullptr) noexcept;

}  // namespace onsac::nn
