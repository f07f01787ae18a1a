// Actions of a squashed policy live in [-1, 1]^A; the environment's box is [low, high]. With
// rescaling on, a policy action u becomes the affine image low + (u + 1) (high - low) / 2 (kept
// inside [low, high] against rounding); off, u is handed to the environment as it is (the engine
// clamps controls to their ctrlrange). Log-probabilities stay in the [-1, 1] space: the affine map
// only shifts them by a constant, which changes no gradient.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace onsac::agents {

class ActionScaler {
 public:
  ActionScaler() = default;
  // Throws std::invalid_argument when rescaling is asked for and a bound is not finite or
  // low >= high.
  ActionScaler(std::span<const double> low, std::span<const double> high, bool rescale);

  std::size_t size() const noexcept { return center_.size(); }
  bool rescaling() const noexcept { return rescale_; }

  // out[i] = the environment action for unit[i] in [-1, 1].
  void to_env(const float* unit, double* out) const noexcept;

 private:
  bool rescale_ = false;
  std::vector<double> low_, high_, center_, half_;
};

}  // namespace onsac::agents
