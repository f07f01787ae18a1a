// Operations on flat parameter buffers (a network's params() span): copies for checkpoints and
// target networks, Polyak averaging.
#pragma once

#include <onsac/nn/types.hpp>

#include <algorithm>
#include <cassert>
#include <span>
#include <vector>

namespace onsac::nn {

// Storage of a network's flat parameter (or gradient) buffer: 64-byte aligned, so that the weight
// matrices (whose offsets are multiples of 16 floats for the usual sizes) start on cache lines and
// the kernels' vector loads do not straddle two lines. Caller-provided storage (Mlp's external
// constructor) should be aligned the same way for full speed.
template <class T>
using ParamBuffer = std::vector<T, Eigen::aligned_allocator<T>>;

template <class T>
void copy_params(std::span<const T> src, std::span<T> dst) noexcept {
  assert(src.size() == dst.size());
  std::copy(src.begin(), src.end(), dst.begin());
}

// target <- (1 - tau) * target + tau * source (tau = 1 copies, tau = 0 keeps the target).
template <class T>
void polyak_update(std::span<T> target, std::span<const T> source, T tau) noexcept {
  assert(target.size() == source.size());
  VectorMap<T> t(target.data(), static_cast<Index>(target.size()));
  const ConstVectorMap<T> s(source.data(), static_cast<Index>(source.size()));
  t = (T(1) - tau) * t + tau * s;
}

}  // namespace onsac::nn
