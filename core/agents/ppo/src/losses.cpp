#include <onsac/agents/ppo/losses.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace onsac::agents::ppo {

template <class T>
PolicyLossStats clipped_surrogate(std::span<const T> new_logp, std::span<const T> old_logp,
                                  std::span<const T> advantages, double clip,
                                  std::span<T> d_new_logp) {
  const std::size_t m = new_logp.size();
  if (old_logp.size() != m || advantages.size() != m || d_new_logp.size() != m || m == 0)
    throw std::invalid_argument("clipped_surrogate: size mismatch or empty minibatch");
  const double inv_m = 1.0 / static_cast<double>(m);
  PolicyLossStats s;
  std::size_t clipped = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double log_ratio = static_cast<double>(new_logp[i]) - static_cast<double>(old_logp[i]);
    const double r = std::exp(log_ratio);
    const double a = advantages[i];
    const double unclipped = -a * r;
    const double clipped_term = -a * std::clamp(r, 1.0 - clip, 1.0 + clip);
    const bool use_unclipped = unclipped >= clipped_term;
    s.loss += use_unclipped ? unclipped : clipped_term;
    d_new_logp[i] = static_cast<T>(use_unclipped ? -a * r * inv_m : 0.0);
    s.approx_kl += (r - 1.0) - log_ratio;
    s.old_approx_kl += -log_ratio;
    if (std::abs(r - 1.0) > clip) ++clipped;
  }
  s.loss *= inv_m;
  s.approx_kl *= inv_m;
  s.old_approx_kl *= inv_m;
  s.clipfrac = static_cast<double>(clipped) * inv_m;
  return s;
}

template <class T>
double value_loss(std::span<const T> values, std::span<const T> old_values,
                  std::span<const T> returns, bool clipped, double clip, std::span<T> d_values) {
  const std::size_t m = values.size();
  if (old_values.size() != m || returns.size() != m || d_values.size() != m || m == 0)
    throw std::invalid_argument("value_loss: size mismatch or empty minibatch");
  const double inv_m = 1.0 / static_cast<double>(m);
  double loss = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double v = values[i], ret = returns[i];
    const double err = v - ret;
    const double unclipped = err * err;
    bool use_unclipped = true;
    double term = unclipped;
    if (clipped) {
      const double old = old_values[i];
      const double vc = old + std::clamp(v - old, -clip, clip);
      const double c = (vc - ret) * (vc - ret);
      use_unclipped = unclipped >= c;
      term = std::max(unclipped, c);
    }
    loss += term;
    d_values[i] = static_cast<T>(use_unclipped ? err * inv_m : 0.0);
  }
  return 0.5 * loss * inv_m;
}

template <class T>
void normalize_advantages(std::span<const T> advantages, std::span<T> out) {
  const std::size_t m = advantages.size();
  if (out.size() != m) throw std::invalid_argument("normalize_advantages: size mismatch");
  if (m == 0) return;
  double mean = 0;
  for (const T a : advantages) mean += a;
  mean /= static_cast<double>(m);
  double q = 0;
  for (const T a : advantages) q += (a - mean) * (a - mean);
  // torch.std is the unbiased estimate; one sample has none (torch gives NaN): use 0.
  const double sd = m > 1 ? std::sqrt(q / static_cast<double>(m - 1)) : 0.0;
  for (std::size_t i = 0; i < m; ++i) out[i] = static_cast<T>((advantages[i] - mean) / (sd + 1e-8));
}

#define ONSAC_PPO_LOSSES(T)                                                                       \
  template PolicyLossStats clipped_surrogate<T>(std::span<const T>, std::span<const T>,           \
                                                std::span<const T>, double, std::span<T>);        \
  template double value_loss<T>(std::span<const T>, std::span<const T>, std::span<const T>, bool, \
                                double, std::span<T>);                                            \
  template void normalize_advantages<T>(std::span<const T>, std::span<T>);
ONSAC_PPO_LOSSES(float)
ONSAC_PPO_LOSSES(double)
#undef ONSAC_PPO_LOSSES

}  // namespace onsac::agents::ppo
