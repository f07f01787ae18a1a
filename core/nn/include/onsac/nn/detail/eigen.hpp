// Eigen, included once for the whole library.
//
// GCC 12's avx512fintrin.h initialises _mm512_undefined_ps() from itself (GCC bug 105593), which
// -Wmaybe-uninitialized reports wherever Eigen's AVX-512 min/max are inlined. The pragma covers
// exactly the headers included here; the project's warnings stay on for our own code.
#pragma once

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <Eigen/Core>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
