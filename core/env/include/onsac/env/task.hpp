// A task: observation, reward, termination, reset distribution and time limit, written once
// against the physics contract (onsac::Physics) and never against an engine.
//
// Lifecycle, driven by onsac::env::Env:
//   bind(physics)            once: look every joint, body, site and quantity up by name; throws
//                            BindError listing everything that is missing;
//   sample_reset(rng, ...)   per episode: the reset state, drawn in Gymnasium's order;
//   observe(physics, obs)    after reset and after every step;
//   before_step(physics)     right before the substeps (e.g. x before the step);
//   after_step(...)          reward, termination and the info values, from the post-step state.
#pragma once

#include <onsac/common/random.hpp>
#include <onsac/physics.hpp>

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace onsac::env {

// Thrown when the model lacks what a task needs; the message lists every missing name.
class BindError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One named part of the observation vector, e.g. {"qpos[1:6]", 5}.
struct ObsSegment {
  std::string name;
  std::size_t size = 0;
};

struct Outcome {
  double reward = 0.0;
  bool terminated = false;
};

class Task {
 public:
  virtual ~Task() = default;

  virtual std::string_view id() const noexcept = 0;
  virtual std::int32_t frame_skip() const noexcept = 0;
  virtual std::int32_t max_episode_steps() const noexcept = 0;

  virtual void bind(Physics& physics) = 0;
  // Names of the joints the actions drive, in action order (an actuator is found by its joint).
  virtual std::span<const std::string> action_joints() const noexcept = 0;
  virtual std::span<const ObsSegment> observation_layout() const noexcept = 0;
  std::size_t observation_size() const noexcept;
  // Names of the info values after_step() writes, in order (x_velocity, reward_forward, ...).
  virtual std::span<const std::string> info_names() const noexcept = 0;
  // Indices (into info_names) of the values Gymnasium also reports after a reset.
  virtual std::span<const std::size_t> reset_info() const noexcept = 0;

  // Writes the reset state. qpos0 is the model's reference configuration.
  virtual void sample_reset(Rng& rng, std::span<const double> qpos0, std::span<double> qpos,
                            std::span<double> qvel) = 0;
  virtual void observe(const Physics& physics, std::span<double> obs) = 0;
  // Writes the reset-info values (all info_names entries; the env keeps only reset_info()).
  virtual void reset_info_values(const Physics& physics, std::span<double> info) = 0;
  virtual void before_step(const Physics& physics) = 0;
  virtual Outcome after_step(const Physics& physics, std::span<const double> action,
                             std::span<const double> obs, std::span<double> info) = 0;
};

}  // namespace onsac::env
