// Adam, and AdamW's decoupled weight decay, with optax semantics (optax.adam / optax.adamw:
// scale_by_adam, add_decayed_weights, scale_by_learning_rate), which torch.optim.Adam / AdamW
// share with eps_root = 0.
//
// Per element, with gradient g, parameter p (before this step), step t = 1, 2, ...:
//
//   m <- b1 * m + (1 - b1) * g                     m, v start at 0
//   v <- b2 * v + (1 - b2) * g^2
//   bias_correction:  m_hat = m / (1 - b1^t),  v_hat = v / (1 - b2^t)
//   otherwise:        m_hat = m,               v_hat = v
//   u  = m_hat / (sqrt(v_hat + eps_root) + eps)    optax: eps_root inside, eps outside the sqrt
//   p <- p - lr * (u + weight_decay * p)           decoupled (AdamW): the decay uses the
//                                                  pre-step p, not the gradient; the same as
//                                                  torch's p *= 1 - lr * wd, then the Adam step.
//
// torch.optim.Adam(W) computes the same u as sqrt(v) / sqrt(1 - b2^t) + eps in the denominator and
// lr / (1 - b1^t) as the step size, which is the same value (eps_root = 0).
//
// Precision: parameters, gradients and state are float32 in memory; each element's step is computed
// in double from them and rounded once where it is stored. PyTorch and optax compute in float32 on
// float32 tensors; the double arithmetic keeps the decay constants exact (0.9 and 0.999 are not
// float32 numbers, and their rounding biases the moment recursions) and rounds once per stored
// value instead of once per operation. See plugins/optim/README.md for the measured accuracy and
// cost. step() allocates nothing.
//
// State: m, v and the step count.
#pragma once

#include <onsac/optimizer.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace onsac::optim {

struct AdamOptions {
  double learning_rate = 1e-3;  // > 0
  double b1 = 0.9;              // [0, 1)
  double b2 = 0.999;            // [0, 1)
  double eps = 1e-8;            // > 0, outside the square root
  double eps_root = 0.0;        // >= 0, inside the square root (optax)
  bool bias_correction = true;
  double weight_decay = 0.0;  // >= 0, decoupled (AdamW)
};

class Adam final : public Optimizer {
 public:
  static constexpr const char* kName = "adam";
  static constexpr std::uint32_t kFormatVersion = 1;

  // Throws std::invalid_argument for a value outside the documented ranges.
  Adam(std::size_t count, const AdamOptions& options);

  const AdamOptions& options() const noexcept { return options_; }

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
  std::size_t count_;
  AdamOptions options_;
  double lr_;
  std::size_t steps_ = 0;
  std::vector<float> m_;
  std::vector<float> v_;
};

}  // namespace onsac::optim
