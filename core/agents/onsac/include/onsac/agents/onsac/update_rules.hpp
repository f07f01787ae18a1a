// The ON-SAC update rules as plain functions (spec §2), used by the agent and tested one by one
// against hand computations. Everything here is elementwise bookkeeping around the networks: the
// networks' forward and backward passes live in onsac::nn.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace onsac::agents {

// ---- critic targets ----
//   y_i = r + gamma * m * ( next_i - alpha * log pi(a'|s') ),   no gradient through y_i,
// with next_i = Q_i(s', a') (self [ref]), min_k Q_k(s', a') or mean_k Q_k(s', a').
enum class CriticTarget { self, min, mean };
CriticTarget parse_critic_target(std::string_view name);

// q_next: K x B, column-major with leading dimension ld (row i = critic i, column j = sample j).
// reward, mask, log_prob: the sample's values; each is read at [i * group_stride + j] for critic
// i, so group_stride = B gives every critic its own minibatch (independent_minibatches) and 0 one
// shared minibatch. Writes y (K x B, leading dimension K), or only its rows [first, last) (last
// < 0: K) on the columns [j0, j1) (j1 < 0: B), each with the same operations as in the whole call
// (only those columns of q_next are read); min and mean read every q row.
void td_targets(const float* q_next, std::ptrdiff_t ld, int K, int B, const float* reward,
                const float* mask, const float* log_prob, std::ptrdiff_t group_stride, double alpha,
                double gamma, CriticTarget mode, float* y, int first = 0, int last = -1, int j0 = 0,
                int j1 = -1) noexcept;

// ---- actor weights ----
// L_pi = sum_j c_j (alpha log pi(a~_j|s_j) - Q(s_j, a~_j)) over the R samples of every state of D,
// with, per state s (all its samples share it):
//   numerator [ref]: c_s = w_s m_s / (R sum_s w_s)       (the terminated step masked above only)
//   both:            c_s = w_s m_s / (R sum_s w_s m_s)   (the terminated step dropped)
//   none:            c_s = w_s     / (R sum_s w_s)       (every visited state kept)
// w_s = gamma^t (discounted) or 1 (undiscounted), m_s = 0 for the transition that terminated.
// The same weights give the entropy estimate H = -sum_j c_j log pi(a~_j|s_j).
enum class TerminalMask { numerator, both, none };
TerminalMask parse_terminal_mask(std::string_view name);

// Per-state coefficients c_s (weight, mask: one value per state). Returns sum_s w_s (the
// denominator before masking); a zero denominator gives all-zero coefficients.
double actor_coefficients(std::span<const float> weight, std::span<const float> mask,
                          TerminalMask mode, int repeats, std::span<double> coefficient) noexcept;

// The weight of the state visited at step t of its episode: gamma^t, or 1 when undiscounted.
double state_weight(std::int64_t t, double gamma, bool discounted) noexcept;

// ---- temperature ----
//   L_alpha = alpha * (H - H_target),  one optimizer step on the parameter x, then x clipped.
//   abs [ref]: alpha = |x|, x in [alpha_min, alpha_max];   dL/dx = sign(x) (H - H_target)
//   log:       alpha = exp(x), x in [log alpha_min, log alpha_max];   dL/dx = alpha (H - H_target)
//   fixed:     alpha = alpha_init, never stepped.
enum class Temperature { abs, log, fixed };
Temperature parse_temperature(std::string_view name);

// The parameter x that represents alpha.
float temperature_param(Temperature mode, double alpha) noexcept;
double temperature_alpha(Temperature mode, float x) noexcept;
// dL_alpha / dx.
float temperature_grad(Temperature mode, float x, double entropy, double target_entropy) noexcept;
// x clipped to the parameter interval of [alpha_min, alpha_max].
float clip_temperature(Temperature mode, float x, double alpha_min, double alpha_max) noexcept;

}  // namespace onsac::agents
