// Common vocabulary of the neural-network library.
//
// Data layout: column-major matrices, features x batch (each column one sample). Networks are
// templates on the scalar type; the library instantiates float (production) and double (used by
// the finite-difference gradient checks).
#pragma once

#include <onsac/nn/detail/eigen.hpp>

#include <cstddef>
#include <span>
#include <type_traits>

namespace onsac::nn {

using Index = Eigen::Index;

template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
template <class T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// Read-only / writable views of the caller's matrices (a Matrix, a Map or a block of columns of
// a column-major matrix bind without a copy). A const Ref bound to an incompatible expression
// makes a temporary: pass plain matrices or column blocks in the steady state.
template <class T>
using ConstMatrixRef = Eigen::Ref<const Matrix<T>, 0, Eigen::OuterStride<>>;
template <class T>
using MatrixRef = Eigen::Ref<Matrix<T>, 0, Eigen::OuterStride<>>;

// Views into library-owned storage (parameters, workspaces).
template <class T>
using MatrixMap = Eigen::Map<Matrix<T>, 0, Eigen::OuterStride<>>;
template <class T>
using ConstMatrixMap = Eigen::Map<const Matrix<T>, 0, Eigen::OuterStride<>>;
template <class T>
using VectorMap = Eigen::Map<Vector<T>>;
template <class T>
using ConstVectorMap = Eigen::Map<const Vector<T>>;

// What a backward pass does with the parameter gradient buffer.
enum class GradMode {
  overwrite,   // grads <- dL/dparams of this call
  accumulate,  // grads += dL/dparams of this call (e.g. a batch processed in chunks)
  skip,        // parameter gradients are not computed (e.g. only input gradients are wanted)
};

// How a forward pass and the backward pass after it share the work among a pool's threads (the
// results are the same bits either way; only the speed differs).
enum class WorkSplit {
  members,  // each worker owns a contiguous share of the members, with their activations, deltas
            // and parameter gradients: for a backward with parameter gradients (the critic step)
  columns,  // each worker owns every n-th column chunk of every member: for a backward that only
            // wants the input gradient, which sums over the members per column (the actor step)
};

// A non-owning description of a column-major matrix: element (i, j) at data[i + j * ld].
template <class T>
struct View {
  T* data = nullptr;
  Index rows = 0;
  Index cols = 0;
  Index ld = 0;

  View() = default;
  View(T* d, Index r, Index c, Index l) : data(d), rows(r), cols(c), ld(l) {}
  // A writable view converts to a read-only one.
  template <class U>
  requires std::is_same_v<const U, T> View(const View<U>& o)
      : data(o.data), rows(o.rows), cols(o.cols), ld(o.ld) {}

  T& operator()(Index i, Index j) const { return data[i + j * ld]; }
  T* col(Index j) const { return data + j * ld; }
  View block(Index i, Index j, Index r, Index c) const { return {data + i + j * ld, r, c, ld}; }
  View<const T> as_const() const { return {data, rows, cols, ld}; }
};

template <class T>
View<const T> view_of(const ConstMatrixRef<T>& m) {
  return {m.data(), m.rows(), m.cols(), m.outerStride()};
}
template <class T>
View<T> view_of(MatrixRef<T>& m) {
  return {m.data(), m.rows(), m.cols(), m.outerStride()};
}

}  // namespace onsac::nn
