#include <onsac/nn/gemm.hpp>

#include "simd.hpp"

#include <algorithm>
#include <cmath>

namespace onsac::nn::gemm {

bool exact_fma_chain() noexcept { return ONSAC_NN_AVX512 != 0; }

namespace {

// Cache blocking (elements). Only affects speed, never results (see gemm.hpp).
constexpr Index kKC = 256;  // depth of one pass: a kc x 8 panel of B stays in L1
constexpr Index kMC = 256;  // rows of A per pass: a kMC x kKC block of A stays in L2
constexpr Index kNC = 512;  // columns per pass

template <class T>
void fill_init(Index m, Index n, T* C, Index ldc, Init init, const T* bias) noexcept {
  if (init == Init::accumulate) return;
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) C[i + j * ldc] = init == Init::bias ? bias[i] : T(0);
}

template <class T>
void row_sums(Index m, Index k, const T* A, Index lda, T* rowsum, bool accumulate) noexcept {
  if (!accumulate) std::fill_n(rowsum, m, T(0));
  for (Index p = 0; p < k; ++p)
    for (Index i = 0; i < m; ++i) rowsum[i] += A[i + p * lda];
}

#if ONSAC_NN_AVX512

using simd::Simd;
constexpr int kNR = 8;

// One MV*W x NR tile of C over a depth of kc. The last of the MV row vectors is masked when
// kMasked (rows past m are neither read nor written). kBT: B is given transposed (Bt(j,p)).
// kRowSum: also rs[rows] += sum over the depth of A's rows (rs then holds the running sums).
template <class T, int MV, int NR, bool kMasked, bool kBT, bool kRowSum>
inline void tile(Index kc, const T* __restrict A, Index lda, const T* __restrict B, Index ldb,
                 T* __restrict C, Index ldc, Init init, const T* __restrict bias,
                 typename Simd<T>::Mask last, T* __restrict rs) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr int W = S::W;
  V acc[NR][MV];
  V sums[MV];
  auto load_rows = [&](const T* p, int v) -> V {
    if constexpr (kMasked) {
      if (v == MV - 1) return S::load(p, last);
    }
    return S::load(p);
  };
  auto store_rows = [&](T* p, V x, int v) {
    if constexpr (kMasked) {
      if (v == MV - 1) {
        S::store(p, x, last);
        return;
      }
    }
    S::store(p, x);
  };
  if (init == Init::zero) {
    for (int c = 0; c < NR; ++c)
      for (int v = 0; v < MV; ++v) acc[c][v] = S::zero();
  } else if (init == Init::accumulate) {
    for (int c = 0; c < NR; ++c)
      for (int v = 0; v < MV; ++v) acc[c][v] = load_rows(C + c * ldc + v * W, v);
  } else {
    for (int v = 0; v < MV; ++v) {
      const V b = load_rows(bias + v * W, v);
      for (int c = 0; c < NR; ++c) acc[c][v] = b;
    }
  }
  if constexpr (kRowSum) {
    for (int v = 0; v < MV; ++v) sums[v] = load_rows(rs + v * W, v);
  }
  if constexpr (kBT) {
    const T* bp = B;
    for (Index p = 0; p < kc; ++p) {
      V a[MV];
      for (int v = 0; v < MV; ++v) a[v] = load_rows(A + p * lda + v * W, v);
      if constexpr (kRowSum) {
        for (int v = 0; v < MV; ++v) sums[v] = S::add(sums[v], a[v]);
      }
      for (int c = 0; c < NR; ++c) {
        const V b = S::set1(bp[c]);
        for (int v = 0; v < MV; ++v) acc[c][v] = S::fma(a[v], b, acc[c][v]);
      }
      bp += ldb;
    }
  } else {
    const T* bp[NR];
    for (int c = 0; c < NR; ++c) bp[c] = B + c * ldb;
    for (Index p = 0; p < kc; ++p) {
      V a[MV];
      for (int v = 0; v < MV; ++v) a[v] = load_rows(A + p * lda + v * W, v);
      for (int c = 0; c < NR; ++c) {
        const V b = S::set1(bp[c][p]);
        for (int v = 0; v < MV; ++v) acc[c][v] = S::fma(a[v], b, acc[c][v]);
      }
    }
  }
  for (int c = 0; c < NR; ++c)
    for (int v = 0; v < MV; ++v) store_rows(C + c * ldc + v * W, acc[c][v], v);
  if constexpr (kRowSum) {
    for (int v = 0; v < MV; ++v) store_rows(rs + v * W, sums[v], v);
  }
}

