#include <onsac/agents/common/replay_buffer.hpp>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace onsac::agents {

ReplayBuffer::ReplayBuffer(std::size_t capacity, std::size_t obs_dim, std::size_t action_dim)
    : capacity_(capacity), obs_dim_(obs_dim), action_dim_(action_dim) {
  if (capacity == 0 || obs_dim == 0 || action_dim == 0)
    throw std::invalid_argument("ReplayBuffer: capacity and dimensions must be positive");
  if (capacity > 0xFFFFFFFFull)
    throw std::invalid_argument("ReplayBuffer: capacity must fit 32-bit slot indices");
  obs_.assign(capacity * obs_dim, 0.0f);
  next_obs_.assign(capacity * obs_dim, 0.0f);
  action_.assign(capacity * action_dim, 0.0f);
  reward_.assign(capacity, 0.0f);
  mask_.assign(capacity, 0.0f);
}

void ReplayBuffer::add(const float* obs, const float* action, float reward, const float* next_obs,
                       float mask) noexcept {
  std::copy_n(obs, obs_dim_, &obs_[head_ * obs_dim_]);
  std::copy_n(next_obs, obs_dim_, &next_obs_[head_ * obs_dim_]);
  std::copy_n(action, action_dim_, &action_[head_ * action_dim_]);
  reward_[head_] = reward;
  mask_[head_] = mask;
  head_ = head_ + 1 == capacity_ ? 0 : head_ + 1;
  size_ = std::min(size_ + 1, capacity_);
}

void ReplayBuffer::clear() noexcept {
  size_ = 0;
  head_ = 0;
}

std::size_t ReplayBuffer::slot_of_age(std::size_t age) const noexcept {
  // Not full: slots 0..size-1 in insertion order. Full: the oldest is at head_.
  return size_ < capacity_ ? age : (head_ + age) % capacity_;
}

void ReplayBuffer::sample(Rng& rng, std::span<std::uint32_t> slots) const noexcept {
  for (auto& s : slots) s = static_cast<std::uint32_t>(rng.below(size_));
}

void ReplayBuffer::save(train::Checkpoint& c, const std::string& p) const {
  const std::array<std::uint64_t, 5> dims{capacity_, obs_dim_, action_dim_, size_, head_};
  c.put_array<std::uint64_t>(p + "/dims", dims);
  c.put_array<float>(p + "/obs", std::span(obs_).first(size_ * obs_dim_));
  c.put_array<float>(p + "/next_obs", std::span(next_obs_).first(size_ * obs_dim_));
  c.put_array<float>(p + "/action", std::span(action_).first(size_ * action_dim_));
  c.put_array<float>(p + "/reward", std::span(reward_).first(size_));
  c.put_array<float>(p + "/mask", std::span(mask_).first(size_));
}

void ReplayBuffer::load(const train::Checkpoint& c, const std::string& p) {
  std::array<std::uint64_t, 5> dims{};
  c.get_array<std::uint64_t>(p + "/dims", dims);
  if (dims[0] != capacity_ || dims[1] != obs_dim_ || dims[2] != action_dim_ ||
      dims[3] > capacity_ || dims[4] >= capacity_ || (dims[3] < capacity_ && dims[4] != dims[3]))
    throw train::CheckpointError(
        "checkpoint replay buffer '" + p + "' (capacity " + std::to_string(dims[0]) + ", obs " +
        std::to_string(dims[1]) + ", action " + std::to_string(dims[2]) +
        ") does not match this run's (capacity " + std::to_string(capacity_) + ", obs " +
        std::to_string(obs_dim_) + ", action " + std::to_string(action_dim_) + ")");
  const std::size_t n = dims[3];
  c.get_array<float>(p + "/obs", std::span(obs_).first(n * obs_dim_));
  c.get_array<float>(p + "/next_obs", std::span(next_obs_).first(n * obs_dim_));
  c.get_array<float>(p + "/action", std::span(action_).first(n * action_dim_));
  c.get_array<float>(p + "/reward", std::span(reward_).first(n));
  c.get_array<float>(p + "/mask", std::span(mask_).first(n));
  size_ = n;
  head_ = dims[4];
}

}  // namespace onsac::agents
