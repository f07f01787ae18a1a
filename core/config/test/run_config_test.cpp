#include <onsac/config/run_config.hpp>

#include <gtest/gtest.h>

namespace cfg = onsac::config;

TEST(RunConfigSmoke, ReadsAndWrites) {
  auto doc = cfg::Document::parse(R"(
algorithm = "onsac"
[run]
seed = 3
[optimizer.actor]
plugin = "rmsprop"
learning_rate = 3e-4
)",
                                  "smoke.toml");
  auto c = cfg::read<cfg::RunConfig>(doc);
  EXPECT_EQ(c.run.seed, 3u);
  std::cout << cfg::to_toml(c) << "\n" << cfg::format_description(cfg::describe<cfg::RunConfig>());
}
