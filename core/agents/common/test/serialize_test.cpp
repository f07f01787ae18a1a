#include <onsac/agents/common/serialize.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace onsac::agents {
namespace {

TEST(Serialize, RngStateRoundTripsIncludingTheCachedNormal) {
  Rng a(17);
  a.normal();  // leaves the pair's second value cached
  train::Checkpoint c;
  put_rng(c, "rng", a);
  Rng b(0);
  get_rng(c, "rng", b);
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.normal(), b.normal());
  EXPECT_EQ(a.next(), b.next());
  EXPECT_EQ(c.get("rng").size(), 6 * sizeof(std::uint64_t));
}

TEST(Serialize, FindsTheFirstNonFiniteValue) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> ok = {1, 2, 3}, bad = {1, nan, std::numeric_limits<float>::infinity()};
  EXPECT_FALSE(first_nonfinite(std::span<const float>(ok)).has_value());
  EXPECT_EQ(first_nonfinite(std::span<const float>(bad)), 1u);
  EXPECT_EQ(nonfinite_name(std::nan("")), "nan");
  EXPECT_EQ(nonfinite_name(-std::numeric_limits<double>::infinity()), "-inf");
}

}  // namespace
}  // namespace onsac::agents
