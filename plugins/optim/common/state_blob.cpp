#include "common/state_blob.hpp"

#include <algorithm>
#include <cstring>

namespace onsac::optim {
namespace {

constexpr char kMagic[8] = {'O', 'N', 'S', 'A', 'C', 'O', 'P', 'T'};

struct Header {
  char magic[8];
  char name[kStateNameBytes];
  std::uint32_t format_version;
  std::uint32_t variant;
  std::uint64_t count;
  std::uint64_t steps;
  std::uint32_t arrays;
  std::uint32_t reserved;
};
static_assert(sizeof(Header) == kStateHeaderBytes, "the blob header has no padding");

Header make_header(const StateKind& kind, std::uint64_t steps) noexcept {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  const std::size_t n = std::min(kind.plugin.size(), kStateNameBytes - 1);
  std::memcpy(h.name, kind.plugin.data(), n);  // the rest stays zero
  h.format_version = kind.format_version;
  h.variant = kind.variant;
  h.count = kind.count;
  h.steps = steps;
  h.arrays = kind.arrays;
  h.reserved = 0;
  return h;
}

}  // namespace

void write_state_blob(std::byte* out, const StateKind& kind, std::uint64_t steps,
                      std::initializer_list<std::span<const float>> arrays) noexcept {
  const Header h = make_header(kind, steps);
  std::memcpy(out, &h, sizeof h);
  std::byte* p = out + sizeof h;
  for (std::span<const float> a : arrays) {
    if (a.empty()) continue;  // an empty vector's data() may be null, which memcpy must not get
    std::memcpy(p, a.data(), a.size_bytes());
    p += a.size_bytes();
  }
}

bool read_state_blob(const std::byte* in, std::size_t bytes, const StateKind& kind,
                     std::uint64_t& steps,
                     std::initializer_list<std::span<float>> arrays) noexcept {
  if (in == nullptr || bytes != state_blob_bytes(kind) || arrays.size() != kind.arrays)
    return false;
  Header h;
  std::memcpy(&h, in, sizeof h);
  const Header expected = make_header(kind, h.steps);
  // Every field but the step count must match exactly (name bytes included, so "adam" does not
  // accept a blob named "adamw").
  if (std::memcmp(&h, &expected, sizeof h) != 0) return false;
  for (std::span<float> a : arrays) {
    if (a.size() != kind.count) return false;
  }
  const std::byte* p = in + sizeof h;
  for (std::span<float> a : arrays) {
    if (a.empty()) continue;
    std::memcpy(a.data(), p, a.size_bytes());
    p += a.size_bytes();
  }
  steps = h.steps;
  return true;
}

}  // namespace onsac::optim
