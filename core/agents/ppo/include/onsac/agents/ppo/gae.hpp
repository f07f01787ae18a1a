// Generalised advantage estimation (Schulman et al. 2016) over a rollout of T steps of E
// environments, laid out step-major as CleanRL's buffers: sample i = t * E + e.
//
// Per sample i of env e at step t:
//   delta_i = r_i + gamma * (1 - terminated_i) * next_value_i - value_i
//   A_i     = delta_i + gamma * lambda * (1 - episode_end_i) * A_{i+E}     (A_{T*E+e} = 0)
//   R_i     = A_i + value_i  (the value target)
// next_value_i is V of the state that followed step i: value_{i+E} inside an episode, V of the
// final observation at a truncation (time limit), anything at a termination (it is multiplied by
// 0), and the bootstrap V(s_T) for the last step. episode_end_i = terminated_i or truncated_i: no
// advantage flows back across an episode boundary. Treating a truncation as a termination
// (CleanRL) is terminated_i = episode_end_i. Accumulation is in double.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace onsac::agents::ppo {

struct GaeInput {
  std::span<const float> rewards, values, next_values;
  std::span<const std::uint8_t> terminated, episode_end;
  std::size_t num_steps = 0, num_envs = 0;
};

// Writes advantages and returns (num_steps * num_envs values each).
void compute_gae(const GaeInput& in, double gamma, double lambda, std::span<float> advantages,
                 std::span<float> returns);

}  // namespace onsac::agents::ppo
