#include <onsac/nn/gemm.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

namespace nn = onsac::nn;
using nn::Index;
using nn::gemm::Init;

namespace {

constexpr double kGuard = -12345.0;  // value of padding entries that must stay untouched

// Operands with padded leading dimensions; element (i, j) of an r x c matrix with ld at i + j*ld.
template <class T>
struct Operand {
  Index rows, cols, ld;
  std::vector<T> data;
  Operand(Index r, Index c, Index pad, onsac::Rng& rng, bool guard_only = false)
      : rows(r),
        cols(c),
        ld(r + pad),
        data(static_cast<std::size_t>(ld * std::max<Index>(c, 1)), T(kGuard)) {
    if (guard_only) return;
    for (Index j = 0; j < c; ++j)
      for (Index i = 0; i < r; ++i) at(i, j) = static_cast<T>(rng.normal());
  }
  T& at(Index i, Index j) { return data[static_cast<std::size_t>(i + j * ld)]; }
  T at(Index i, Index j) const { return data[static_cast<std::size_t>(i + j * ld)]; }
};

// The product computed independently in long double, with a rounding-error bound per element.
template <class T>
void reference(Index m, Index n, Index k, const Operand<T>& A, const Operand<T>& B, bool bt,
               const Operand<T>& C0, Init init, const std::vector<T>& bias,
               std::vector<long double>& ref, std::vector<double>& bound) {
  ref.assign(static_cast<std::size_t>(m * n), 0);
  bound.assign(static_cast<std::size_t>(m * n), 0);
  const double eps = std::numeric_limits<T>::epsilon();
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) {
      long double s = init == Init::zero ? 0 : init == Init::bias ? bias[i] : C0.at(i, j);
      long double mag = std::abs(static_cast<double>(s));
      for (Index p = 0; p < k; ++p) {
        const long double b = bt ? B.at(j, p) : B.at(p, j);
        s += static_cast<long double>(A.at(i, p)) * b;
        mag += std::abs(static_cast<double>(A.at(i, p) * b));
      }
      ref[static_cast<std::size_t>(i + j * m)] = s;
      bound[static_cast<std::size_t>(i + j * m)] = (k + 2) * eps * mag + 1e-300;
    }
}

template <class T>
void run(Index m, Index n, Index k, bool bt, Operand<T>& C, const Operand<T>& A,
         const Operand<T>& B, Init init, const std::vector<T>& bias) {
  if (bt) {
    nn::gemm::nt(m, n, k, A.data.data(), A.ld, B.data.data(), B.ld, C.data.data(), C.ld, init,
                 bias.data());
  } else {
    nn::gemm::nn(m, n, k, A.data.data(), A.ld, B.data.data(), B.ld, C.data.data(), C.ld, init,
                 bias.data());
  }
}

template <class T>
class GemmTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(GemmTest, Scalars);

TYPED_TEST(GemmTest, MatchesLongDoubleReferenceForAllShapesAndModes) {
  using T = TypeParam;
  onsac::Rng rng(11);
  int cases = 0;
  for (Index m : {1, 5, 8, 15, 16, 17, 31, 32, 33, 70, 257})
    for (Index n : {1, 3, 8, 9, 20})
      for (Index k : {0, 1, 14, 256, 300})
        for (bool bt : {false, true})
          for (Init init : {Init::zero, Init::accumulate, Init::bias}) {
            const Operand<T> A(m, k, 3, rng);
            const Operand<T> B = bt ? Operand<T>(n, k, 2, rng) : Operand<T>(k, n, 2, rng);
            Operand<T> C(m, n, 5, rng);
            const Operand<T> C0 = C;
            std::vector<T> bias(static_cast<std::size_t>(m));
            for (T& b : bias) b = static_cast<T>(rng.normal());
            std::vector<long double> ref;
            std::vector<double> bound;
            reference(m, n, k, A, B, bt, C0, init, bias, ref, bound);
            run(m, n, k, bt, C, A, B, init, bias);
            for (Index j = 0; j < n; ++j) {
              for (Index i = 0; i < m; ++i) {
                const auto e = static_cast<std::size_t>(i + j * m);
                ASSERT_LE(std::abs(static_cast<double>(C.at(i, j) - ref[e])), bound[e])
                    << "m=" << m << " n=" << n << " k=" << k << " bt=" << bt
                    << " init=" << int(init) << " at " << i << "," << j;
              }
              for (Index i = m; i < C.ld; ++i)
                ASSERT_EQ(C.at(i, j), T(kGuard)) << "padding written";
            }
            ++cases;
          }
  EXPECT_EQ(cases, 11 * 5 * 5 * 2 * 3);
}

