// read_env_config: where a user's model file (env.task.xml_file) is looked for, and the error
// that points at the key when it is missing.
#include <onsac/config/document.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using onsac::config::ConfigError;
using onsac::config::Document;

TEST(EnvConfig, AMissingModelFileIsReportedAtItsKey) {
  const fs::path dir = onsac::test::scratch_dir("onsac_env_config", "missing_model");
  const fs::path file = dir / "job.toml";
  std::ofstream(file) << "[env.task]\nid = \"Hopper-v5\"\nxml_file = \"nothere.xml\"\n";
  try {
    (void)onsac::env::read_env_config(Document::load(file));
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    const auto& d = e.diagnostics()[0];
    EXPECT_EQ(d.key, "env.task.xml_file");
    EXPECT_EQ(d.where.line, 3u);
    EXPECT_NE(d.message.find((dir / "nothere.xml").string() + " does not exist"), std::string::npos)
        << d.message;
    EXPECT_NE(d.hint.find("relative to the config file's folder"), std::string::npos) << d.hint;
  }
  // A directory is not a model file either.
  fs::create_directories(dir / "models");
  std::ofstream(file) << "[env.task]\nid = \"Hopper-v5\"\nxml_file = \"models\"\n";
  try {
    (void)onsac::env::read_env_config(Document::load(file));
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
}

TEST(EnvConfig, AModelFileIsFoundRelativeToTheConfigFile) {
  const fs::path dir = onsac::test::scratch_dir("onsac_env_config", "relative_model");
  std::ofstream(dir / "my.xml") << "<mujoco/>\n";  // only its existence is checked here
  std::ofstream(dir / "job.toml") << "[env.task]\nid = \"Hopper-v5\"\nxml_file = \"my.xml\"\n";
  const auto cfg = onsac::env::read_env_config(Document::load(dir / "job.toml"));
  EXPECT_EQ(fs::weakly_canonical(cfg.model), fs::weakly_canonical(dir / "my.xml"));
}

}  // namespace
