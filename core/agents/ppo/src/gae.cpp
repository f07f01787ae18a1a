#include <onsac/agents/ppo/gae.hpp>

#include <stdexcept>

namespace onsac::agents::ppo {

void compute_gae(const GaeInput& in, double gamma, double lambda, std::span<float> advantages,
                 std::span<float> returns) {
  const std::size_t n = in.num_steps * in.num_envs;
  if (in.rewards.size() != n || in.values.size() != n || in.next_values.size() != n ||
      in.terminated.size() != n || in.episode_end.size() != n || advantages.size() != n ||
      returns.size() != n)
    throw std::invalid_argument("compute_gae: every array must hold num_steps * num_envs values");
  for (std::size_t e = 0; e < in.num_envs; ++e) {
    double next_adv = 0.0;
    for (std::size_t t = in.num_steps; t-- > 0;) {
      const std::size_t i = t * in.num_envs + e;
      const double not_term = in.terminated[i] ? 0.0 : 1.0;
      const double not_end = in.episode_end[i] ? 0.0 : 1.0;
      const double v = in.values[i];
      const double delta = in.rewards[i] + gamma * not_term * in.next_values[i] - v;
      const double a = delta + gamma * lambda * not_end * next_adv;
      advantages[i] = static_cast<float>(a);
      returns[i] = static_cast<float>(a + v);
      next_adv = a;
    }
  }
}

}  // namespace onsac::agents::ppo
