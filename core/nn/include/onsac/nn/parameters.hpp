// Operations on flat parameter buffers (a network's params() span): copies for checkpoints and
// target networks, Polyak averaging.
#pragma once

#include <onsac/nn/types.hpp>

#include <algorithm>
#include <cassert>
#include <span>

namespace onsac::nn {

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
