// PPO's minibatch losses and their gradients with respect to the new log-probabilities and
// values (CleanRL ppo_continuous_action.py). M = the minibatch size; every mean is over it.
//
// Clipped surrogate, r_i = exp(new_logp_i - old_logp_i):
//   L_pi = mean_i max(-A_i r_i, -A_i clip(r_i, 1 - c, 1 + c))
//   dL_pi/dnew_logp_i = -A_i r_i / M where the unclipped term is the larger (or equal) one, and 0
//   where the clipped one is strictly larger (then the clip is active and its derivative is 0).
// Diagnostics: approx_kl = mean((r - 1) - log r) (Schulman's k3 estimator), old_approx_kl =
// mean(-log r), clipfrac = fraction of |r - 1| > c.
//
// Value loss, with v_clip_i = V_old_i + clip(v_i - V_old_i, -c, c):
//   clipped:   L_v = 0.5 mean_i max((v_i - R_i)^2, (v_clip_i - R_i)^2)
//   unclipped: L_v = 0.5 mean_i (v_i - R_i)^2
//   dL_v/dv_i = (v_i - R_i) / M where the unclipped term is the larger (or equal) one, 0 otherwise.
//
// Advantage normalisation (per minibatch, torch's unbiased std): (A - mean) / (std + 1e-8).
// Reductions run in double; inputs and gradients are T (float in training, double in tests).
#pragma once

#include <span>

namespace onsac::agents::ppo {

struct PolicyLossStats {
  double loss = 0, approx_kl = 0, old_approx_kl = 0, clipfrac = 0;
};

template <class T>
PolicyLossStats clipped_surrogate(std::span<const T> new_logp, std::span<const T> old_logp,
                                  std::span<const T> advantages, double clip,
                                  std::span<T> d_new_logp);

template <class T>
double value_loss(std::span<const T> values, std::span<const T> old_values,
                  std::span<const T> returns, bool clipped, double clip, std::span<T> d_values);

template <class T>
void normalize_advantages(std::span<const T> advantages, std::span<T> out);

}  // namespace onsac::agents::ppo
