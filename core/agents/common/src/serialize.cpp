#include <onsac/agents/common/serialize.hpp>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace onsac::agents {

void put_rng(train::Checkpoint& c, const std::string& name, const Rng& rng) {
  const Rng::State s = rng.state();
  const std::array<std::uint64_t, 6> words{
      s.s[0], s.s[1], s.s[2], s.s[3], std::bit_cast<std::uint64_t>(s.spare), s.has_spare ? 1u : 0u};
  c.put_array<std::uint64_t>(name, words);
}

void get_rng(const train::Checkpoint& c, const std::string& name, Rng& rng) {
  std::array<std::uint64_t, 6> w{};
  c.get_array<std::uint64_t>(name, w);
  if (w[5] > 1) throw train::CheckpointError("checkpoint section '" + name + "' is not an Rng");
  rng.set_state(Rng::State{{w[0], w[1], w[2], w[3]}, std::bit_cast<double>(w[4]), w[5] == 1});
}

void put_optimizer(train::Checkpoint& c, const std::string& name, const Optimizer& opt) {
  std::vector<std::byte> blob(opt.state_bytes());
  opt.save_state(blob.data());
  c.put(name, blob);
}

void get_optimizer(const train::Checkpoint& c, const std::string& name, Optimizer& opt) {
  const auto blob = c.get(name);
  if (!opt.load_state(blob.data(), blob.size()))
    throw train::CheckpointError("checkpoint section '" + name +
                                 "' was not written by an optimizer of this plugin and size");
}

std::optional<std::size_t> first_nonfinite(std::span<const float> v) noexcept {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return i;
  return std::nullopt;
}

std::optional<std::size_t> first_nonfinite(std::span<const double> v) noexcept {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return i;
  return std::nullopt;
}

std::string nonfinite_name(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return std::to_string(x);
}

}  // namespace onsac::agents
