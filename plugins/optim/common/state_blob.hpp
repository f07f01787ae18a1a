// Serialised optimizer state, shared by the sgd, adam and rmsprop plugins.
//
// Layout of a blob (native byte order, no padding, read and written with memcpy so the buffer needs
// no particular alignment):
//
//   offset  size  field
//        0     8  magic "ONSACOPT"
//        8    16  plugin name, NUL-padded ("adam", "rmsprop", "sgd")
//       24     4  format version (uint32)
//       28     4  variant (uint32): which state arrays are present, plugin-defined bit set
//       32     8  count: parameters per array (uint64)
//       40     8  step count (uint64)
//       48     4  number of arrays (uint32)
//       52     4  reserved, 0
//       56        arrays * count float32 values, array after array
//
// A reader accepts a blob only when every header field matches what it expects and the byte count
// is exact; otherwise it returns false before writing anything. Hyperparameters (learning rate,
// decays) are not part of the state: they come from the configuration.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string_view>

namespace onsac::optim {

inline constexpr std::size_t kStateHeaderBytes = 56;
inline constexpr std::size_t kStateNameBytes = 16;

// What a blob must say about itself to be accepted.
struct StateKind {
  std::string_view plugin;  // at most kStateNameBytes - 1 characters
  std::uint32_t format_version = 1;
  std::uint32_t variant = 0;
  std::uint64_t count = 0;
  std::uint32_t arrays = 0;
};

constexpr std::size_t state_blob_bytes(const StateKind& kind) noexcept {
  return kStateHeaderBytes + static_cast<std::size_t>(kind.arrays) *
                                 static_cast<std::size_t>(kind.count) * sizeof(float);
}

// Writes exactly state_blob_bytes(kind) bytes. `arrays` must hold kind.arrays spans of kind.count
// floats each.
void write_state_blob(std::byte* out, const StateKind& kind, std::uint64_t steps,
                      std::initializer_list<std::span<const float>> arrays) noexcept;

// Checks the header and size; on success copies the arrays into `arrays` (kind.arrays spans of
// kind.count floats), stores the step count and returns true. On failure returns false and writes
// nothing.
bool read_state_blob(const std::byte* in, std::size_t bytes, const StateKind& kind,
                     std::uint64_t& steps, std::initializer_list<std::span<float>> arrays) noexcept;

}  // namespace onsac::optim
