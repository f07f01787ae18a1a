// RMSProp with the variants of optax.rmsprop and torch.optim.RMSprop.
//
// Per element, with gradient g, decay d, step t = 1, 2, ...:
//
//   nu <- d * nu + (1 - d) * g^2                   nu starts at initial_scale (optax; PyTorch: 0)
//   centered:  mu <- d * mu + (1 - d) * g          mu starts at 0
//              s  = nu - mu^2                      (clamped at 0, see below)
//   otherwise: s  = nu
//   eps_in_sqrt (optax, the default):  h = g / sqrt(s + eps)      optax scale_by_rms / _by_stddev
//   otherwise   (PyTorch):             h = g / (sqrt(s) + eps)    torch.optim.RMSprop
//   momentum == 0:  p <- p - lr * h
//   momentum  > 0:  b <- momentum * b + h          b starts at 0 (both libraries)
//                   nesterov (optax trace): p <- p - lr * (h + momentum * b)
//                   otherwise:              p <- p - lr * b
//
// ON-SAC's actor uses the optax default: eps inside the square root, no momentum, not centred,
// accumulator starting at 0 (spec onsac-algorithm.md section 2).
//
// Where the two libraries differ:
// - eps placement: optax (eps_in_sqrt = True) vs PyTorch; `eps_in_sqrt` selects.
// - initial_scale: optax only (PyTorch starts at 0, TF1 at 1).
// - nesterov: optax only (its trace(nesterov=True)); needs momentum > 0 here.
// - momentum and a changing learning rate: PyTorch keeps the learning rate out of the buffer (as
//   here); optax scales by the learning rate before its trace, so the two differ only when the
//   learning rate changes between steps (with a constant rate they are identical).
// - centred: nu - mu^2 >= 0 holds exactly (Cauchy-Schwarz on the EMA weights, also with
//   initial_scale >= 0); float rounding can make it slightly negative, which would give NaN in the
//   PyTorch form. The difference is clamped at 0, which changes nothing else.
//
// Precision: parameters, gradients and state are float32 in memory; each element's step is computed
// in double from them and rounded once where it is stored. PyTorch and optax compute in float32 on
// float32 tensors; the double arithmetic keeps the decay constants exact (0.9 and 0.999 are not
// float32 numbers, and their rounding biases the moment recursions) and rounds once per stored
// value instead of once per operation. See plugins/optim/README.md for the measured accuracy and
// cost. step() allocates nothing.
//
// State: nu, mu (centred only), b (momentum only) and the step count.
#pragma once

#include <onsac/optimizer.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace onsac::optim {

struct RmspropOptions {
  double learning_rate = 1e-3;  // > 0
  double decay = 0.9;           // [0, 1)
  double eps = 1e-8;            // > 0
  bool eps_in_sqrt = true;      // true: optax, false: PyTorch
  double initial_scale = 0.0;   // >= 0, start value of nu
  double momentum = 0.0;        // [0, 1)
  bool nesterov = false;        // needs momentum > 0
  bool centered = false;
};

class Rmsprop final : public Optimizer {
 public:
  static constexpr const char* kName = "rmsprop";
  static constexpr std::uint32_t kFormatVersion = 1;

  // Throws std::invalid_argument for a value outside the documented ranges.
  Rmsprop(std::size_t count, const RmspropOptions& options);

  const RmspropOptions& options() const noexcept { return options_; }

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
  bool centered() const noexcept { return options_.centered; }

  std::size_t count_;
  RmspropOptions options_;
  double lr_;
  std::size_t steps_ = 0;
  std::vector<float> nu_;
  std::vector<float> mu_;   // centred only
  std::vector<float> buf_;  // momentum only
};

}  // namespace onsac::optim
