// Architecture of an MLP (and of every member of an ensemble).
#pragma once

#include <onsac/nn/types.hpp>

#include <cmath>
#include <vector>

namespace onsac::nn {

// input_dim -> hidden[0] -> ... -> hidden[n-1] -> output_dim. Every hidden layer is
// dense -> [LayerNorm] -> tanh; the output layer is dense (linear).
struct MlpSpec {
  Index input_dim = 0;
  std::vector<Index> hidden;
  Index output_dim = 0;
  bool layer_norm = false;              // LayerNorm before every hidden tanh
  double layer_norm_eps = 1e-6;         // Flax's default (PyTorch uses 1e-5)
  double hidden_gain = std::sqrt(2.0);  // orthogonal-init gain of the hidden layers
  double output_gain = 1.0;             // orthogonal-init gain of the output layer

  Index num_layers() const { return static_cast<Index>(hidden.size()) + 1; }
  Index layer_in(Index l) const {
    return l == 0 ? input_dim : hidden[static_cast<std::size_t>(l - 1)];
  }
  Index layer_out(Index l) const {
    return l + 1 == num_layers() ? output_dim : hidden[static_cast<std::size_t>(l)];
  }
  bool layer_hidden(Index l) const { return l + 1 < num_layers(); }
};

}  // namespace onsac::nn