template <class T, int MV, bool kMasked, bool kBT, bool kRowSum>
inline void tile_nr(Index nr, Index kc, const T* A, Index lda, const T* B, Index ldb, T* C,
                    Index ldc, Init init, const T* bias, typename Simd<T>::Mask last,
                    T* rs) noexcept {
  switch (nr) {
#define ONSAC_NN_CASE(N)                                                                     \
  case N:                                                                                    \
    tile<T, MV, N, kMasked, kBT, kRowSum>(kc, A, lda, B, ldb, C, ldc, init, bias, last, rs); \
    break;
    ONSAC_NN_CASE(1)
    ONSAC_NN_CASE(2)
    ONSAC_NN_CASE(3)
    ONSAC_NN_CASE(4)
    ONSAC_NN_CASE(5)
    ONSAC_NN_CASE(6)
    ONSAC_NN_CASE(7)
    ONSAC_NN_CASE(8)
#undef ONSAC_NN_CASE
    default:
      break;
  }
}

template <class T, bool kBT, bool kRowSum>
inline void panel(Index mr, Index nr, Index kc, const T* A, Index lda, const T* B, Index ldb, T* C,
                  Index ldc, Init init, const T* bias, T* rs) noexcept {
  using S = Simd<T>;
  constexpr Index W = S::W;
  if (mr == 2 * W) {
    tile_nr<T, 2, false, kBT, kRowSum>(nr, kc, A, lda, B, ldb, C, ldc, init, bias, 0, rs);
  } else if (mr > W) {
    tile_nr<T, 2, true, kBT, kRowSum>(nr, kc, A, lda, B, ldb, C, ldc, init, bias, S::mask(mr - W),
                                      rs);
  } else if (mr == W) {
    tile_nr<T, 1, false, kBT, kRowSum>(nr, kc, A, lda, B, ldb, C, ldc, init, bias, 0, rs);
  } else {
    tile_nr<T, 1, true, kBT, kRowSum>(nr, kc, A, lda, B, ldb, C, ldc, init, bias, S::mask(mr), rs);
  }
}

template <class T, bool kBT>
void product(Index m, Index n, Index k, const T* A, Index lda, const T* B, Index ldb, T* C,
             Index ldc, Init init, const T* bias, T* rowsum, bool rowsum_acc) noexcept {
  constexpr Index MR = 2 * Simd<T>::W;
  if (m <= 0) return;
  if (n <= 0 || k <= 0) {
    if (n > 0) fill_init(m, n, C, ldc, init, bias);
    if (rowsum) row_sums(m, k, A, lda, rowsum, rowsum_acc);
    return;
  }
  if (rowsum && !rowsum_acc) std::fill_n(rowsum, m, T(0));
  for (Index jc = 0; jc < n; jc += kNC) {
    const Index nc = std::min(kNC, n - jc);
    for (Index pc = 0; pc < k; pc += kKC) {
      const Index kc = std::min(kKC, k - pc);
      const Init ini = pc == 0 ? init : Init::accumulate;
      for (Index ic = 0; ic < m; ic += kMC) {
        const Index mc = std::min(kMC, m - ic);
        for (Index jr = jc; jr < jc + nc; jr += kNR) {
          const Index nr = std::min<Index>(kNR, jc + nc - jr);
          const T* Bp = kBT ? B + jr + pc * ldb : B + pc + jr * ldb;
          for (Index ir = ic; ir < ic + mc; ir += MR) {
            const Index mr = std::min(MR, ic + mc - ir);
            const T* Ap = A + ir + pc * lda;
            T* Cp = C + ir + jr * ldc;
            const T* bp = bias ? bias + ir : nullptr;
            if constexpr (kBT) {
              if (rowsum && jr == 0) {
                panel<T, true, true>(mr, nr, kc, Ap, lda, Bp, ldb, Cp, ldc, ini, bp, rowsum + ir);
                continue;
              }
            }
            panel<T, kBT, false>(mr, nr, kc, Ap, lda, Bp, ldb, Cp, ldc, ini, bp, nullptr);
          }
        }
      }
    }
  }
}

