// The observation an env reaches after a fixed, smooth action sequence from its reset state: for
// tests that show an engine parameter reaches the simulation (a different trajectory) and that a
// configuration repeats (the same bits).
#pragma once

#include <onsac/env/env.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace onsac::test {

// Component i of the sequence's action at step t.
inline double probe_action(int t, std::size_t i) {
  return 0.5 * std::sin(0.3 * t + static_cast<double>(i));
}

inline std::vector<double> observation_after(env::Env& env, int steps = 25) {
  std::vector<double> obs(env.observation_size()), act(env.action_size());
  env.reset(obs);
  for (int t = 0; t < steps; ++t) {
    for (std::size_t i = 0; i < act.size(); ++i) act[i] = probe_action(t, i);
    env.step(act, obs);
  }
  return obs;
}

}  // namespace onsac::test
