#include <onsac/config/suggest.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace onsac::config {
namespace {

TEST(Suggest, EditDistance) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("lerning_rate", "learning_rate"), 1u);  // insertion
  EXPECT_EQ(edit_distance("decya", "decay"), 1u);                 // transposition
  EXPECT_EQ(edit_distance("ca", "abc"), 3u);  // optimal string alignment, not full Damerau (2)
  EXPECT_EQ(edit_distance("seed", "seed"), 0u);
  EXPECT_EQ(edit_distance("b1", "b2"), 1u);
}

TEST(Suggest, PicksTheClosePlausibleCandidate) {
  const std::vector<std::string> keys = {"learning_rate", "decay", "eps", "momentum", "centered"};
  EXPECT_EQ(suggest("lerning_rate", keys), std::optional<std::string>("learning_rate"));
  EXPECT_EQ(suggest("learningrate", keys), std::optional<std::string>("learning_rate"));
  EXPECT_EQ(suggest("Decay", keys), std::optional<std::string>("decay"));  // case only
  EXPECT_EQ(suggest("decya", keys), std::optional<std::string>("decay"));
  EXPECT_EQ(suggest("esp", keys), std::optional<std::string>("eps"));
  EXPECT_EQ(suggest("centred", keys), std::optional<std::string>("centered"));
  EXPECT_EQ(suggest("weight_decay", keys), std::nullopt);  // too far from everything
  EXPECT_EQ(suggest("xy", keys), std::nullopt);
  EXPECT_EQ(suggest("decay", keys), std::nullopt);  // an exact match is no suggestion
  EXPECT_EQ(suggest("a", std::vector<std::string>{"b"}), std::nullopt);
  EXPECT_EQ(suggest("anything", std::vector<std::string>{}), std::nullopt);
  // the closest wins; ties go to the first
  EXPECT_EQ(suggest("actr", std::vector<std::string>{"actor", "act"}),
            std::optional<std::string>("actor"));
}

}  // namespace
}  // namespace onsac::config
