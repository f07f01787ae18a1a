// Dense (fully connected) layer kernels: Y = W X + b on column-major batches (features x batch).
//
// W is out x in, b has out entries, X is in x B, Y is out x B. Gradients:
//   dX = W^T dY            (dense_backward_input, from a transposed copy Wt of W, in x out)
//   dW = dY X^T, db = dY 1 (dense_backward_params; rows of dW may be split across tasks)
// The functions work on caller-provided views and allocate nothing.
#pragma once

#include <onsac/nn/gemm.hpp>
#include <onsac/nn/types.hpp>

namespace onsac::nn {

template <class T>
void dense_forward(View<const T> W, const T* b, View<const T> X, View<T> Y) noexcept;

// dX = Wt * dY with Wt = W^T (in x out); init = accumulate adds to dX.
template <class T>
void dense_backward_input(View<const T> Wt, View<const T> dY, View<T> dX,
                          gemm::Init init = gemm::Init::zero) noexcept;

// dW (out x in) and db (out) from dY (out x B) and X (in x B). mode: overwrite or accumulate
// (skip does nothing). Rows [r0, r1) of dW/db can be computed independently by passing the row
// block of dY and the matching rows of dW/db.
template <class T>
void dense_backward_params(View<const T> dY, View<const T> X, View<T> dW, T* db,
                           GradMode mode) noexcept;

// out[i] (+)= sum_j A(i, j): each row summed sequentially over j (vectorised across rows).
template <class T>
void row_sum(View<const T> A, T* out, GradMode mode) noexcept;
// out[i] (+)= sum_j A(i, j) * B(i, j).
template <class T>
void row_dot(View<const T> A, View<const T> B, T* out, GradMode mode) noexcept;
// Both in one pass (bitwise equal to row_sum(A) and row_dot(A, B)).
template <class T>
void row_sum_and_dot(View<const T> A, View<const T> B, T* sum_out, T* dot_out,
                     GradMode mode) noexcept;

}  // namespace onsac::nn
