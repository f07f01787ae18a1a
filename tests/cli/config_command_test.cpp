// `onsac config --describe` through the real executable: it lists the keys the strict reader
// accepts (from the same declarations), refuses bad options with a usage error, and
// docs/config-reference.md is its current output.
#include "run_command.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using onsac::test::run_command;

const fs::path kSource = std::getenv("ONSAC_SOURCE_DIR") ? std::getenv("ONSAC_SOURCE_DIR") : ".";

std::string onsac(const std::string& args) { return std::string(ONSAC_EXE) + " " + args; }

TEST(ConfigCommand, DescribesEverySectionWithTypesDefaultsAndChecks) {
  const auto r = run_command(onsac("config --describe"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* expected :
       {"## [train]", "train.total_steps", "## [agent] with algorithm = \"onsac\"",
        "agent.gamma                        float              = 0.995",
        "    discount factor ([0, 1))", "agent.critic_target", "one of \"self\", \"min\", \"mean\"",
        "## [agent] with algorithm = \"ppo\"", "agent.clip_coef",
        "## [env.task] with id = \"Hopper-v5\"", "env.task.healthy_z_range",
        "## [env.engine] with env.plugin = \"mujoco\"", "env.engine.integrator",
        "## [optimizer.<role>] with plugin = \"adam\"", "optimizer.<role>.learning_rate",
        "run.seed", "plugins.path"})
    EXPECT_NE(r.output.find(expected), std::string::npos) << "missing: " << expected;
}

TEST(ConfigCommand, NarrowsToOneAlgorithmAndOneTask) {
  const auto r =
      run_command(onsac("config --describe --algorithm ppo --task Hopper-v5 --no-plugins"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("agent.gae_lambda"), std::string::npos);
  EXPECT_EQ(r.output.find("agent.critic_target"), std::string::npos);  // ON-SAC's
  EXPECT_NE(r.output.find("id = \"Hopper-v5\""), std::string::npos);
  EXPECT_EQ(r.output.find("id = \"Ant-v5\""), std::string::npos);
  EXPECT_EQ(r.output.find("[env.engine] with"), std::string::npos);
}

TEST(ConfigCommand, BadOptionsAreUsageErrorsNamingTheFix) {
  auto r = run_command(onsac("config"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--describe"), std::string::npos) << r.output;
  r = run_command(onsac("config --describe --algorithm sac"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("known: onsac"), std::string::npos) << r.output;
  r = run_command(onsac("config --describe --task Hoper-v5"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("Hopper-v5"), std::string::npos) << r.output;
}

// The committed reference is the command's output: its core part (without the plugins' sections,
// which come last) always; the whole when every plugin of the project is built, else each section
// of the plugins that are built, verbatim. ONSAC_PLUGIN_PATH is cleared for the command, so that
// extra plugins of the user's do not enter the listing.
TEST(ConfigCommand, ReferenceDocIsCurrent) {
  const fs::path doc = kSource / "docs" / "config-reference.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << "cannot read " << doc;
  std::stringstream committed;
  committed << in.rdbuf();
  const std::string regenerate = doc.string() +
                                 " is out of date: regenerate it with build/bin/onsac config "
                                 "--describe > docs/config-reference.md";
  const auto core =
      run_command("env -u ONSAC_PLUGIN_PATH " + onsac("config --describe --no-plugins"));
  ASSERT_EQ(core.exit_code, 0) << core.output;
  EXPECT_EQ(committed.str().rfind(core.output, 0), 0u) << regenerate;
  const auto all = run_command("env -u ONSAC_PLUGIN_PATH " + onsac("config --describe"));
  ASSERT_EQ(all.exit_code, 0) << all.output;
#if ONSAC_ALL_PLUGINS_BUILT
  EXPECT_TRUE(all.output == committed.str()) << regenerate;
#else
  // A tree without some plugins (Bullet or ODE switched off): the sections of the built ones.
  const std::string plugins = all.output.substr(core.output.size());
  ASSERT_FALSE(plugins.empty()) << all.output;  // the mujoco and optimizer plugins always build
  for (std::size_t at = 0; at < plugins.size();) {
    const std::size_t next = plugins.find("\n## ", at + 1);
    const std::string section =
        plugins.substr(at, next == std::string::npos ? std::string::npos : next + 1 - at);
    EXPECT_NE(committed.str().find(section), std::string::npos) << regenerate << "\n" << section;
    at = next == std::string::npos ? plugins.size() : next + 1;
  }
#endif
}

}  // namespace
