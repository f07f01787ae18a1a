// Orthogonal initialisation (Saxe et al. 2014), as torch.nn.init.orthogonal_ and Flax's
// orthogonal(): W = gain * Q, where Q comes from the QR decomposition of a matrix of standard
// normals with the signs of R's diagonal folded in (so that Q is Haar distributed). For W of shape
// rows x cols, the rows are orthonormal when rows <= cols (W W^T = gain^2 I) and the columns are
// orthonormal otherwise (W^T W = gain^2 I).
//
// The normals come from the caller's onsac::Rng in a fixed order (max(rows, cols) x min(rows, cols)
// values, column-major), and the QR runs in double precision, so a seed gives the same bits on
// every run. Initialisation allocates (it is not part of a training step).
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/nn/types.hpp>

namespace onsac::nn {

template <class T>
void orthogonal_init(View<T> W, double gain, Rng& rng);

}  // namespace onsac::nn
