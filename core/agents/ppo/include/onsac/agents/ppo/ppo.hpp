// The PPO baseline (algorithm = "ppo"): [agent] -> PpoConfig (config.hpp), [optimizer.agent] ->
// the optimizer plugin (default adam, learning_rate 3e-4, eps 1e-5), num_envs training
// environments from the context.
#pragma once

#include <onsac/train/algorithm.hpp>

#include <memory>

namespace onsac::agents {

std::unique_ptr<train::Algorithm> make_ppo(train::AlgorithmContext& ctx);

}  // namespace onsac::agents
