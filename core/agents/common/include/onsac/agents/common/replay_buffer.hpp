// A FIFO replay buffer of transitions (s, a, r, s', m), m = 0 when s' is terminal (1 otherwise,
// also at a time-limit truncation), stored as float32 columns so that a minibatch is gathered
// straight into a network's column-major input.
//
// Slots are physical positions in [0, size()); once the buffer is full, add() overwrites the
// oldest transition (slot_of_age(0)). sample() draws slots uniformly WITH replacement. Nothing
// allocates after construction; save()/load() write and read exactly the stored transitions
// plus the write position, so a restored buffer behaves bit-identically.
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/train/checkpoint.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace onsac::agents {

class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t capacity, std::size_t obs_dim, std::size_t action_dim);

  std::size_t capacity() const noexcept { return capacity_; }
  std::size_t size() const noexcept { return size_; }
  std::size_t obs_dim() const noexcept { return obs_dim_; }
  std::size_t action_dim() const noexcept { return action_dim_; }
  bool empty() const noexcept { return size_ == 0; }

  // Appends a transition (obs_dim, action_dim, obs_dim values), overwriting the oldest when full.
  void add(const float* obs, const float* action, float reward, const float* next_obs,
           float mask) noexcept;
  // Forgets every transition (storage is kept).
  void clear() noexcept;

  // The slot of the transition with the given age rank: 0 = oldest, size() - 1 = newest.
  std::size_t slot_of_age(std::size_t age) const noexcept;

  const float* obs(std::size_t slot) const noexcept { return &obs_[slot * obs_dim_]; }
  const float* action(std::size_t slot) const noexcept { return &action_[slot * action_dim_]; }
  const float* next_obs(std::size_t slot) const noexcept { return &next_obs_[slot * obs_dim_]; }
  float reward(std::size_t slot) const noexcept { return reward_[slot]; }
  float mask(std::size_t slot) const noexcept { return mask_[slot]; }

  // Fills `slots` with slots drawn uniformly with replacement from [0, size()); size() > 0.
  void sample(Rng& rng, std::span<std::uint32_t> slots) const noexcept;

  // Sections "<prefix>/..." of a checkpoint. load() throws train::CheckpointError when the
  // stored buffer has other dimensions or a larger size than this one's capacity.
  void save(train::Checkpoint& checkpoint, const std::string& prefix) const;
  void load(const train::Checkpoint& checkpoint, const std::string& prefix);

 private:
  std::size_t capacity_, obs_dim_, action_dim_;
  std::size_t size_ = 0, head_ = 0;  // head_: the slot the next add() writes
  std::vector<float> obs_, action_, next_obs_, reward_, mask_;
};

}  // namespace onsac::agents
