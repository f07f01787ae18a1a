// One optimizer over a flat parameter vector, made of P optimizers of the same plugin over
// consecutive pieces of it, so that the pieces can be stepped on several threads.
//
// Only for optimizers whose step treats every element on its own (capability "elementwise" of
// the optimizer plugins adam, rmsprop and sgd: per element a fixed function of its parameter,
// gradient, state values, the step count and the hyperparameters). Then stepping the pieces, in
// any order and on any thread, gives bit for bit the parameters and state of one optimizer over
// the whole vector.
//
// The state blob is the one a single optimizer over the whole vector would write, so checkpoints
// do not change: the pieces' blobs must have the built-in optimizers' shared layout (a 56-byte
// header with the parameter count as u64 at byte 32 and the number of state arrays as u32 at byte
// 48, then the arrays of count float32 values one after the other; plugins/optim/common/
// state_blob.hpp). save_state() joins the pieces' arrays under one header with the whole count;
// load_state() splits such a blob and lets every piece check its part (all or nothing).
//
// split_sizes() gives the pieces: a fixed function of the vector size and the piece count, so the
// pieces (and the bits of a result) never depend on the number of threads that step them.
#pragma once

#include <onsac/optimizer.hpp>

#include <cstddef>
#include <memory>
#include <vector>

namespace onsac::agents {

// Sizes of at most `pieces` consecutive pieces of n values: every piece but the last holds the
// same multiple of `align` values (64-byte pieces of floats for align = 16: two threads never write
// the same cache line), the last the rest; no piece is empty (fewer pieces for small n).
std::vector<std::size_t> split_sizes(std::size_t n, std::size_t pieces, std::size_t align = 16);

class PiecewiseOptimizer final : public Optimizer {
 public:
  // The pieces in order, each created for its piece's size, all of one plugin with the same
  // settings. Throws std::invalid_argument for no piece, a missing one, or a state blob that does
  // not have the shared layout.
  explicit PiecewiseOptimizer(std::vector<std::shared_ptr<Optimizer>> pieces);

  std::size_t pieces() const noexcept { return pieces_.size(); }
  std::size_t piece_offset(std::size_t i) const noexcept { return offset_[i]; }
  std::size_t piece_size(std::size_t i) const noexcept { return offset_[i + 1] - offset_[i]; }
  Optimizer& piece(std::size_t i) noexcept { return *pieces_[i]; }
  // One step of piece i alone; params and grads are the WHOLE vectors. Stepping every piece once
  // (in any order, from any threads, each piece from one thread) is one step().
  void step_piece(std::size_t i, float* params, const float* grads) noexcept {
    pieces_[i]->step(params + offset_[i], grads + offset_[i]);
  }

  using Optimizer::step;
  std::size_t size() const noexcept override { return offset_.back(); }
  void step(float* params, const float* grads) noexcept override;
  void reset() noexcept override;
  double learning_rate() const noexcept override;
  void set_learning_rate(double lr) noexcept override;
  std::size_t step_count() const noexcept override;
  std::size_t state_bytes() const noexcept override;
  void save_state(std::byte* out) const noexcept override;
  bool load_state(const std::byte* in, std::size_t bytes) noexcept override;

  static constexpr std::size_t kHeaderBytes = 56;

 private:
  std::vector<std::shared_ptr<Optimizer>> pieces_;
  std::vector<std::size_t> offset_;         // pieces() + 1
  std::size_t arrays_ = 0;                  // state arrays per blob
  mutable std::vector<std::byte> scratch_;  // one piece's blob
};

}  // namespace onsac::agents