// m == 1, lda == 1: C(0, j) = init + dot(A, B(:, j)), four vector accumulators per column.
template <class T>
void row_times_matrix(Index n, Index k, const T* A, const T* B, Index ldb, T* C, Index ldc,
                      Init init, const T* bias) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  for (Index j = 0; j < n; ++j) {
    const T* b = B + j * ldb;
    V acc[4] = {S::zero(), S::zero(), S::zero(), S::zero()};
    Index p = 0;
    for (; p + 4 * W <= k; p += 4 * W)
      for (int u = 0; u < 4; ++u)
        acc[u] = S::fma(S::load(A + p + u * W), S::load(b + p + u * W), acc[u]);
    for (int u = 0; p + W <= k; p += W, ++u)
      acc[u] = S::fma(S::load(A + p), S::load(b + p), acc[u]);
    if (p < k) {
      const auto mk = S::mask(k - p);
      acc[3] = S::fma(S::load(A + p, mk), S::load(b + p, mk), acc[3]);
    }
    const T s = S::sum(S::add(S::add(acc[0], acc[1]), S::add(acc[2], acc[3])));
    T& c = C[j * ldc];
    c = (init == Init::zero ? T(0) : init == Init::bias ? bias[0] : c) + s;
  }
}

// m == 1, ldc == 1 (a one-row weight gradient): C(0, j) = chain over p of A(0,p) * Bt(j,p),
// vectorised across j (still one sequential FMA chain per element).
template <class T>
void row_times_transposed(Index n, Index k, const T* A, Index lda, const T* Bt, Index ldb, T* C,
                          Init init, T* rowsum, bool rowsum_acc) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr Index W = S::W;
  constexpr int U = 4;
  for (Index j0 = 0; j0 < n; j0 += U * W) {
    V acc[U];
    typename S::Mask mk[U];
    for (int u = 0; u < U; ++u) {
      const Index left = n - j0 - u * W;
      mk[u] = left >= W ? S::mask(W) : left > 0 ? S::mask(left) : typename S::Mask(0);
      acc[u] = init == Init::accumulate ? S::load(C + j0 + u * W, mk[u]) : S::zero();
    }
    for (Index p = 0; p < k; ++p) {
      const V a = S::set1(A[p * lda]);
      const T* b = Bt + j0 + p * ldb;
      for (int u = 0; u < U; ++u) acc[u] = S::fma(a, S::load(b + u * W, mk[u]), acc[u]);
    }
    for (int u = 0; u < U; ++u) {
      if (n - j0 - u * W >= W) {
        S::store(C + j0 + u * W, acc[u]);  // masked stores are slow on AMD: only in the tail
      } else {
        S::store(C + j0 + u * W, acc[u], mk[u]);
      }
    }
  }
  if (rowsum) row_sums(Index(1), k, A, lda, rowsum, rowsum_acc);
}

// dst(c, i) = src(i, c) for a 16 x 16 block: 16 column loads, four shuffle stages (32-bit and
// 64-bit interleaves within 128-bit lanes, then a 4 x 4 transpose of the lanes), 16 stores.
void transpose16x16(const float* src, Index ld_src, float* dst, Index ld_dst) noexcept {
  __m512 r[16], t[16];
  for (int c = 0; c < 16; ++c) r[c] = _mm512_loadu_ps(src + c * ld_src);
  // t[2i] lane k: c(2i)[4k], c(2i+1)[4k], c(2i)[4k+1], c(2i+1)[4k+1]; t[2i+1]: the same for 4k+2.
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  // r[4g+e] lane k: element 4k+e of columns 4g..4g+3.
  for (int g = 0; g < 4; ++g) {
    const __m512d a = _mm512_castps_pd(t[4 * g]), b = _mm512_castps_pd(t[4 * g + 1]);
    const __m512d c = _mm512_castps_pd(t[4 * g + 2]), d = _mm512_castps_pd(t[4 * g + 3]);
    r[4 * g + 0] = _mm512_castpd_ps(_mm512_unpacklo_pd(a, c));
    r[4 * g + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(a, c));
    r[4 * g + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(b, d));
    r[4 * g + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(b, d));
  }
  // Row 4k+e of the result: lane k of r[e], r[4+e], r[8+e], r[12+e].
  for (int e = 0; e < 4; ++e) {
    const __m512 u0 = _mm512_shuffle_f32x4(r[e], r[4 + e], 0x44);
    const __m512 u1 = _mm512_shuffle_f32x4(r[e], r[4 + e], 0xEE);
    const __m512 u2 = _mm512_shuffle_f32x4(r[8 + e], r[12 + e], 0x44);
    const __m512 u3 = _mm512_shuffle_f32x4(r[8 + e], r[12 + e], 0xEE);
    _mm512_storeu_ps(dst + (0 + e) * ld_dst, _mm512_shuffle_f32x4(u0, u2, 0x88));
    _mm512_storeu_ps(dst + (4 + e) * ld_dst, _mm512_shuffle_f32x4(u0, u2, 0xDD));
    _mm512_storeu_ps(dst + (8 + e) * ld_dst, _mm512_shuffle_f32x4(u1, u3, 0x88));
    _mm512_storeu_ps(dst + (12 + e) * ld_dst, _mm512_shuffle_f32x4(u1, u3, 0xDD));
  }
}

