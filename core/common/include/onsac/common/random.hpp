// The project's random numbers: one generator type, seeded reproducibly from the run seed.
//
// Every random stream of a run (reset noise, exploration, minibatch sampling, network init, ...)
// is derived from the run seed and a stream name with Rng::derive(seed, "name"), so streams are
// independent of each other and of the order in which they are created. The generator is
// xoshiro256** (Blackman & Vigna), seeded through SplitMix64; the distributions are written here
// (std::normal_distribution is implementation-defined), so a seed gives the same numbers on every
// platform and compiler.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace onsac {

class Rng {
 public:
  using result_type = std::uint64_t;

  explicit Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  // A generator for the named stream of a run: independent of every other name.
  static Rng derive(std::uint64_t seed, std::string_view stream) noexcept {
    return Rng(seed ^ rotl(fnv1a(stream), 17) ^ 0x9E3779B97F4A7C15ull);
  }

  void reseed(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& w : s_) w = splitmix64(x);
    has_spare_ = false;
  }

  // UniformRandomBitGenerator interface.
  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return ~result_type{0}; }
  result_type operator()() noexcept { return next(); }

  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [low, high).
  double uniform(double low, double high) noexcept { return low + (high - low) * uniform(); }
  // Uniform integer in [0, n), n > 0, without modulo bias (Lemire's method).
  std::uint64_t below(std::uint64_t n) noexcept {
    unsigned __int128 m = static_cast<unsigned __int128>(next()) * n;
    auto low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<unsigned __int128>(next()) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }
  // Standard normal (Marsaglia polar method; pairs are cached).
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  double normal(double mean, double stddev) noexcept { return mean + stddev * normal(); }

  // The full state, for checkpoints (4 words of xoshiro, the cached normal and its flag). No
  // padding, so its bytes are fully determined by the state (checkpoints compare bitwise).
  struct State {
    std::array<std::uint64_t, 4> s;
    double spare;
    std::uint64_t has_spare;
  };
  static_assert(sizeof(State) == 6 * sizeof(std::uint64_t));
  State state() const noexcept {
    return State{s_, has_spare_ ? spare_ : 0.0, has_spare_ ? 1u : 0u};
  }
  void set_state(const State& st) noexcept {
    s_ = st.s;
    spare_ = st.spare;
    has_spare_ = st.has_spare != 0;
  }

  friend bool operator==(const Rng& a, const Rng& b) noexcept {
    return a.s_ == b.s_ && a.has_spare_ == b.has_spare_ && (!a.has_spare_ || a.spare_ == b.spare_);
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  static constexpr std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  static constexpr std::uint64_t fnv1a(std::string_view s) noexcept {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (char c : s) {
      h ^= static_cast<unsigned char>(c);
      h *= 0x100000001b3ull;
    }
    return h;
  }

  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace onsac
