// The table of training algorithms: `algorithm = "<name>"` in a config selects one.
#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/train/algorithm.hpp>

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace onsac::cli {

struct AlgorithmEntry {
  std::string_view name;
  std::string_view description;
  train::AlgorithmFactory factory;
  std::vector<config::KeyDoc> (*agent_keys)();  // its [agent] keys (`onsac config --describe`)
};

std::span<const AlgorithmEntry> algorithms();
// nullptr when unknown.
const AlgorithmEntry* find_algorithm(std::string_view name);
// The names, in table order: "onsac, random, ppo".
std::string algorithm_names();

}  // namespace onsac::cli