// The AVX-512 kernels promise one sequential FMA chain per element: check it bit for bit.
TYPED_TEST(GemmTest, EachElementIsASequentialFmaChain) {
  using T = TypeParam;
  if (!nn::gemm::exact_fma_chain()) GTEST_SKIP() << "portable kernels (no AVX-512)";
  onsac::Rng rng(12);
  for (auto [m, n, k] :
       {std::tuple<Index, Index, Index>{37, 11, 300}, {256, 16, 256}, {3, 5, 7}, {1, 70, 300}}) {
    for (bool bt : {false, true}) {
      if (m == 1 && !bt) continue;  // the documented exception: one-row nn() is a dot product
      const Operand<T> A(m, k, 1, rng);
      const Operand<T> B = bt ? Operand<T>(n, k, 0, rng) : Operand<T>(k, n, 0, rng);
      Operand<T> C(m, n, 0, rng);
      const Operand<T> C0 = C;
      run(m, n, k, bt, C, A, B, Init::accumulate, {});
      for (Index j = 0; j < n; ++j)
        for (Index i = 0; i < m; ++i) {
          T s = C0.at(i, j);
          for (Index p = 0; p < k; ++p) s = std::fma(A.at(i, p), bt ? B.at(j, p) : B.at(p, j), s);
          ASSERT_EQ(C.at(i, j), s) << m << "x" << n << "x" << k << " at " << i << "," << j;
        }
    }
  }
}

// The bias gradient fused into nt(): rowsum = sum_p A(i, p), bitwise the sequential sum.
TYPED_TEST(GemmTest, FusedRowSumsAreSequentialSums) {
  using T = TypeParam;
  onsac::Rng rng(15);
  for (auto [m, n, k] : {std::tuple<Index, Index, Index>{70, 33, 600}, {1, 256, 300}, {17, 3, 5}}) {
    for (bool acc : {false, true}) {
      const Operand<T> A(m, k, 2, rng), Bt(n, k, 1, rng);
      Operand<T> C(m, n, 0, rng, true);
      std::vector<T> rs(static_cast<std::size_t>(m)), expected(rs.size());
      for (Index i = 0; i < m; ++i) {
        rs[static_cast<std::size_t>(i)] = acc ? static_cast<T>(rng.normal()) : T(kGuard);
        T s = acc ? rs[static_cast<std::size_t>(i)] : T(0);
        for (Index p = 0; p < k; ++p) s += A.at(i, p);
        expected[static_cast<std::size_t>(i)] = s;
      }
      nn::gemm::nt<T>(m, n, k, A.data.data(), A.ld, Bt.data.data(), Bt.ld, C.data.data(), C.ld,
                      Init::zero, nullptr, rs.data(), acc);
      EXPECT_EQ(rs, expected) << m << "x" << n << "x" << k;
      // and the product itself is unaffected by the fused sum
      Operand<T> C2(m, n, 0, rng, true);
      nn::gemm::nt(m, n, k, A.data.data(), A.ld, Bt.data.data(), Bt.ld, C2.data.data(), C2.ld,
                   Init::zero);
      EXPECT_EQ(C.data, C2.data);
    }
  }
}

// Splitting rows and columns into blocks of any size gives bitwise the same result: the property
// the threaded networks rely on.
TYPED_TEST(GemmTest, ResultDoesNotDependOnRowOrColumnSplits) {
  using T = TypeParam;
  onsac::Rng rng(13);
  const Index m = 300, n = 45, k = 530;
  for (bool bt : {false, true}) {
    const Operand<T> A(m, k, 0, rng);
    const Operand<T> B = bt ? Operand<T>(n, k, 0, rng) : Operand<T>(k, n, 0, rng);
    std::vector<T> bias(static_cast<std::size_t>(m));
    for (T& b : bias) b = static_cast<T>(rng.normal());
    Operand<T> full(m, n, 0, rng, true);
    run(m, n, k, bt, full, A, B, Init::bias, bias);
    for (Index rb : {7, 64, 100}) {
      for (Index cb : {1, 5, 16}) {
        Operand<T> C(m, n, 0, rng, true);
        for (Index i0 = 0; i0 < m; i0 += rb)
          for (Index j0 = 0; j0 < n; j0 += cb) {
            const Index mr = std::min(rb, m - i0), nc = std::min(cb, n - j0);
            const T* a = A.data.data() + i0;
            const T* b = bt ? B.data.data() + j0 : B.data.data() + j0 * B.ld;
            T* c = C.data.data() + i0 + j0 * C.ld;
            if (bt) {
              nn::gemm::nt(mr, nc, k, a, A.ld, b, B.ld, c, C.ld, Init::bias, bias.data() + i0);
            } else {
              nn::gemm::nn(mr, nc, k, a, A.ld, b, B.ld, c, C.ld, Init::bias, bias.data() + i0);
            }
          }
        ASSERT_EQ(C.data, full.data) << "blocks " << rb << "x" << cb << " bt=" << bt;
      }
    }
  }
}

TYPED_TEST(GemmTest, TransposeIsExact) {
  using T = TypeParam;
  onsac::Rng rng(14);
  for (auto [r, c] : {std::pair<Index, Index>{1, 1}, {17, 33}, {256, 256}, {5, 1280}}) {
    const Operand<T> src(r, c, 3, rng);
    Operand<T> dst(c, r, 2, rng, true);
    nn::gemm::transpose(r, c, src.data.data(), src.ld, dst.data.data(), dst.ld);
    for (Index i = 0; i < r; ++i)
      for (Index j = 0; j < c; ++j) ASSERT_EQ(dst.at(j, i), src.at(i, j));
    for (Index i = 0; i < r; ++i)
      for (Index j = c; j < dst.ld; ++j) ASSERT_EQ(dst.at(j, i), T(kGuard));
  }
}

}  // namespace
