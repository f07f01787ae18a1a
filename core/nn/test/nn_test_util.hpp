// Helpers shared by the nn tests: random matrices and central finite differences.
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/nn/types.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace onsac::nn::test {

template <class T>
Matrix<T> random_matrix(Index rows, Index cols, Rng& rng, double scale = 1.0) {
  Matrix<T> m(rows, cols);
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i) m(i, j) = static_cast<T>(scale * rng.normal());
  return m;
}

template <class T>
void randomize(std::span<T> v, Rng& rng, double scale = 1.0) {
  for (T& x : v) x = static_cast<T>(scale * rng.normal());
}

// Central differences of loss() w.r.t. every entry of x (x is restored).
template <class T, class F>
std::vector<double> numeric_gradient(std::span<T> x, F&& loss, double h) {
  std::vector<double> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const T saved = x[i];
    x[i] = static_cast<T>(saved + h);
    const double lp = loss();
    x[i] = static_cast<T>(saved - h);
    const double lm = loss();
    x[i] = saved;
    g[i] = (lp - lm) / (2 * h);
  }
  return g;
}

// max_i |a_i - b_i| / max_i |b_i|: the error relative to the size of the reference gradient.
template <class A, class B>
double relative_error(const A& a, const B& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(b.size()); ++i) {
    num = std::max(num, std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i])));
    den = std::max(den, std::abs(static_cast<double>(b[i])));
  }
  return den > 0 ? num / den : num;
}

template <class V>
double max_abs(const V& v) {
  double m = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(v.size()); ++i)
    m = std::max(m, std::abs(static_cast<double>(v[i])));
  return m;
}

// sum_ij C(i,j) * Y(i,j): a linear probe loss whose gradient w.r.t. Y is C.
template <class T, class M>
double probe(const Matrix<T>& C, const M& Y) {
  double s = 0;
  for (Index j = 0; j < C.cols(); ++j)
    for (Index i = 0; i < C.rows(); ++i) s += double(C(i, j)) * double(Y(i, j));
  return s;
}

template <class T>
std::span<T> span_of(Matrix<T>& m) {
  return {m.data(), static_cast<std::size_t>(m.size())};
}

}  // namespace onsac::nn::test
