// `onsac train` through the real executable: configuration errors, determinism, the resolved
// config, and resuming a run killed with SIGKILL. The algorithm here is the random baseline (fast
// and fully seeded); the agents' own tests repeat the resume check with their learners.
#include "run_command.hpp"
#include "run_support.hpp"

#include <onsac/train/checkpoint.hpp>

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace onsac::test {
namespace {
namespace fs = std::filesystem;

const std::string kOnsac = ONSAC_EXE;

fs::path scratch(const std::string& name) {
  return onsac::test::scratch_dir("onsac_train_cli", name);
}

fs::path write_config(const fs::path& dir, const std::string& text) {
  const fs::path f = dir / "job.toml";
  std::ofstream(f) << text;
  return f;
}

const char* kRandomJob = R"(algorithm = "random"
[env]
task = "Hopper-v5"
[train]
total_steps = 10000
eval_interval = 5000
eval_episodes = 2
checkpoint_interval = 3000
plot = false
)";

std::string train(const fs::path& config, const fs::path& out, const std::string& extra = "") {
  return quoted(kOnsac) + " train --config " + quoted(config.string()) + " --out " +
         quoted(out.string()) + " " + extra;
}

std::string resume(const fs::path& run) {
  return quoted(kOnsac) + " train --resume " + quoted(run.string());
}

// Replaces the first `from` in the run's config.toml by `to`, as a user editing it would. Call
// under ASSERT_NO_FATAL_FAILURE: a missing `from` fails the test.
void edit_run_config(const fs::path& run, const std::string& from, const std::string& to) {
  std::string text;
  {
    std::ifstream in(run / "config.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' is not in " << run / "config.toml";
  text.replace(at, from.size(), to);
  std::ofstream(run / "config.toml") << text;
}

TEST(TrainCommand, MisspelledKeyIsReportedWithPositionAndSuggestion) {
  const auto dir = scratch("typo");
  const auto cfg = write_config(dir, std::string(kRandomJob) + "eval_episods = 3\n");
  const auto r = run_command(train(cfg, dir / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg.string() + ":10:1: error: train.eval_episods: unknown key"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("did you mean 'eval_episodes'?"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run")) << "nothing may be written for a bad config";
}

TEST(TrainCommand, WrongTypeAndOutOfRangeAreReportedTogether) {
  const auto dir = scratch("types");
  const auto cfg = write_config(dir, R"(algorithm = "random"
[env]
task = "Hopper-v5"
[train]
total_steps = "many"
eval_episodes = 0
)");
  const auto r = run_command(train(cfg, dir / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg.string() + ":5:15: error: train.total_steps:"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("got a string"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(cfg.string() + ":6:17: error: train.eval_episodes:"), std::string::npos)
      << r.output;
}

TEST(TrainCommand, OverridesAreCheckedLikeTheFile) {
  const auto dir = scratch("set");
  const auto cfg = write_config(dir, kRandomJob);
  const auto r = run_command(train(cfg, dir / "run", "--set train.total_steps=-5"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set train.total_steps"), std::string::npos) << r.output;
  const auto u = run_command(train(cfg, dir / "run", "--set agent.episodes_per_iteraton=2"));
  EXPECT_EQ(u.exit_code, 2) << u.output;
  EXPECT_NE(u.output.find("did you mean 'episodes_per_iteration'?"), std::string::npos) << u.output;
}

TEST(TrainCommand, UnknownTaskAndAlgorithmNameTheFix) {
  const auto dir = scratch("names");
  const auto cfg = write_config(dir, R"(algorithm = "randon"
[env]
task = "Hoper-v5"
)");
  const auto r = run_command(train(cfg, dir / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("job.toml:1:13: error: algorithm: unknown algorithm 'randon'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("did you mean 'random'?"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("job.toml:3:8: error: env.task:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Hopper-v5"), std::string::npos) << r.output;
}

TEST(TrainCommand, SameSeedSameMetricsAndTheResolvedConfigRepeatsTheRun) {
  const auto dir = scratch("determinism");
  const auto cfg = write_config(dir, kRandomJob);
  ASSERT_EQ(run_command(train(cfg, dir / "a", "--seed 7")).exit_code, 0);
  ASSERT_EQ(run_command(train(cfg, dir / "b", "--seed 7")).exit_code, 0);
  ASSERT_EQ(run_command(train(cfg, dir / "c", "--seed 8")).exit_code, 0);
  const std::string a = metrics_without_time(dir / "a");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, metrics_without_time(dir / "b"));
  EXPECT_NE(a, metrics_without_time(dir / "c"));
  expect_same_checkpoints(dir / "a", dir / "b");

  // The resolved config holds every default and repeats the run exactly.
  const auto again = run_command(quoted(kOnsac) + " train --config " +
                                 quoted((dir / "a" / "config.toml").string()) + " --out " +
                                 quoted((dir / "a2").string()));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(a, metrics_without_time(dir / "a2"));
  std::ifstream resolved(dir / "a" / "config.toml");
  std::stringstream text;
  text << resolved.rdbuf();
  EXPECT_NE(text.str().find("reset_noise_scale = 0.005"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("seed = 7"), std::string::npos) << text.str();
  EXPECT_TRUE(fs::exists(dir / "a" / "summary.json"));
}

TEST(TrainCommand, ExistingRunIsNotOverwrittenWithoutForce) {
  const auto dir = scratch("exists");
  const auto cfg = write_config(dir, kRandomJob);
  ASSERT_EQ(run_command(train(cfg, dir / "a")).exit_code, 0);
  const auto again = run_command(train(cfg, dir / "a"));
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("--resume"), std::string::npos) << again.output;
  EXPECT_EQ(run_command(train(cfg, dir / "a", "--force")).exit_code, 0);
}

TEST(TrainCommand, RunKilledWithSigkillResumesToTheSameResult) {
  const auto dir = scratch("resume");
  const auto cfg = write_config(dir, R"(algorithm = "random"
[env]
task = "Hopper-v5"
[train]
total_steps = 100000
eval_interval = 20000
eval_episodes = 2
checkpoint_interval = 10000
plot = false
[agent]
episodes_per_iteration = 20
)");
  ASSERT_EQ(run_command(train(cfg, dir / "whole")).exit_code, 0);

  // The same run, killed as soon as its first checkpoint exists.
  const fs::path killed = dir / "killed";
  ASSERT_TRUE(
      train_and_kill_after_first_checkpoint(kOnsac, cfg, killed, std::chrono::seconds(120)));
  const auto before = train::Checkpoint::read(killed / "checkpoint.bin");
  EXPECT_LT(before.get_value<std::uint64_t>("trainer/env_steps"), 100000u);

  const auto resumed = run_command(resume(killed));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  expect_same_checkpoints(dir / "whole", killed);
  EXPECT_EQ(metrics_without_time(dir / "whole"), metrics_without_time(killed));
}

// Two `onsac train` in one run directory would overwrite each other's checkpoint: the second is
// refused while the first runs, and may go once it has ended.
TEST(TrainCommand, ASecondTrainInARunningRunDirectoryIsRefused) {
  const auto dir = scratch("lock");
  const auto cfg =
      write_config(dir, std::string(kRandomJob) + "[agent]\nepisodes_per_iteration = 20\n");
  const fs::path run = dir / "run";
  const pid_t first = fork();
  ASSERT_GE(first, 0);
  if (first == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlives a failed test
    execl(kOnsac.c_str(), kOnsac.c_str(), "train", "--config", cfg.c_str(), "--out", run.c_str(),
          "--set", "train.total_steps=100000000", static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(run / "checkpoint.bin") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  // Without the lock the second would train on for the 1e8-step budget: cut off after 60 s.
  const auto second = run_command("timeout -s KILL 60 " + resume(run));
  kill(first, SIGKILL);
  waitpid(first, nullptr, 0);
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("another `onsac train` is running in " + run.string()),
            std::string::npos)
      << second.output;
  // The lock went with the process: the run resumes now (with a budget it has already spent,
  // so that it ends at once).
  ASSERT_NO_FATAL_FAILURE(edit_run_config(run, "total_steps = 100000000", "total_steps = 1"));
  const auto again = run_command(resume(run));
  EXPECT_EQ(again.exit_code, 0) << again.output;
}

TEST(TrainCommand, ResumeRefusesChangesAndMissingCheckpoints) {
  const auto dir = scratch("resume_errors");
  const auto resume_in = [&](const fs::path& d, const std::string& extra = "") {
    return run_command(resume(d) + extra);
  };
  // Nothing runs in any of these: usage errors (2), each naming what is wrong.
  auto r = resume_in(dir / "none");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no such directory"), std::string::npos) << r.output;
  r = resume_in(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is not a run directory"), std::string::npos) << r.output;
  // A run killed before its first checkpoint: the command that starts it again.
  fs::create_directories(dir / "early");
  std::ofstream(dir / "early" / "config.toml") << kRandomJob;
  r = resume_in(dir / "early");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  r = resume_in(dir, " --set train.total_steps=5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// The checkpoint holds the configuration: a resume refuses an edited config.toml, naming the
// key, except in [train] (a larger total_steps continues the run).
TEST(TrainCommand, ResumeRefusesAnEditedConfigButExtendsTheBudget) {
  const auto dir = scratch("resume_edit");
  const auto cfg = write_config(dir, kRandomJob);
  const fs::path run = dir / "run";
  ASSERT_EQ(run_command(train(cfg, run)).exit_code, 0);
  const auto edit = [&](const std::string& from, const std::string& to) {
    ASSERT_NO_FATAL_FAILURE(edit_run_config(run, from, to));
  };
  edit("reset_noise_scale = 0.005", "reset_noise_scale = 0.1");
  auto r = run_command(resume(run));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint: env.task.reset_noise_scale = 0.005"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("now:        env.task.reset_noise_scale = 0.1"), std::string::npos)
      << r.output;
  edit("reset_noise_scale = 0.1", "reset_noise_scale = 0.005");
  edit("total_steps = 10000", "total_steps = 12000");
  r = run_command(resume(run));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("done: 12"), std::string::npos) << r.output;
}

// agent.threads may change on --resume (another machine): the result is bitwise that of an
// uninterrupted run on the original thread count.
TEST(TrainCommand, ResumeOnAnotherThreadCountGivesTheSameRun) {
  const auto dir = scratch("resume_threads");
  const std::string job = R"(algorithm = "onsac"
[env]
task = "InvertedPendulum-v5"
[agent]
threads = 1
warmup_steps = 300
update_after = 300
critic_updates = 5
[train]
total_steps = 1000
eval_interval = 500
eval_episodes = 2
checkpoint_interval = 500
plot = false
)";
  const auto cfg = write_config(dir, job);
  ASSERT_EQ(run_command(train(cfg, dir / "whole", "--set train.total_steps=2000")).exit_code, 0);
  const fs::path run = dir / "run";
  ASSERT_EQ(run_command(train(cfg, run)).exit_code, 0);
  ASSERT_NO_FATAL_FAILURE(edit_run_config(run, "threads = 1", "threads = 2"));
  ASSERT_NO_FATAL_FAILURE(edit_run_config(run, "total_steps = 1000", "total_steps = 2000"));
  const auto r = run_command(resume(run));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(metrics_without_time(dir / "whole"), metrics_without_time(run));
}

TEST(TrainCommand, BadSeedsAndUnwritableRunDirectoriesAreUsageErrors) {
  const auto dir = scratch("seed_out");
  const auto cfg = write_config(dir, kRandomJob);
  for (const char* seed : {"-1", "12x", "9223372036854775808"}) {
    const auto r = run_command(train(cfg, dir / "run", std::string("--seed ") + seed));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("is not a seed; give an integer from 0 to 9223372036854775807"),
              std::string::npos)
        << r.output;
  }
  // A run directory under a regular file cannot be created.
  const auto r = run_command(train(cfg, cfg / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cannot write the run directory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("choose a writable directory"), std::string::npos) << r.output;
}

// After the top level, one run reports the problems of every section it can check: here a
// [train] key, an [agent] key and a plugin directory, all at once.
TEST(TrainCommand, ReportsTheProblemsOfSeveralSectionsTogether) {
  const auto dir = scratch("together");
  const auto cfg = write_config(dir, R"(algorithm = "onsac"
[plugins]
path = ["nowhere"]
[env]
task = "InvertedPendulum-v5"
[agent]
gamm = 0.99
[train]
total_step = 10
)");
  const auto r = run_command(train(cfg, dir / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const char* expected : {"job.toml:9:1: error: train.total_step: unknown key",
                               "job.toml:7:1: error: agent.gamm: unknown key",
                               "job.toml:3:8: error: plugins.path: plugin directory or file"})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
}

TEST(TrainCommand, AMissingPluginDirectoryIsAConfigError) {
  const auto dir = scratch("plugin_dir");
  const auto cfg =
      write_config(dir, std::string(kRandomJob) + "[plugins]\npath = [\"no-such-dir\"]\n");
  const auto r = run_command(train(cfg, dir / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("job.toml:11:8: error: plugins.path: plugin directory or file " +
                          (dir / "no-such-dir").string() + " does not exist"),
            std::string::npos)
      << r.output;
}

// Plugin files the user pointed at (ONSAC_PLUGIN_PATH, [plugins] path) that do not load are
// warnings naming the file and the reason, never a crash of the run; a path entry that does not
// exist is a warning too. The run says which plugin files it uses.
TEST(TrainCommand, BrokenPluginsOnTheUsersPathAreWarningsAndTheRunNamesItsPlugins) {
  const auto dir = scratch("broken_plugins");
  const fs::path junk = dir / "junk";
  fs::create_directories(junk);
  {  // a truncated copy of a real plugin: dlopen would die of SIGBUS on it
    std::ifstream in(fs::path(ONSAC_TEST_PLUGIN_ROOT) / "mixed" / "onsac_fixture_good.so",
                     std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes.resize(bytes.size() / 3);
    std::ofstream(junk / "cut.so", std::ios::binary) << bytes;
  }
  const auto cfg = write_config(dir, kRandomJob);
  const std::string path = (fs::path(ONSAC_TEST_PLUGIN_ROOT) / "throwing").string() + ":" +
                           junk.string() + ":" + (dir / "no-such-dir").string();
  const auto r = run_command("ONSAC_PLUGIN_PATH=" + quoted(path) + " " + train(cfg, dir / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string& expected :
       {"warning: ONSAC_PLUGIN_PATH names " + (dir / "no-such-dir").string() +
            ", which does not exist",
        "warning: plugin file " + (junk / "cut.so").string() +
            " (from ONSAC_PLUGIN_PATH) was not loaded: cannot be loaded: truncated",
        std::string("onsac_fixture_tampered_5.so (from ONSAC_PLUGIN_PATH) was not loaded: "
                    "onsac_plugin_entry threw: the fixture's entry refuses"),
        std::string("onsac_fixture_tampered_6.so (from ONSAC_PLUGIN_PATH) was not loaded: "
                    "onsac_plugin_entry threw a non-standard exception"),
        std::string("onsac train: plugins: mujoco ")})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
}

// [plugins] path may name a plugin file; an optimizer plugin that fails to create its object is
// a configuration error at the key that chose it (exit 2, nothing run).
TEST(TrainCommand, PluginFilesInThePathAndFailingOptimizerPlugins) {
  const auto dir = scratch("plugin_file");
  const std::string good =
      (fs::path(ONSAC_TEST_PLUGIN_ROOT) / "mixed" / "onsac_fixture_good.so").string();
  const std::string job = R"(algorithm = "onsac"
[plugins]
path = [")" + good + R"("]
[env]
task = "InvertedPendulum-v5"
[agent]
threads = 1
warmup_steps = 100
update_after = 100
critic_updates = 2
[optimizer.critic]
plugin = "fixture-sgd"
[train]
total_steps = 300
eval_interval = 0
plot = false
)";
  const auto ok = run_command(train(write_config(dir, job), dir / "run"));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("fixture-sgd 0.3.1 (" + good + ")"), std::string::npos) << ok.output;

  const auto bad =
      run_command(train(write_config(dir, job), dir / "r2", "--set optimizer.critic.fail=true"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("error: optimizer.critic.plugin: " + good +
                            ": plugin 'fixture-sgd' failed to create its object: asked to fail"),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir / "r2" / "metrics.csv"));
}

// A NaN stops the run naming the step and the quantity, and says whether a checkpoint is left
// (and that a resume would repeat the same steps).
TEST(TrainCommand, ANumericalFailureSaysWhatIsLeftAndWhatToChange) {
  const auto dir = scratch("nan");
  const auto cfg = write_config(dir, R"(algorithm = "onsac"
[env]
task = "InvertedPendulum-v5"
[agent]
threads = 1
warmup_steps = 500
update_after = 500
critic_updates = 10
[optimizer.critic]
plugin = "adam"
learning_rate = 1e30
[train]
total_steps = 2000
eval_interval = 0
plot = false
)");
  // Started over (--force) in the directory of another run: its checkpoint is not this run's.
  fs::create_directories(dir / "other");
  ASSERT_EQ(run_command(train(write_config(dir / "other", kRandomJob), dir / "none")).exit_code, 0);
  const auto none = run_command(train(cfg, dir / "none", "--force"));
  EXPECT_EQ(none.exit_code, 1) << none.output;
  for (const char* expected :
       {"stopped: at env step ", "critic 0 loss is nan", "no checkpoint had been written yet",
        "lower the learning rates ([optimizer.*] learning_rate)"})
    EXPECT_NE(none.output.find(expected), std::string::npos) << expected << "\n" << none.output;
  EXPECT_FALSE(fs::exists(dir / "none" / "checkpoint.bin"));

  const auto kept = run_command(train(cfg, dir / "kept", "--set train.checkpoint_interval=200"));
  EXPECT_EQ(kept.exit_code, 1) << kept.output;
  EXPECT_NE(kept.output.find("the last good checkpoint is kept in " +
                             (dir / "kept" / "checkpoint.bin").string()),
            std::string::npos)
      << kept.output;
  const auto c = train::Checkpoint::read(dir / "kept" / "checkpoint.bin");  // whole and readable
  EXPECT_LT(c.get_value<std::uint64_t>("trainer/env_steps"), 2000u);
}

// Past a file-size limit the writes fail (SIGXFSZ is ignored): the run stops with the system's
// reason and what is left; once the limit is gone, --resume ends exactly as an uninterrupted run.
TEST(TrainCommand, AFailedWriteStopsTheRunCleanlyAndItResumes) {
  const auto dir = scratch("fsize");
  const auto cfg = write_config(dir, kRandomJob);
  ASSERT_EQ(run_command(train(cfg, dir / "whole")).exit_code, 0);
  // 100 blocks (51 200 or 102 400 bytes, by the shell's unit): metrics.jsonl outgrows it after
  // the first checkpoint (3000 steps, about 40 KB) and before the end (about 130 KB).
  const auto r = run_command("ulimit -f 100; " + train(cfg, dir / "limited"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (const std::string& expected :
       {std::string("File too large"), std::string("the last checkpoint is intact"),
        std::string("raise a file-size limit (ulimit -f)"),
        "onsac train --resume " + (dir / "limited").string()})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
  const auto resumed = run_command(resume(dir / "limited"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(metrics_without_time(dir / "whole"), metrics_without_time(dir / "limited"));

  // Before any checkpoint (a limit below the first one's metrics): nothing to resume, said so.
  const auto early = run_command("ulimit -f 8; " + train(cfg, dir / "early"));
  EXPECT_EQ(early.exit_code, 1) << early.output;
  EXPECT_NE(early.output.find("no checkpoint had been written yet"), std::string::npos)
      << early.output;
}

// Evaluation uses the task's default reward but the trained observation layout (the policy's
// input): a run with a non-default layout evaluates (the set-up refuses a mismatch of sizes).
TEST(TrainCommand, EvaluationKeepsTheTrainedObservationLayout) {
  const auto dir = scratch("layout");
  const auto job = [](const std::string& task) {
    return "algorithm = \"random\"\n[env.task]\n" + task +
           "[train]\ntotal_steps = 600\neval_interval = 300\neval_episodes = 1\nplot = false\n";
  };
  for (const std::string& task :
       {std::string("id = \"Hopper-v5\"\nexclude_current_positions_from_observation = false\n"),
        std::string("id = \"Humanoid-v5\"\ninclude_cinert_in_observation = false\n"
                    "include_cfrc_ext_in_observation = false\n")}) {
    const auto r = run_command(train(write_config(dir, job(task)), dir / "run", "--force"));
    ASSERT_EQ(r.exit_code, 0) << task << "\n" << r.output;
    std::ifstream in(dir / "run" / "summary.json");
    const std::string summary((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
    EXPECT_NE(summary.find("\"final_eval_return\":"), std::string::npos) << summary;
  }
}

// Evaluation scores the task's default reward (spec §5), not the training one: with a survival
// bonus of 100 per step in training, the training episodes earn about 100 per step and the
// evaluation episodes (default bonus 1) about 1.
TEST(TrainCommand, EvaluationUsesTheTasksDefaultReward) {
  const auto dir = scratch("eval_reward");
  const auto cfg = write_config(dir, R"(algorithm = "random"
[env.task]
id = "Hopper-v5"
healthy_reward = 100.0
[train]
total_steps = 600
eval_interval = 300
eval_episodes = 3
plot = false
)");
  const auto r = run_command(train(cfg, dir / "run", "--force"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "run" / "metrics.jsonl");
  int train_rows = 0, eval_rows = 0;
  for (std::string line; std::getline(in, line);) {
    const auto row = nlohmann::json::parse(line);
    const double steps = row.at("train_length").get<double>();
    ASSERT_GT(steps, 0.0) << line;
    // About 100 per step (the terminating step earns no bonus; the forward reward is small).
    EXPECT_GT(row.at("train_return").get<double>(), 50.0 * steps) << line;
    ++train_rows;
    if (row.at("eval_return").is_null()) continue;
    const double eval_steps = row.at("eval_length").get<double>();
    ASSERT_GT(eval_steps, 0.0) << line;
    EXPECT_LT(row.at("eval_return").get<double>(), 5.0 * eval_steps) << line;  // about 1 per step
    ++eval_rows;
  }
  EXPECT_GT(train_rows, 10);
  EXPECT_EQ(eval_rows, 2);
}

// Output to a closed pipe (`onsac train 2>&1 | tee log` when tee is gone) does not end the run:
// SIGPIPE is ignored and the run finishes.
TEST(TrainCommand, AClosedOutputPipeDoesNotKillTheRun) {
  const auto dir = scratch("pipe");
  const auto cfg = write_config(dir, kRandomJob);
  const auto r = run_command(train(cfg, dir / "run") + " 2>&1 | true");
  EXPECT_TRUE(fs::exists(dir / "run" / "summary.json")) << r.output;
}

TEST(TrainCommand, WarnsWhenTheBudgetEndsBeforeTheFirstUpdateOrEvaluation) {
  const auto dir = scratch("budget");
  const auto cfg = write_config(dir, R"(algorithm = "onsac"
[env]
task = "InvertedPendulum-v5"
[agent]
threads = 1
[train]
total_steps = 200
eval_interval = 500
plot = false
)");
  const auto r = run_command(train(cfg, dir / "run"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: agent.update_after (10000) >= train.total_steps (200)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("warning: train.eval_interval (500) > train.total_steps (200)"),
            std::string::npos)
      << r.output;
  // A budget that reaches both: no warning.
  const auto ok = run_command(train(cfg, dir / "run2",
                                    "--set agent.update_after=100 --set agent.warmup_steps=100 "
                                    "--set agent.critic_updates=2 --set train.eval_interval=100"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(ok.output.find("warning:"), std::string::npos) << ok.output;
}

}  // namespace
}  // namespace onsac::test
