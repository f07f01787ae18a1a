// Stochastic gradient descent with optional (Nesterov) momentum, PyTorch semantics
// (torch.optim.SGD, weight_decay = 0, maximize = False).
//
// Per element, with gradient g, momentum m, dampening d, learning rate lr, step t = 1, 2, ...:
//
//   momentum == 0:   p <- p - lr * g                          (no state)
//   momentum  > 0:   b <- g                          if t == 1 (PyTorch: the buffer is the first
//                    b <- m * b + (1 - d) * g        if t  > 1  gradient, undampened)
//                    nesterov:  p <- p - lr * (g + m * b)
//                    otherwise: p <- p - lr * b
//
// As in PyTorch, Nesterov needs momentum > 0 and dampening == 0 (the constructor throws
// otherwise). optax.sgd(momentum, nesterov) equals this with d = 0, except that optax's trace
// starts from 0 (b_1 = g as well, since 0 * m + g = g) and folds the learning rate in after the
// trace, which only differs when the learning rate changes between steps.
//
// Precision: parameters, gradients and state are float32 in memory; each element's step is computed
// in double from them and rounded once where it is stored. PyTorch and optax compute in float32 on
// float32 tensors; the double arithmetic keeps the decay constants exact (0.9 and 0.999 are not
// float32 numbers, and their rounding biases the moment recursions) and rounds once per stored
// value instead of once per operation. See plugins/optim/README.md for the measured accuracy and
// cost. step() allocates nothing.
//
// State: the momentum buffer (absent when momentum == 0) and the step count.
#pragma once

#include <onsac/optimizer.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace onsac::optim {

struct SgdOptions {
  double learning_rate = 1e-3;  // > 0
  double momentum = 0.0;        // [0, 1)
  bool nesterov = false;
  double dampening = 0.0;  // [0, 1]
};

class Sgd final : public Optimizer {
 public:
  static constexpr const char* kName = "sgd";
  static constexpr std::uint32_t kFormatVersion = 1;

  // Throws std::invalid_argument for a value outside the documented ranges.
  Sgd(std::size_t count, const SgdOptions& options);

  const SgdOptions& options() const noexcept { return options_; }

  using Optimizer::step;  // the std::span overload
  std::size_t size() const noexcept override { return count_; }
  void step(float* params, const float* grads) noexcept override;
  void reset() noexcept override;
  double learning_rate() const noexcept override { return lr_; }
  void set_learning_rate(double lr) noexcept override { lr_ = lr; }
  std::size_t step_count() const noexcept override { return steps_; }
  std::size_t state_bytes() const noexcept override;
  void save_state(std::byte* out) const noexcept override;
  bool load_state(const std::byte* in, std::size_t bytes) noexcept override;

 private:
  bool has_momentum() const noexcept { return options_.momentum > 0.0; }

  std::size_t count_;
  SgdOptions options_;
  double lr_;
  std::size_t steps_ = 0;
  std::vector<float> buf_;  // momentum buffer; empty without momentum
};

}  // namespace onsac::optim
