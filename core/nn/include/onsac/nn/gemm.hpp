// Matrix products used by every layer: C = init + A * B on column-major operands.
//
// On CPUs with AVX-512 (the project builds with -march=native) the products run register-blocked
// micro-kernels (32 x 8 tiles for float, 16 x 8 for double) straight on the caller's strided
// operands, with no packing and no workspace, so they allocate nothing. Every element C(i, j) is
// computed as ONE sequential chain of fused multiply-adds over p = 0, 1, ..., k-1, starting from
// its init value; blocking over m, n and k only changes when a chain is stored and reloaded, never
// the operations. Hence a result does not depend on how the caller splits rows or columns into
// tasks: the basis of the library's determinism across thread counts. Without AVX-512 a portable
// loop with the same per-element order is used (fused only where the target has an FMA
// instruction).
#pragma once

#include <onsac/nn/types.hpp>

namespace onsac::nn::gemm {

enum class Init {
  zero,        // C = A * B
  accumulate,  // C = C + A * B
  bias,        // C = bias * 1^T + A * B   (bias: one value per row of C, length m)
};

// True when the kernels compute each element as a sequential FMA chain (the AVX-512 kernels).
bool exact_fma_chain() noexcept;

// C (m x n) = init + A (m x k) * B (k x n); A(i,p) = A[i + p*lda], B(p,j) = B[p + j*ldb],
// C(i,j) = C[i + j*ldc].
template <class T>
void nn(Index m, Index n, Index k, const T* A, Index lda, const T* B, Index ldb, T* C, Index ldc,
        Init init, const T* bias = nullptr) noexcept;

// C (m x n) = init + A (m x k) * Bt^T where Bt is n x k: Bt(j,p) = Bt[j + p*ldb]
// (e.g. a weight gradient dW = dZ * X^T with X stored features x batch). With rowsum != null it
// also computes rowsum[i] = (rowsum_accumulate ? rowsum[i] : 0) + sum_p A(i, p), summed
// sequentially over p (a bias gradient, fused into the product).
template <class T>
void nt(Index m, Index n, Index k, const T* A, Index lda, const T* Bt, Index ldb, T* C, Index ldc,
        Init init, const T* bias = nullptr, T* rowsum = nullptr,
        bool rowsum_accumulate = false) noexcept;

// dst (cols x rows) = src (rows x cols)^T.
template <class T>
void transpose(Index rows, Index cols, const T* src, Index ld_src, T* dst, Index ld_dst) noexcept;

extern template void nn<float>(Index, Index, Index, const float*, Index, const float*, Index,
                               float*, Index, Init, const float*) noexcept;
extern template void nn<double>(Index, Index, Index, const double*, Index, const double*, Index,
                                double*, Index, Init, const double*) noexcept;
extern template void nt<float>(Index, Index, Index, const float*, Index, const float*, Index,
                               float*, Index, Init, const float*, float*, bool) noexcept;
extern template void nt<double>(Index, Index, Index, const double*, Index, const double*, Index,
                                double*, Index, Init, const double*, double*, bool) noexcept;
extern template void transpose<float>(Index, Index, const float*, Index, float*, Index) noexcept;
extern template void transpose<double>(Index, Index, const double*, Index, double*, Index) noexcept;

}  // namespace onsac::nn::gemm
