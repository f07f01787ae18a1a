// Internal: thin AVX-512 wrappers for float and double (the kernels' vector type), used only when
// the target has AVX-512F (the project builds with -march=native); portable code otherwise.
#pragma once

#include <onsac/nn/types.hpp>

#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#define ONSAC_NN_AVX512 1
#else
#define ONSAC_NN_AVX512 0
#endif

namespace onsac::nn::simd {

#if ONSAC_NN_AVX512

// Software prefetches of the cache line at p (into L1; for writing: in exclusive state).
inline void prefetch(const void* p) noexcept {
  _mm_prefetch(static_cast<const char*>(p), _MM_HINT_T0);
}
inline void prefetch_write(const void* p) noexcept {
  _mm_prefetch(static_cast<const char*>(p), _MM_HINT_ET0);
}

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
  static V add(V a, V b) noexcept { return _mm512_add_ps(a, b); }
  static V sub(V a, V b) noexcept { return _mm512_sub_ps(a, b); }
  static V sub(V a, V b, Mask m) noexcept { return _mm512_maskz_sub_ps(m, a, b); }
  static V mul(V a, V b) noexcept { return _mm512_mul_ps(a, b); }
  static float sum(V a) noexcept { return _mm512_reduce_add_ps(a); }
  // Eigen's vectorised rational tanh (the same function as Eigen's array .tanh() on floats; a
  // variant with a reciprocal estimate instead of the division, and one written out with a
  // mask-register select, measured no faster here).
  static V tanh(V a) noexcept { return Eigen::internal::ptanh(a); }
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
  static V add(V a, V b) noexcept { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) noexcept { return _mm512_sub_pd(a, b); }
  static V sub(V a, V b, Mask m) noexcept { return _mm512_maskz_sub_pd(m, a, b); }
  static V mul(V a, V b) noexcept { return _mm512_mul_pd(a, b); }
  static double sum(V a) noexcept { return _mm512_reduce_add_pd(a); }
  static V tanh(V a) noexcept {  // double is for tests: std::tanh per lane
    alignas(64) double x[W];
    _mm512_store_pd(x, a);
    for (double& v : x) v = std::tanh(v);
    return _mm512_load_pd(x);
  }
  static Mask mask(Index n) noexcept { return static_cast<Mask>((1u << n) - 1u); }
};

#endif

}  // namespace onsac::nn::simd
