// Small helpers every agent needs for checkpoints and its NaN guard.
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/optimizer.hpp>
#include <onsac/train/checkpoint.hpp>

#include <cstddef>
#include <optional>
#include <span>
#include <string>

namespace onsac::agents {

// A generator's full state as one section (a fixed layout of six u64 words, no padding bytes).
void put_rng(train::Checkpoint& checkpoint, const std::string& name, const Rng& rng);
// Restores it; throws train::CheckpointError when the section is missing or malformed.
void get_rng(const train::Checkpoint& checkpoint, const std::string& name, Rng& rng);

// An optimizer's state blob (Optimizer::save_state) as one section, and back; load throws
// train::CheckpointError naming the section when the optimizer rejects the blob (another plugin,
// size or variant).
void put_optimizer(train::Checkpoint& checkpoint, const std::string& name, const Optimizer& opt);
void get_optimizer(const train::Checkpoint& checkpoint, const std::string& name, Optimizer& opt);

// The index of the first NaN or infinity in `values`, if any.
std::optional<std::size_t> first_nonfinite(std::span<const float> values) noexcept;
std::optional<std::size_t> first_nonfinite(std::span<const double> values) noexcept;
// "nan", "inf" or "-inf" for a non-finite value (the value itself printed otherwise).
std::string nonfinite_name(double value);

}  // namespace onsac::agents
