// `onsac bench critic` and `onsac bench actor` through the real executable: they time the real
// ON-SAC agent's steps and print JSON lines (one per timed block, then a summary), and refuse a
// config of another algorithm with a usage error naming the file and the fix. No time is asserted.
#include "run_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using onsac::test::quoted;
using onsac::test::run_command;

const fs::path kSource = std::getenv("ONSAC_SOURCE_DIR") ? std::getenv("ONSAC_SOURCE_DIR") : ".";

std::vector<nlohmann::json> json_lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() == '{') lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

// `onsac bench <args>`: it must succeed; its JSON lines (none when it failed).
std::vector<nlohmann::json> run_bench(const std::string& args) {
  const auto r = run_command(std::string(ONSAC_EXE) + " bench " + args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.exit_code == 0 ? json_lines(r.output) : std::vector<nlohmann::json>{};
}

TEST(BenchCommand, CriticPrintsBlocksAndAMedianOfThePaperSizes) {
  // Without --transitions the buffer is filled to its capacity (here made small).
  const auto lines = run_bench("critic --updates 12 --blocks 3 --set agent.replay_size=3000");
  ASSERT_EQ(lines.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(lines[i]["bench"], "critic_block");
    EXPECT_EQ(lines[i]["updates"], 4);
    EXPECT_GT(lines[i]["ms_per_update"].get<double>(), 0.0);
  }
  const auto& s = lines[3];
  EXPECT_EQ(s["bench"], "critic");
  EXPECT_EQ(s["task"], "Hopper-v5");
  EXPECT_EQ(s["critics"], 5);
  EXPECT_EQ(s["batch"], 256);
  EXPECT_EQ(s["hidden"], nlohmann::json::parse("[256, 256]"));
  EXPECT_EQ(s["layer_norm"], true);
  EXPECT_EQ(s["critic_target"], "self");
  EXPECT_EQ(s["optimizer"], "adam");
  EXPECT_EQ(s["updates"], 12);
  // Hopper: 5 critics of (14 -> 256 -> 256 -> 1) with two LayerNorms each.
  EXPECT_EQ(s["critic_params"],
            5 * ((14 * 256 + 256) + 2 * 256 + (256 * 256 + 256) + 2 * 256 + (256 + 1)));
  const double med = s["median_ms"], lo = s["min_ms"], hi = s["max_ms"];
  EXPECT_LE(lo, med);
  EXPECT_LE(med, hi);
  const double mean = s["phase_mean_ms"];
  EXPECT_LE(lo, mean);
  EXPECT_LE(mean, hi);
  EXPECT_EQ(s["replay_size"], 3000);
  // The phase starts with no memoized heads: the first update runs the actor on its 256 s'
  // (fewer when slots repeat), later ones only on the slots not drawn yet.
  const double cols = s["actor_columns_per_update"];
  EXPECT_GT(cols, 0.0);
  EXPECT_LT(cols, 256.0);
  EXPECT_TRUE(s["machine"].contains("hardware_threads"));
}

TEST(BenchCommand, CriticFillsTheRequestedTransitions) {
  const auto lines = run_bench("critic --updates 2 --blocks 1 --transitions 1500");
  ASSERT_EQ(lines.size(), 2u);
  // Whole iterations of the warm-up fill the buffer: at least the transitions asked for.
  const auto n = lines[1]["replay_size"].get<std::size_t>();
  EXPECT_GE(n, 1500u);
  EXPECT_LT(n, 1500u + 5 * 1000u);
}

TEST(BenchCommand, ActorTimesTheFullBatchStepWithTheConfigsAgent) {
  const auto lines = run_bench("actor --states 400 --repeat 2 --config " +
                               quoted((kSource / "configs/onsac/hopper.toml").string()) +
                               " --set agent.actor_samples=3 --threads 2");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0]["bench"], "actor_step");
  const auto& s = lines[2];
  EXPECT_EQ(s["bench"], "actor");
  EXPECT_EQ(s["states"], 400);
  EXPECT_EQ(s["samples_per_state"], 3);  // --set reached the agent
  EXPECT_EQ(s["threads"], 2);
  EXPECT_EQ(s["optimizer"], "rmsprop");
  EXPECT_GT(s["median_ms"].get<double>(), 0.0);
}

TEST(BenchCommand, AnotherAlgorithmsConfigIsAUsageErrorWithTheFix) {
  const auto cfg = (kSource / "configs/ppo/hopper.toml").string();
  const auto r = run_command(std::string(ONSAC_EXE) + " bench critic --config " + quoted(cfg));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("configs/ppo/hopper.toml:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("algorithm is 'ppo'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("algorithm = \"onsac\""), std::string::npos) << r.output;
}

}  // namespace
