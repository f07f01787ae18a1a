#include "algorithms.hpp"

#include <onsac/agents/onsac/config.hpp>
#include <onsac/agents/onsac/onsac.hpp>
#include <onsac/agents/ppo/config.hpp>
#include <onsac/agents/ppo/ppo.hpp>
#include <onsac/agents/random/random_agent.hpp>

#include <vector>

namespace onsac::cli {

std::span<const AlgorithmEntry> algorithms() {
  static const std::vector<AlgorithmEntry> table = {
      {"onsac", "ON-SAC (Kallel, Tosatto & D'Eramo, EWRL 2024): on-policy soft actor-critic",
       [](train::AlgorithmContext& ctx) { return agents::make_onsac(ctx); },
       [] { return config::describe<agents::OnsacConfig>(); }},
      {"random", "the uniform random policy (a baseline; learns nothing)",
       [](train::AlgorithmContext& ctx) { return agents::make_random(ctx); },
       [] { return std::vector<config::KeyDoc>{}; }},
      {"ppo", "PPO (CleanRL ppo_continuous_action; the paper's baseline)",
       [](train::AlgorithmContext& ctx) { return agents::make_ppo(ctx); },
       [] { return config::describe<agents::PpoConfig>(); }},
  };
  return table;
}

std::string algorithm_names() {
  std::string names;
  for (const auto& a : algorithms()) names += (names.empty() ? "" : ", ") + std::string(a.name);
  return names;
}

const AlgorithmEntry* find_algorithm(std::string_view name) {
  for (const auto& a : algorithms())
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace onsac::cli
