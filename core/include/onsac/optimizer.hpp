// The optimizer contract: what an `optimizer` plugin implements.
//
// An optimizer updates one flat float32 parameter vector in place from a gradient of the same size.
// It is created for a fixed size (onsac_create_request::count) and owns its state (moments, step
// counter), which it can reset, save and restore bit-exactly for checkpoints.
//
// Only raw pointers, sizes and fundamental types cross the boundary; the inline helpers below give
// callers std::span convenience without putting library types into the vtable.
//
// Capability "elementwise" (in the plugin record): step() computes every element from that
// element's parameter, gradient and state values, the step count and the hyperparameters alone,
// and the state blob has the layout of plugins/optim/common/state_blob.hpp. A host may then use
// several optimizers over consecutive pieces of a vector as one (agents::PiecewiseOptimizer).
#pragma once

#include <onsac/visibility.hpp>

#include <cstddef>
#include <span>

namespace onsac {

class ONSAC_INTERFACE Optimizer {
 public:
  virtual ~Optimizer() = default;

  // Number of float parameters this optimizer updates.
  virtual std::size_t size() const noexcept = 0;

  // One update: params <- params - update(grads, state). Both arrays hold size() floats. The
  // gradient is of the loss to *minimise*. Allocates nothing.
  virtual void step(float* params, const float* grads) noexcept = 0;

  // Back to the freshly created state (moments zero, step count zero); hyperparameters are kept.
  virtual void reset() noexcept = 0;

  // The learning rate in use; schedules (e.g. PPO's linear annealing) set it between steps.
  virtual double learning_rate() const noexcept = 0;
  virtual void set_learning_rate(double lr) noexcept = 0;

  // Number of update steps taken since creation or the last reset().
  virtual std::size_t step_count() const noexcept = 0;

  // Serialised state, for checkpoints. save_state writes exactly state_bytes() bytes. load_state
  // returns false (and changes nothing) when the blob was not written by an optimizer of the same
  // plugin and size.
  virtual std::size_t state_bytes() const noexcept = 0;
  virtual void save_state(std::byte* out) const noexcept = 0;
  virtual bool load_state(const std::byte* in, std::size_t bytes) noexcept = 0;

  // Convenience for callers (not part of the ABI: inline, non-virtual).
  void step(std::span<float> params, std::span<const float> grads) noexcept {
    step(params.data(), grads.data());
  }

 protected:
  Optimizer() = default;
  Optimizer(const Optimizer&) = default;
  Optimizer& operator=(const Optimizer&) = default;
};

}  // namespace onsac
