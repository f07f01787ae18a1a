// The uniform random policy as an algorithm: it learns nothing. It is the reference point of
// normalised scores ((score - random) / (reference - random)) and the cheapest end-to-end check of
// the training loop.
#pragma once

#include <onsac/train/algorithm.hpp>

#include <memory>

namespace onsac::agents {

std::unique_ptr<train::Algorithm> make_random(train::AlgorithmContext& ctx);

}  // namespace onsac::agents