#else  // portable fallback: same per-element order (sequential over p)

template <class T>
inline T madd(T a, T b, T c) noexcept {
#if defined(FP_FAST_FMA) || defined(__FMA__)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

template <class T, bool kBT>
void product(Index m, Index n, Index k, const T* A, Index lda, const T* B, Index ldb, T* C,
             Index ldc, Init init, const T* bias, T* rowsum, bool rowsum_acc) noexcept {
  if (m <= 0) return;
  if (rowsum) row_sums(m, k, A, lda, rowsum, rowsum_acc);
  if (n <= 0) return;
  fill_init(m, n, C, ldc, init, bias);
  for (Index j = 0; j < n; ++j) {
    T* c = C + j * ldc;
    for (Index p = 0; p < k; ++p) {
      const T b = kBT ? B[j + p * ldb] : B[p + j * ldb];
      const T* a = A + p * lda;
      for (Index i = 0; i < m; ++i) c[i] = madd(a[i], b, c[i]);
    }
  }
}

#endif

}  // namespace

template <class T>
void nn(Index m, Index n, Index k, const T* A, Index lda, const T* B, Index ldb, T* C, Index ldc,
        Init init, const T* bias) noexcept {
#if ONSAC_NN_AVX512
  if (m == 1 && lda == 1 && k > 0) {
    row_times_matrix(n, k, A, B, ldb, C, ldc, init, bias);
    return;
  }
#endif
  product<T, false>(m, n, k, A, lda, B, ldb, C, ldc, init, bias, nullptr, false);
}

template <class T>
void nt(Index m, Index n, Index k, const T* A, Index lda, const T* Bt, Index ldb, T* C, Index ldc,
        Init init, const T* bias, T* rowsum, bool rowsum_accumulate) noexcept {
#if ONSAC_NN_AVX512
  if (m == 1 && ldc == 1 && init != Init::bias && k > 0) {
    row_times_transposed(n, k, A, lda, Bt, ldb, C, init, rowsum, rowsum_accumulate);
    return;
  }
#endif
  product<T, true>(m, n, k, A, lda, Bt, ldb, C, ldc, init, bias, rowsum, rowsum_accumulate);
}

template <class T>
void transpose(Index rows, Index cols, const T* src, Index ld_src, T* dst, Index ld_dst) noexcept {
  constexpr Index B = 16;
  for (Index j0 = 0; j0 < cols; j0 += B) {
    const Index j1 = std::min(cols, j0 + B);
    for (Index i0 = 0; i0 < rows; i0 += B) {
      const Index i1 = std::min(rows, i0 + B);
#if ONSAC_NN_AVX512
      if constexpr (std::is_same_v<T, float>) {
        if (i1 - i0 == B && j1 - j0 == B) {
          transpose16x16(src + i0 + j0 * ld_src, ld_src, dst + j0 + i0 * ld_dst, ld_dst);
          continue;
        }
      }
#endif
      for (Index j = j0; j < j1; ++j)
        for (Index i = i0; i < i1; ++i) dst[j + i * ld_dst] = src[i + j * ld_src];
    }
  }
}

template void nn<float>(Index, Index, Index, const float*, Index, const float*, Index, float*,
                        Index, Init, const float*) noexcept;
template void nn<double>(Index, Index, Index, const double*, Index, const double*, Index, double*,
                         Index, Init, const double*) noexcept;
template void nt<float>(Index, Index, Index, const float*, Index, const float*, Index, float*,
                        Index, Init, const float*, float*, bool) noexcept;
template void nt<double>(Index, Index, Index, const double*, Index, const double*, Index, double*,
                         Index, Init, const double*, double*, bool) noexcept;
template void transpose<float>(Index, Index, const float*, Index, float*, Index) noexcept;
template void transpose<double>(Index, Index, const double*, Index, double*, Index) noexcept;

}  // namespace onsac::nn::gemm
