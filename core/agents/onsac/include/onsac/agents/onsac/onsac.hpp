// ON-SAC (Kallel, Tosatto & D'Eramo, "Revisiting On-Policy Deep Reinforcement Learning", EWRL
// 2024): the factory the algorithm table (cli/algorithms.cpp) maps `algorithm = "onsac"` to.
//
// Config: [agent] binds to OnsacConfig (config.hpp); optimizers come from [optimizer.actor]
// (default rmsprop lr 3e-4, decay 0.9, eps 1e-8 inside the square root), [optimizer.critic]
// (default adam lr 3e-4) and [optimizer.temperature] (default: the actor's section). Another role
// is a configuration error. The resolved sections are written into ctx.resolved.
#pragma once

#include <onsac/agents/onsac/config.hpp>
#include <onsac/train/algorithm.hpp>

#include <memory>

namespace onsac::agents {

std::unique_ptr<train::Algorithm> make_onsac(train::AlgorithmContext& ctx);

}  // namespace onsac::agents
