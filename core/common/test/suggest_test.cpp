#include <onsac/common/suggest.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace onsac {
namespace {

TEST(EditDistance, KnownValues) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("lerning_rate", "learning_rate"), 1u);   // one insertion
  EXPECT_EQ(edit_distance("laerning_rate", "learning_rate"), 1u);  // one transposition
  EXPECT_EQ(edit_distance("ca", "abc"), 3u);  // OSA distance (true DL would be 2)
}

TEST(ClosestMatch, SuggestsOnlyPlausibleTypos) {
  const std::vector<std::string> keys = {"learning_rate", "decay", "eps", "momentum"};
  EXPECT_EQ(closest_match("lerning_rate", keys), "learning_rate");
  EXPECT_EQ(closest_match("momentun", keys), "momentum");
  EXPECT_EQ(closest_match("esp", keys), "eps");
  EXPECT_FALSE(closest_match("batch_size", keys).has_value());
}

}  // namespace
}  // namespace onsac
