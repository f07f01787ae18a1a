// `onsac rollout` and `onsac bench env` run as a user runs them (a child process), checked against
// the env driven directly through the plugin.
#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <onsac/config/document.hpp>
#include <onsac/env/env.hpp>
#include <onsac/env/env_config.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <sys/wait.h>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

fs::path source_dir() {
  const char* s = std::getenv("ONSAC_SOURCE_DIR");
  return s ? fs::path(s) : fs::path(".");
}
// Per test process: ctest runs the tests of this file side by side, and each captures the CLI's
// output in tmp() / "stdout.txt".
fs::path tmp() { return onsac::test::scratch_root("onsac_rollout_test"); }

struct CliRun {
  int code;
  std::string out;
};
CliRun run(const std::string& args) {
  const fs::path log = tmp() / "stdout.txt";
  const std::string cmd = std::string(ONSAC_TEST_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}
double num(const std::string& s) {
  double x = 0;
  std::from_chars(s.data(), s.data() + s.size(), x);
  return x;
}

TEST(RolloutCli, WritesTheTrajectoryOfTheEnv) {
  const fs::path actions = tmp() / "hopper_actions.csv";
  {
    std::ofstream a(actions);
    for (int t = 0; t < 400; ++t) a << 0.9 << ", " << -0.4 * (t % 3) << "," << 1.3 << "\n";
  }
  const fs::path out = tmp() / "hopper.csv";
  const fs::path config = source_dir() / "configs" / "env" / "hopper.toml";
  const CliRun r = run("rollout --config " + config.string() + " --actions " + actions.string() +
                       " --out " + out.string() + " --seed 7 --set env.task.reset_noise_scale=0");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto rows = read_csv(out);
  ASSERT_GE(rows.size(), 3u);
  ASSERT_EQ(rows[0].size(), 4u + 11u);
  EXPECT_EQ(rows[0][0], "step");
  EXPECT_EQ(rows[0][3], "truncated");
  EXPECT_EQ(rows[0][14], "obs_10");
  EXPECT_EQ(rows[1][0], "0");
  EXPECT_EQ(rows[1][1], "0");
  EXPECT_EQ(num(rows[1][4]), 1.25);  // no reset noise: rootz at its reference

  // The same episode through the plugin: every value equal to the last bit.
  setenv("ONSAC_DATA_DIR", source_dir().c_str(), 1);
  auto doc = onsac::config::Document::load(config);
  doc.apply_override("env.task.reset_noise_scale=0");
  const onsac::host::PluginRegistry registry(
      std::vector<onsac::host::SearchDir>{{fs::path(ONSAC_TEST_PLUGIN_DIR), "test"}});
  auto env = onsac::env::make_env(onsac::env::read_env_config(doc), registry, 7);
  std::vector<double> obs(env->observation_size());
  env->reset(obs);
  bool ended = false;
  std::size_t row = 2;
  for (int t = 0; t < 400 && !ended; ++t, ++row) {
    const std::vector<double> act = {0.9, -0.4 * (t % 3), 1.3};
    const auto s = env->step(act, obs);
    ASSERT_LT(row, rows.size());
    EXPECT_EQ(num(rows[row][1]), s.reward) << t;
    EXPECT_EQ(rows[row][2], s.terminated ? "1" : "0");
    EXPECT_EQ(rows[row][3], s.truncated ? "1" : "0");
    for (std::size_t i = 0; i < obs.size(); ++i) ASSERT_EQ(num(rows[row][4 + i]), obs[i]) << t;
    ended = s.terminated || s.truncated;
  }
  EXPECT_TRUE(ended);           // the hopper falls with these actions
  EXPECT_EQ(rows.size(), row);  // and the file stops at that step
}

TEST(RolloutCli, StopsAtTheEndOfTheActionFileAndAtTheTimeLimit) {
  const fs::path actions = tmp() / "reacher_actions.csv";
  {
    std::ofstream a(actions);
    for (int t = 0; t < 80; ++t) a << "0.1,-0.1\n";
    a << "\n";
  }
  const fs::path out = tmp() / "reacher.csv";
  const std::string base = "rollout --config " +
                           (source_dir() / "configs/env/reacher.toml").string() + " --actions " +
                           actions.string() + " --out " + out.string();
  ASSERT_EQ(run(base).code, 0);
  auto rows = read_csv(out);
  ASSERT_EQ(rows.size(), 1u + 1u + 50u);  // header, reset, 50 steps (time limit)
  EXPECT_EQ(rows.back()[3], "1");
  EXPECT_EQ(rows.back()[2], "0");
  ASSERT_EQ(run(base + " --set env.task.max_episode_steps=1000").code, 0);
  rows = read_csv(out);
  EXPECT_EQ(rows.size(), 1u + 1u + 80u);  // the action file ends first
}

TEST(RolloutCli, ActionFileErrorsNameLineAndColumn) {
  const fs::path actions = tmp() / "bad.csv";
  const std::string base = "rollout --config " +
                           (source_dir() / "configs/env/hopper.toml").string() + " --actions " +
                           actions.string() + " --out " + (tmp() / "x.csv").string();
  std::ofstream(actions) << "0,0,0\n0.1,0.2\n";
  CliRun r = run(base);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(actions.string() + ":2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected 3"), std::string::npos) << r.out;
  std::ofstream(actions) << "0,0,0\n0,0,0\n0.5, abc ,0\n";
  r = run(base);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(actions.string() + ":3:6:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'abc'"), std::string::npos) << r.out;
  std::ofstream(actions) << "0,0,0,0\n";
  r = run(base);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(":1:"), std::string::npos) << r.out;
}

TEST(RolloutCli, MinimalEnvOnlyConfigAndConfigErrors) {
  const fs::path config = tmp() / "minimal.toml";
  std::ofstream(config) << "[env]\nplugin = \"mujoco\"\ntask = \"InvertedPendulum-v5\"\n";
  const fs::path actions = tmp() / "ip.csv";
  std::ofstream(actions) << "0.5\n-0.5\n0.25\n";
  const std::string base = "rollout --config " + config.string() + " --actions " +
                           actions.string() + " --out " + (tmp() / "ip_out.csv").string();
  CliRun r = run(base);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(read_csv(tmp() / "ip_out.csv").size(), 5u);
  // A task parameter set on the command line over the short form.
  r = run(base + " --set env.task.reset_noise_scale=0");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(read_csv(tmp() / "ip_out.csv")[1][4], "0");  // the slider exactly at its reference
  std::ofstream(config) << "[env]\nplugin = \"mujoco\"\ntask = \"InvertedPendulum-v5\"\nfoo = 1\n";
  r = run(base);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("minimal.toml:4"), std::string::npos) << r.out;
}

TEST(BenchEnvCli, PrintsJsonLinesWithTheRawBaseline) {
  const CliRun r = run("bench env --config " + (source_dir() / "configs/env/hopper.toml").string() +
                       " --steps 300 --repeat 2");
  ASSERT_EQ(r.code, 0) << r.out;
  std::stringstream ss(r.out);
  std::string line;
  int lines = 0;
  while (std::getline(ss, line)) {
    ++lines;
    EXPECT_EQ(line.front(), '{');
    EXPECT_NE(line.find("\"env_steps"), std::string::npos);
    EXPECT_NE(line.find("raw_"), std::string::npos);
  }
  EXPECT_EQ(lines, 3);
  EXPECT_NE(r.out.find("\"final_qpos_max_abs_diff\":0.0"), std::string::npos) << r.out;
}

}  // namespace
