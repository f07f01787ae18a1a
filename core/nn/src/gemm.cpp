#include <onsac/nn/gemm.hpp>

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#define ONSAC_NN_AVX512 1
#else
#define ONSAC_NN_AVX512 0
#endif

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

#if ONSAC_NN_AVX512

template <class T>
struct Simd;

template <>
struct Simd<float> {
  using V = __m512;
  using Mask = __mmask16;
  static constexpr int W = 16;
  static V zero() noexcept { return _mm512_setzero_ps(); }
  static V load(const float* p) noexcept { return _mm512_loadu_ps(p); }
  static V load(const float* p, Mask m) noexcept { return _mm512_maskz_loadu_ps(m, p); }
  static void store(float* p, V v) noexcept { _mm512_storeu_ps(p, v); }
  static void store(float* p, V v, Mask m) noexcept { _mm512_mask_storeu_ps(p, m, v); }
  static V set1(float x) noexcept { return _mm512_set1_ps(x); }
  static V fma(V a, V b, V c) noexcept { return _mm512_fmadd_ps(a, b, c); }
  static Mask mask(Index n) noexcept { return static_cast<Mask>((1u << n) - 1u); }
};

template <>
struct Simd<double> {
  using V = __m512d;
  using Mask = __mmask8;
  static constexpr int W = 8;
  static V zero() noexcept { return _mm512_setzero_pd(); }
  static V load(const double* p) noexcept { return _mm512_loadu_pd(p); }
  static V load(const double* p, Mask m) noexcept { return _mm512_maskz_loadu_pd(m, p); }
  static void store(double* p, V v) noexcept { _mm512_storeu_pd(p, v); }
  static void store(double* p, V v, Mask m) noexcept { _mm512_mask_storeu_pd(p, m, v); }
  static V set1(double x) noexcept { return _mm512_set1_pd(x); }
  static V fma(V a, V b, V c) noexcept { return _mm512_fmadd_pd(a, b, c); }
  static Mask mask(Index n) noexcept { return static_cast<Mask>((1u << n) - 1u); }
};

constexpr int kNR = 8;

// One MV*W x NR tile of C over a depth of kc. The last of the MV row vectors is masked when
// kMasked (rows past m are neither read nor written). kBT: B is given transposed (Bt(j,p)).
template <class T, int MV, int NR, bool kMasked, bool kBT>
inline void tile(Index kc, const T* __restrict A, Index lda, const T* __restrict B, Index ldb,
                 T* __restrict C, Index ldc, Init init, const T* __restrict bias,
                 typename Simd<T>::Mask last) noexcept {
  using S = Simd<T>;
  using V = typename S::V;
  constexpr int W = S::W;
  V acc[NR][MV];
  auto load_rows = [&](const T* p, int v) -> V {
    if constexpr (kMasked) {
      if (v == MV - 1) return S::load(p, last);
    }
    return S::load(p);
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
  if constexpr (kBT) {
    const T* bp = B;
    for (Index p = 0; p < kc; ++p) {
      V a[MV];
      for (int v = 0; v < MV; ++v) a[v] = load_rows(A + p * lda + v * W, v);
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
    for (int v = 0; v < MV; ++v) {
      if constexpr (kMasked) {
        if (v == MV - 1) {
          S::store(C + c * ldc + v * W, acc[c][v], last);
          continue;
        }
      }
      S::store(C + c * ldc + v * W, acc[c][v]);
    }
}

template <class T, int MV, bool kMasked, bool kBT>
inline void tile_nr(Index nr, Index kc, const T* A, Index lda, const T* B, Index ldb, T* C,
                    Index ldc, Init init, const T* bias, typename Simd<T>::Mask last) noexcept {
  switch (nr) {
#define ONSAC_NN_CASE(N)                                                        \
  case N:                                                                       \
    tile<T, MV, N, kMasked, kBT>(kc, A, lda, B, ldb, C, ldc, init, bias, last); \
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

template <class T, bool kBT>
void product(Index m, Index n, Index k, const T* A, Index lda, const T* B, Index ldb, T* C,
             Index ldc, Init init, const T* bias) noexcept {
  using S = Simd<T>;
  constexpr Index W = S::W;
  constexpr Index MR = 2 * W;
  if (m <= 0 || n <= 0) return;
  if (k <= 0) {
    fill_init(m, n, C, ldc, init, bias);
    return;
  }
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
            if (mr == MR) {
              tile_nr<T, 2, false, kBT>(nr, kc, Ap, lda, Bp, ldb, Cp, ldc, ini, bp, 0);
            } else if (mr > W) {
              tile_nr<T, 2, true, kBT>(nr, kc, Ap, lda, Bp, ldb, Cp, ldc, ini, bp, S::mask(mr - W));
            } else if (mr == W) {
              tile_nr<T, 1, false, kBT>(nr, kc, Ap, lda, Bp, ldb, Cp, ldc, ini, bp, 0);
            } else {
              tile_nr<T, 1, true, kBT>(nr, kc, Ap, lda, Bp, ldb, Cp, ldc, ini, bp, S::mask(mr));
            }
          }
        }
      }
    }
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
             Index ldc, Init init, const T* bias) noexcept {
  if (m <= 0 || n <= 0) return;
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
  product<T, false>(m, n, k, A, lda, B, ldb, C, ldc, init, bias);
}

template <class T>
void nt(Index m, Index n, Index k, const T* A, Index lda, const T* Bt, Index ldb, T* C, Index ldc,
        Init init, const T* bias) noexcept {
  product<T, true>(m, n, k, A, lda, Bt, ldb, C, ldc, init, bias);
}

template <class T>
void transpose(Index rows, Index cols, const T* src, Index ld_src, T* dst, Index ld_dst) noexcept {
  constexpr Index B = 16;
  for (Index j0 = 0; j0 < cols; j0 += B) {
    const Index j1 = std::min(cols, j0 + B);
    for (Index i0 = 0; i0 < rows; i0 += B) {
      const Index i1 = std::min(rows, i0 + B);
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
                        Index, Init, const float*) noexcept;
template void nt<double>(Index, Index, Index, const double*, Index, const double*, Index, double*,
                         Index, Init, const double*) noexcept;
template void transpose<float>(Index, Index, const float*, Index, float*, Index) noexcept;
template void transpose<double>(Index, Index, const double*, Index, double*, Index) noexcept;

}  // namespace onsac::nn::gemm
