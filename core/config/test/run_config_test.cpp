// The top-level run configuration.
#include "test_util.hpp"

#include <onsac/config/run_config.hpp>

#include <gtest/gtest.h>

namespace onsac::config::test {
namespace {

TEST(RunConfig, Defaults) {
  const RunConfig c = read_text<RunConfig>("");
  EXPECT_EQ(c.algorithm, "onsac");
  EXPECT_EQ(c.run.seed, 0u);
  EXPECT_EQ(c.run.name, "onsac");
  EXPECT_EQ(c.run.out, "");
  EXPECT_TRUE(c.plugins.path.empty());
  EXPECT_TRUE(c.optimizer.empty());
  EXPECT_EQ(c.run.directory(), std::filesystem::path("runs/onsac-0"));
}

TEST(RunConfig, ReadsEverySection) {
  const RunConfig c = read_text<RunConfig>(
      "algorithm = \"onsac\"\n"
      "[run]\n"
      "seed = 17\n"
      "name = \"hopper\"\n"
      "[plugins]\n"
      "path = [\"../build/plugins\", \"/opt/onsac/plugins\"]\n"
      "[optimizer.actor]\n"
      "plugin = \"rmsprop\"\n"
      "learning_rate = 3e-4\n"
      "[optimizer.critic]\n"
      "plugin = \"adam\"\n");
  EXPECT_EQ(c.run.seed, 17u);
  EXPECT_EQ(c.run.directory(), std::filesystem::path("runs/hopper-17"));
  ASSERT_EQ(c.optimizer.size(), 2u);
  EXPECT_EQ(c.optimizer.at("actor").plugin, "rmsprop");
  EXPECT_EQ(c.optimizer.at("actor").params.keys(), (std::vector<std::string>{"learning_rate"}));
  EXPECT_EQ(c.optimizer.at("actor").params.path(), "optimizer.actor");
  EXPECT_EQ(c.optimizer.at("critic").plugin, "adam");
  EXPECT_TRUE(c.optimizer.at("critic").params.empty());
  const auto dirs = c.plugins.directories("configs/paper");
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_EQ(dirs[0], std::filesystem::path("configs/build/plugins"));
  EXPECT_EQ(dirs[1], std::filesystem::path("/opt/onsac/plugins"));

  RunSection explicit_out;
  explicit_out.out = "elsewhere/run";
  EXPECT_EQ(explicit_out.directory(), std::filesystem::path("elsewhere/run"));
}

TEST(RunConfig, StrictLikeEverythingElse) {
  const std::string text =
      "algoritm = \"onsac\"\n"
      "[run]\n"
      "seed = 1.5\n"
      "[optimizer.actor]\n"
      "learning_rate = 1\n"
      "[optimizer.critic]\n"
      "plugin = 3\n"
      "[plugin]\n";
  EXPECT_EQ(message_of<RunConfig>(text, "run.toml"),
            "run.toml:1:1: error: algoritm: unknown key 'algoritm' in the top-level table; did "
            "you mean 'algorithm'?\n"
            "run.toml:3:8: error: run.seed: expected an unsigned integer, got a float\n"
            "run.toml:4:1: error: optimizer.actor.plugin: missing required key 'plugin' in "
            "[optimizer.actor]\n"
            "run.toml:7:10: error: optimizer.critic.plugin: expected a string, got an integer\n"
            "run.toml:8:2: error: plugin: unknown key 'plugin' in the top-level table; did you "
            "mean 'plugins'?");
}

TEST(RunConfig, RoundTripsAndDescribes) {
  RunConfig c = read_text<RunConfig>(
      "[run]\nseed = 9223372036854775807\nout = \"runs/x y\"\n"
      "[optimizer.temperature]\nplugin = \"sgd\"\nlearning_rate = 0.1\nnesterov = true\n");
  auto doc = Document::parse(to_toml(c), "resolved.toml");
  EXPECT_EQ(read<RunConfig>(doc), c);

  const auto keys = describe<RunConfig>();
  std::vector<std::string> names;
  for (const KeyDoc& k : keys) names.push_back(k.key);
  EXPECT_EQ(names, (std::vector<std::string>{"algorithm", "run", "run.seed", "run.name", "run.out",
                                             "plugins", "plugins.path", "optimizer",
                                             "optimizer.<name>.plugin", "optimizer.<name>.*"}));
  EXPECT_EQ(keys[0].default_value, "\"onsac\"");
  EXPECT_EQ(keys[8].default_value, "(required)");
}

}  // namespace
}  // namespace onsac::config::test
