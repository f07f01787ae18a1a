#include <onsac/nn/dense.hpp>

namespace onsac::nn {

template <class T>
void dense_forward(View<const T> W, const T* b, View<const T> X, View<T> Y) noexcept {
  gemm::nn(W.rows, X.cols, W.cols, W.data, W.ld, X.data, X.ld, Y.data, Y.ld, gemm::Init::bias, b);
}

template <class T>
void dense_backward_input(View<const T> Wt, View<const T> dY, View<T> dX,
                          gemm::Init init) noexcept {
  gemm::nn(Wt.rows, dY.cols, Wt.cols, Wt.data, Wt.ld, dY.data, dY.ld, dX.data, dX.ld, init);
}

template <class T>
void dense_backward_params(View<const T> dY, View<const T> X, View<T> dW, T* db,
                           GradMode mode) noexcept {
  if (mode == GradMode::skip) return;
  const bool acc = mode == GradMode::accumulate;
  // db = dY 1 is summed inside the product, in the same sequential order as row_sum().
  gemm::nt<T>(dY.rows, X.rows, dY.cols, dY.data, dY.ld, X.data, X.ld, dW.data, dW.ld,
              acc ? gemm::Init::accumulate : gemm::Init::zero, nullptr, db, acc);
}

template <class T>
void row_sum(View<const T> A, T* out, GradMode mode) noexcept {
  if (mode == GradMode::skip) return;
  VectorMap<T> o(out, A.rows);
  if (mode == GradMode::overwrite) o.setZero();
  for (Index j = 0; j < A.cols; ++j) o += ConstVectorMap<T>(A.col(j), A.rows);
}

template <class T>
void row_dot(View<const T> A, View<const T> B, T* out, GradMode mode) noexcept {
  if (mode == GradMode::skip) return;
  VectorMap<T> o(out, A.rows);
  if (mode == GradMode::overwrite) o.setZero();
  for (Index j = 0; j < A.cols; ++j)
    o.array() +=
        ConstVectorMap<T>(A.col(j), A.rows).array() * ConstVectorMap<T>(B.col(j), A.rows).array();
}

template <class T>
void row_sum_and_dot(View<const T> A, View<const T> B, T* sum_out, T* dot_out,
                     GradMode mode) noexcept {
  if (mode == GradMode::skip) return;
  VectorMap<T> s(sum_out, A.rows), d(dot_out, A.rows);
  if (mode == GradMode::overwrite) {
    s.setZero();
    d.setZero();
  }
  for (Index j = 0; j < A.cols; ++j) {
    const auto a = ConstVectorMap<T>(A.col(j), A.rows).array();
    s.array() += a;
    d.array() += a * ConstVectorMap<T>(B.col(j), A.rows).array();
  }
}

#define ONSAC_NN_INSTANTIATE(T)                                                             \
  template void dense_forward<T>(View<const T>, const T*, View<const T>, View<T>) noexcept; \
  template void dense_backward_input<T>(View<const T>, View<const T>, View<T>,              \
                                        gemm::Init) noexcept;                               \
  template void dense_backward_params<T>(View<const T>, View<const T>, View<T>, T*,         \
                                         GradMode) noexcept;                                \
  template void row_sum<T>(View<const T>, T*, GradMode) noexcept;                           \
  template void row_dot<T>(View<const T>, View<const T>, T*, GradMode) noexcept;            \
  template void row_sum_and_dot<T>(View<const T>, View<const T>, T*, T*, GradMode) noexcept;
ONSAC_NN_INSTANTIATE(float)
ONSAC_NN_INSTANTIATE(double)
#undef ONSAC_NN_INSTANTIATE

}  // namespace onsac::nn
