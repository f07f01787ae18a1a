#include <onsac/agents/common/action_scaler.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace onsac::agents {

ActionScaler::ActionScaler(std::span<const double> low, std::span<const double> high, bool rescale)
    : rescale_(rescale), low_(low.begin(), low.end()), high_(high.begin(), high.end()) {
  if (low.size() != high.size())
    throw std::invalid_argument("ActionScaler: low and high differ in size");
  center_.resize(low.size());
  half_.resize(low.size());
  for (std::size_t i = 0; i < low.size(); ++i) {
    if (rescale && !(std::isfinite(low[i]) && std::isfinite(high[i]) && low[i] < high[i]))
      throw std::invalid_argument("action dimension " + std::to_string(i) + " has bounds [" +
                                  std::to_string(low[i]) + ", " + std::to_string(high[i]) +
                                  "], which cannot be rescaled to; turn action rescaling off");
    center_[i] = 0.5 * (low[i] + high[i]);
    half_[i] = 0.5 * (high[i] - low[i]);
  }
}

void ActionScaler::to_env(const float* unit, double* out) const noexcept {
  const std::size_t n = center_.size();
  if (!rescale_) {
    for (std::size_t i = 0; i < n; ++i) out[i] = unit[i];
    return;
  }
  for (std::size_t i = 0; i < n; ++i)
    out[i] = std::clamp(center_[i] + half_[i] * static_cast<double>(unit[i]), low_[i], high_[i]);
}

}  // namespace onsac::agents
