#include <onsac/agents/common/piecewise_optimizer.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

namespace onsac::agents {
namespace {

// The shared blob header (plugins/optim/common/state_blob.hpp): magic at 0, count (u64) at 32,
// step count (u64) at 40, number of arrays (u32) at 48; 56 bytes; then the float32 arrays.
constexpr char kMagic[8] = {'O', 'N', 'S', 'A', 'C', 'O', 'P', 'T'};
constexpr std::size_t kCountAt = 32;
constexpr std::size_t kArraysAt = 48;
constexpr std::size_t kHeader = PiecewiseOptimizer::kHeaderBytes;

template <class T>
T read_at(const std::byte* p, std::size_t at) noexcept {
  T v;
  std::memcpy(&v, p + at, sizeof v);
  return v;
}

template <class T>
void write_at(std::byte* p, std::size_t at, T v) noexcept {
  std::memcpy(p + at, &v, sizeof v);
}

std::size_t blob_bytes(std::size_t arrays, std::size_t count) noexcept {
  return kHeader + arrays * count * sizeof(float);
}

}  // namespace

std::vector<std::size_t> split_sizes(std::size_t n, std::size_t pieces, std::size_t align) {
  if (pieces == 0 || align == 0) throw std::invalid_argument("split_sizes: no pieces");
  std::vector<std::size_t> sizes;
  const std::size_t per = (n + pieces - 1) / pieces;
  const std::size_t step = std::max<std::size_t>(align, (per + align - 1) / align * align);
  for (std::size_t off = 0; off < n; off += step) sizes.push_back(std::min(step, n - off));
  return sizes;
}

PiecewiseOptimizer::PiecewiseOptimizer(std::vector<std::shared_ptr<Optimizer>> pieces)
    : pieces_(std::move(pieces)) {
  if (pieces_.empty()) throw std::invalid_argument("PiecewiseOptimizer: no piece");
  offset_.push_back(0);
  std::vector<std::byte> first;
  std::size_t largest = 0;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    if (!pieces_[i]) throw std::invalid_argument("PiecewiseOptimizer: a piece is missing");
    const std::size_t n = pieces_[i]->size();
    offset_.push_back(offset_.back() + n);
    std::vector<std::byte> blob(pieces_[i]->state_bytes());
    if (blob.size() >= kHeader) pieces_[i]->save_state(blob.data());
    if (i == 0 && blob.size() >= kHeader) arrays_ = read_at<std::uint32_t>(blob.data(), kArraysAt);
    // The shared layout, and the same header as piece 0 apart from the count.
    const bool ok = blob.size() == blob_bytes(arrays_, n) &&
                    std::memcmp(blob.data(), kMagic, sizeof kMagic) == 0 &&
                    read_at<std::uint64_t>(blob.data(), kCountAt) == n &&
                    (i == 0 || (std::memcmp(blob.data(), first.data(), kCountAt) == 0 &&
                                std::memcmp(blob.data() + kCountAt + 8, first.data() + kCountAt + 8,
                                            kHeader - kCountAt - 8) == 0));
    if (!ok)
      throw std::invalid_argument(
          "PiecewiseOptimizer: piece " + std::to_string(i) +
          "'s state is not in the built-in optimizers' layout (or not that of piece 0)");
    if (i == 0) first = std::move(blob);
    largest = std::max(largest, pieces_[i]->state_bytes());
  }
  scratch_.resize(largest);
}

void PiecewiseOptimizer::step(float* params, const float* grads) noexcept {
  for (std::size_t i = 0; i < pieces_.size(); ++i) step_piece(i, params, grads);
}

void PiecewiseOptimizer::reset() noexcept {
  for (auto& p : pieces_) p->reset();
}

double PiecewiseOptimizer::learning_rate() const noexcept { return pieces_[0]->learning_rate(); }

void PiecewiseOptimizer::set_learning_rate(double lr) noexcept {
  for (auto& p : pieces_) p->set_learning_rate(lr);
}

std::size_t PiecewiseOptimizer::step_count() const noexcept { return pieces_[0]->step_count(); }

std::size_t PiecewiseOptimizer::state_bytes() const noexcept { return blob_bytes(arrays_, size()); }

void PiecewiseOptimizer::save_state(std::byte* out) const noexcept {
  const std::size_t n_all = size();
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const std::size_t n = piece_size(i);
    pieces_[i]->save_state(scratch_.data());
    if (i == 0) {
      std::memcpy(out, scratch_.data(), kHeader);
      write_at<std::uint64_t>(out, kCountAt, n_all);
    }
    for (std::size_t r = 0; r < arrays_; ++r)
      std::memcpy(out + kHeader + (r * n_all + offset_[i]) * sizeof(float),
                  scratch_.data() + kHeader + r * n * sizeof(float), n * sizeof(float));
  }
}

bool PiecewiseOptimizer::load_state(const std::byte* in, std::size_t bytes) noexcept {
  const std::size_t n_all = size();
  if (bytes != state_bytes() || std::memcmp(in, kMagic, sizeof kMagic) != 0 ||
      read_at<std::uint64_t>(in, kCountAt) != n_all ||
      read_at<std::uint32_t>(in, kArraysAt) != arrays_)
    return false;
  try {
    // The current states, to undo a partial load.
    std::vector<std::vector<std::byte>> backup(pieces_.size());
    for (std::size_t i = 0; i < pieces_.size(); ++i) {
      backup[i].resize(pieces_[i]->state_bytes());
      pieces_[i]->save_state(backup[i].data());
    }
    for (std::size_t i = 0; i < pieces_.size(); ++i) {
      const std::size_t n = piece_size(i);
      std::memcpy(scratch_.data(), in, kHeader);
      write_at<std::uint64_t>(scratch_.data(), kCountAt, n);
      for (std::size_t r = 0; r < arrays_; ++r)
        std::memcpy(scratch_.data() + kHeader + r * n * sizeof(float),
                    in + kHeader + (r * n_all + offset_[i]) * sizeof(float), n * sizeof(float));
      if (!pieces_[i]->load_state(scratch_.data(), blob_bytes(arrays_, n))) {
        for (std::size_t j = 0; j < i; ++j)
          pieces_[j]->load_state(backup[j].data(), backup[j].size());
        return false;
      }
    }
  } catch (const std::bad_alloc&) {
    return false;
  }
  return true;
}

}  // namespace onsac::agents
