// PPO through the real `onsac train`: the same seed repeats the run, and a run killed with SIGKILL
// (environments mid-episode) resumes to bit-identical checkpoints and metrics (the pattern of
// tests/cli/train_command_test.cpp, with the learner).
#include "run_command.hpp"
#include "run_support.hpp"

#include <onsac/train/checkpoint.hpp>

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace onsac::test {
namespace {
namespace fs = std::filesystem;

const std::string kOnsac = ONSAC_EXE;

fs::path scratch(const std::string& name) {
  return onsac::test::scratch_dir("onsac_ppo_cli", name);
}

const char* kJob = R"(algorithm = "ppo"
[env]
task = "Hopper-v5"
[train]
total_steps = 40960
eval_interval = 8192
eval_episodes = 2
checkpoint_interval = 4096
plot = false
[agent]
num_envs = 2
num_steps = 512
update_epochs = 2
num_minibatches = 8
actor_hidden = [32, 32]
critic_hidden = [32, 32]
)";

fs::path write_config(const fs::path& dir) {
  const fs::path f = dir / "job.toml";
  std::ofstream(f) << kJob;
  return f;
}

std::string train(const fs::path& config, const fs::path& out, const std::string& extra = "") {
  return quoted(kOnsac) + " train --config " + quoted(config.string()) + " --out " +
         quoted(out.string()) + " " + extra;
}

TEST(PpoTrainCommand, SameSeedRepeatsTheRunAndTheResolvedConfigRepeatsIt) {
  const auto dir = scratch("determinism");
  const auto cfg = write_config(dir);
  const auto a = run_command(train(cfg, dir / "a", "--seed 3 --set train.total_steps=8192"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(run_command(train(cfg, dir / "b", "--seed 3 --set train.total_steps=8192")).exit_code,
            0);
  const std::string ma = metrics_without_time(dir / "a");
  EXPECT_GT(ma.size(), 500u);
  EXPECT_EQ(ma, metrics_without_time(dir / "b"));
  expect_same_checkpoints(dir / "a", dir / "b");
  const auto again = run_command(quoted(kOnsac) + " train --config " +
                                 quoted((dir / "a" / "config.toml").string()) + " --out " +
                                 quoted((dir / "a2").string()));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(ma, metrics_without_time(dir / "a2"));
  std::ifstream resolved(dir / "a" / "config.toml");
  std::stringstream text;
  text << resolved.rdbuf();
  EXPECT_NE(text.str().find("[optimizer.agent]"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("eps = 1e-5"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("norm_reward = true"), std::string::npos) << text.str();
}

TEST(PpoTrainCommand, RunKilledWithSigkillResumesToTheSameResult) {
  const auto dir = scratch("resume");
  const auto cfg = write_config(dir);
  const auto whole = run_command(train(cfg, dir / "whole"));
  ASSERT_EQ(whole.exit_code, 0) << whole.output;

  const fs::path killed = dir / "killed";
  ASSERT_TRUE(
      train_and_kill_after_first_checkpoint(kOnsac, cfg, killed, std::chrono::seconds(300)));
  const auto before = train::Checkpoint::read(killed / "checkpoint.bin");
  EXPECT_LT(before.get_value<std::uint64_t>("trainer/env_steps"), 40960u);

  const auto resumed = run_command(quoted(kOnsac) + " train --resume " + quoted(killed.string()));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  expect_same_checkpoints(dir / "whole", killed);
  EXPECT_EQ(metrics_without_time(dir / "whole"), metrics_without_time(killed));
}

}  // namespace
}  // namespace onsac::test
