#include <onsac/agents/common/action_scaler.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace onsac::agents {
namespace {

TEST(ActionScaler, MapsTheUnitBoxAffinelyOntoTheBounds) {
  const std::vector<double> low = {-3.0, 0.0}, high = {3.0, 2.0};
  const ActionScaler s(low, high, true);
  auto at = [&](float u0, float u1) {
    const float u[2] = {u0, u1};
    std::vector<double> out(2);
    s.to_env(u, out.data());
    return out;
  };
  EXPECT_EQ(at(-1, -1), (std::vector<double>{-3.0, 0.0}));
  EXPECT_EQ(at(1, 1), (std::vector<double>{3.0, 2.0}));
  EXPECT_EQ(at(0, 0), (std::vector<double>{0.0, 1.0}));
  const auto mid = at(0.5f, -0.5f);  // low + (u + 1) (high - low) / 2
  EXPECT_DOUBLE_EQ(mid[0], -3.0 + 1.5 * 6.0 / 2);
  EXPECT_DOUBLE_EQ(mid[1], 0.0 + 0.5 * 2.0 / 2);
}

TEST(ActionScaler, OffPassesTheActionThrough) {
  const std::vector<double> low = {-0.4}, high = {0.4};
  const ActionScaler s(low, high, false);
  const float u[1] = {0.75f};
  double out = 0;
  s.to_env(u, &out);
  EXPECT_EQ(out, 0.75);
}

TEST(ActionScaler, UnboundedBoxesCannotBeRescaled) {
  const std::vector<double> low = {-std::numeric_limits<double>::infinity()}, high = {1.0};
  EXPECT_THROW(ActionScaler(low, high, true), std::invalid_argument);
  EXPECT_NO_THROW(ActionScaler(low, high, false));
}

}  // namespace
}  // namespace onsac::agents
