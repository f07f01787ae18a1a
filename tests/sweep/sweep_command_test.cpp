// `onsac sweep` and `onsac report` through the real executable. The runs are tiny PPO runs
// (tests/sweep/data/ppo_tiny.toml, a second or two each) and random-policy runs.
#include "run_command.hpp"
#include "run_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace onsac::test {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kOnsac = ONSAC_EXE;
const fs::path kData = ONSAC_SWEEP_TEST_DATA;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool wait_for(const std::function<bool()>& done, std::chrono::seconds patience) {
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

// The digits right after the first `prefix` in `text` ("" when there are none). (No std::regex:
// GCC 12's ASan build warns inside libstdc++'s <regex>.)
std::string number_after(const std::string& text, const std::string& prefix) {
  const auto p = text.find(prefix);
  if (p == std::string::npos) return {};
  std::string digits;
  for (auto i = p + prefix.size(); i < text.size() && std::isdigit((unsigned char)text[i]); ++i)
    digits += text[i];
  return digits;
}

// The first line of `text` that is a number alone (sbatch --parsable prints the job id so).
std::string number_line(const std::string& text) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto b = line.find_first_not_of(" \t\r");
    const auto e = line.find_last_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const std::string t = line.substr(b, e - b + 1);
    if (std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c); })) return t;
  }
  return {};
}

// Starts `onsac <args>` with stdout and stderr into `log`.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<std::string> a{kOnsac};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// A process is gone when it no longer exists or is a zombie nobody reaps.
bool process_gone(pid_t pid) {
  if (kill(pid, 0) != 0) return true;
  const std::string stat = read_file("/proc/" + std::to_string(pid) + "/stat");
  const auto p = stat.rfind(')');
  return p == std::string::npos || (p + 2 < stat.size() && stat[p + 2] == 'Z');
}

// Overrides the tiny config's 8 iterations with 64, for the tests that interrupt a run.
const std::string kLongerRuns = "set = [\"train.total_steps=65536\"]\n";

class SweepCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("onsac_sweep_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // A sweep of the tiny PPO config over `seeds`, written to dir_/sweep.toml; runs in dir_/out.
  fs::path ppo_sweep(const std::string& seeds, const std::string& extra = {}) {
    std::ofstream(dir_ / "sweep.toml")
        << "[sweep]\nname = \"t\"\nout = \"" << (dir_ / "out").string() << "\"\nseeds = " << seeds
        << "\n\n[[variant]]\nname = \"ppo\"\nlabel = \"PPO tiny\"\n"
           "config = \""
        << (kData / "ppo_tiny.toml").string() << "\"\n"
        << extra;
    return dir_ / "sweep.toml";
  }
  fs::path run(const std::string& name) const { return dir_ / "out" / name; }

  fs::path dir_;
};

TEST_F(SweepCommand, DryRunListsEveryRunAndWritesNothing) {
  std::ofstream(dir_ / "sweep.toml") << R"([sweep]
name = "dry"
out = ")" << (dir_ / "out").string() << R"("
tasks = ["inverted_pendulum"]
seeds = [0, 1]
[[variant]]
name = "ppo"
config = ")" << (kData / "ppo_tiny.toml").string()
                                     << R"("
[[variant]]
name = "random"
config = ")" << (kData / "random_tiny.toml").string()
                                     << R"("
[grid]
"train.eval_episodes" = [1, 3]
)";
  const auto r =
      run_command(kOnsac + " sweep " + quoted((dir_ / "sweep.toml").string()) + " --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("8 runs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0  new          ppo-inverted_pendulum-eval_episodes=1-seed0"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("7  new          random-inverted_pendulum-eval_episodes=3-seed1"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--set train.eval_episodes=3 --seed 1 --out"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  const auto s = run_command(kOnsac + " sweep " + quoted((dir_ / "sweep.toml").string()) +
                             " --dry-run --launcher slurm");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("#SBATCH --array=0-7\n"), std::string::npos) << s.output;
  EXPECT_NE(s.output.find("--run-index \"$SLURM_ARRAY_TASK_ID\""), std::string::npos) << s.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SweepCommand, ABadRunConfigStopsTheSweepBeforeAnythingRuns) {
  const fs::path f = ppo_sweep("[0, 1]");
  { std::ofstream(f, std::ios::app) << "set = [\"agent.num_stepz=64\"]\n"; }
  const auto r = run_command(kOnsac + " sweep " + quoted(f.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("run ppo-seed0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'num_steps'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  std::ofstream(dir_ / "typo.toml") << "[sweep]\nname = \"x\"\nseed = [1]\n";
  const auto t = run_command(kOnsac + " sweep " + quoted((dir_ / "typo.toml").string()));
  EXPECT_EQ(t.exit_code, 2) << t.output;
  EXPECT_NE(t.output.find("typo.toml:3:1"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("did you mean 'seeds'"), std::string::npos) << t.output;
}

// The sweep is killed outright (SIGKILL) after its first run finished and while the second runs:
// the second run gets SIGTERM from the kernel (parent death), writes its checkpoint and ends. The
// same command then skips the first, resumes the second and starts the third; the resumed run
// ends exactly as an uninterrupted run of its seed. Then `onsac report` reads the sweep.
TEST_F(SweepCommand, KilledPartWayThenRerunSkipsResumesAndStarts) {
  // 64 iterations a run: the kill lands right after seed 1's first checkpoint, 63 iterations
  // (about a second on a fast idle machine) before the run could finish on its own.
  const fs::path f = ppo_sweep("[0, 1, 2]", kLongerRuns);
  const pid_t sweep = start({"sweep", f.string(), "--jobs", "1"}, dir_ / "first.log");
  ASSERT_TRUE(wait_for(
      [&] {
        return fs::exists(run("ppo-seed0") / "summary.json") &&
               fs::exists(run("ppo-seed1") / "checkpoint.bin");
      },
      60s))
      << read_file(dir_ / "first.log");
  kill(sweep, SIGKILL);
  waitpid(sweep, nullptr, 0);
  // The pid of the orphaned run, from the sweep's log.
  const std::string first = read_file(dir_ / "first.log");
  const std::string pid = number_after(first, "start ppo-seed1 (run 1, pid ");
  ASSERT_FALSE(pid.empty()) << first;
  const pid_t orphan = std::stoi(pid);
  ASSERT_TRUE(wait_for([&] { return process_gone(orphan); }, 30s));
  EXPECT_NE(read_file(run("ppo-seed1") / "train.log").find("stopped by signal 15"),
            std::string::npos)
      << read_file(run("ppo-seed1") / "train.log");
  EXPECT_TRUE(fs::exists(run("ppo-seed1") / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(run("ppo-seed1") / "summary.json"));
  EXPECT_FALSE(fs::exists(run("ppo-seed2") / "checkpoint.bin"));

  const auto dry = run_command(kOnsac + " sweep " + quoted(f.string()) + " --dry-run");
  EXPECT_NE(dry.output.find("0  finished     ppo-seed0  (skipped)"), std::string::npos)
      << dry.output;
  EXPECT_NE(dry.output.find("1  interrupted  ppo-seed1  (onsac train --resume"), std::string::npos)
      << dry.output;
  EXPECT_NE(dry.output.find("2  new          ppo-seed2  (onsac train --config"), std::string::npos)
      << dry.output;

  const auto again = run_command(kOnsac + " sweep " + quoted(f.string()) + " --jobs 2");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("skip ppo-seed0 (finished)"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("resume ppo-seed1"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("start ppo-seed2"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("1 already finished, 2 finished now, 0 failed"), std::string::npos)
      << again.output;
  for (const char* name : {"ppo-seed0", "ppo-seed1", "ppo-seed2"})
    EXPECT_TRUE(fs::exists(run(name) / "summary.json")) << name;

  // The resumed run is the uninterrupted run of seed 1.
  const auto ref = run_command(
      kOnsac + " train --config " + quoted((kData / "ppo_tiny.toml").string()) +
      " --set train.total_steps=65536 --seed 1 --out " + quoted((dir_ / "reference").string()));
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(metrics_without_time(run("ppo-seed1")), metrics_without_time(dir_ / "reference"));
  expect_same_checkpoints(run("ppo-seed1"), dir_ / "reference");

  // A third time: nothing left to do.
  const auto third = run_command(kOnsac + " sweep " + quoted(f.string()));
  EXPECT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("3 already finished, 0 finished now"), std::string::npos)
      << third.output;

  const auto rep =
      run_command(kOnsac + " report " + quoted((dir_ / "out").string()) + " --bootstrap 200");
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  const fs::path report = dir_ / "out" / "report";
  for (const char* file : {"report.md", "report.json", "curves.png", "curves.svg", "aggregates.png",
                           "aggregates.svg", "profiles.png", "profiles.svg"})
    EXPECT_TRUE(fs::exists(report / file)) << file;
  const std::string md = read_file(report / "report.md");
  EXPECT_NE(md.find("| InvertedPendulum-v5 | "), std::string::npos) << md;
  EXPECT_NE(md.find("PPO tiny"), std::string::npos) << md;
  std::ifstream jin(report / "report.json");
  const auto j = nlohmann::json::parse(jin);
  ASSERT_EQ(j["final_returns"].size(), 1u);
  EXPECT_EQ(j["final_returns"][0]["n"], 3);
  // The table's mean is the mean of the three runs' last evaluations.
  double sum = 0;
  for (const char* name : {"ppo-seed0", "ppo-seed1", "ppo-seed2"}) {
    std::ifstream s(run(name) / "summary.json");
    sum += nlohmann::json::parse(s)["final_eval_return"].get<double>();
  }
  EXPECT_NEAR(j["final_returns"][0]["mean"].get<double>(), sum / 3, 1e-9);
}

// SIGTERM to the sweep reaches every running child (each in its own process group) as SIGINT;
// each writes its checkpoint; the sweep then ends with exit code 1, and the same command resumes
// both.
TEST_F(SweepCommand, SigtermIsForwardedAndBothRunsResume) {
  // Long runs (256 iterations): the second launcher below takes a few hundred milliseconds, and
  // a tiny run would finish before the SIGTERM arrives.
  const fs::path f = ppo_sweep("[0, 1]", "set = [\"train.total_steps=262144\"]\n");
  const pid_t sweep = start({"sweep", f.string(), "--jobs", "2"}, dir_ / "first.log");
  ASSERT_TRUE(wait_for(
      [&] {
        return fs::exists(run("ppo-seed0") / "checkpoint.bin") &&
               fs::exists(run("ppo-seed1") / "checkpoint.bin");
      },
      60s))
      << read_file(dir_ / "first.log");
  // A second launcher on the same directory is refused while the first one runs.
  const auto second = run_command(kOnsac + " sweep " + quoted(f.string()));
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("another `onsac sweep` is running in"), std::string::npos)
      << second.output;
  kill(sweep, SIGTERM);
  int status = 0;
  waitpid(sweep, &status, 0);
  const std::string first = read_file(dir_ / "first.log");
  ASSERT_TRUE(WIFEXITED(status)) << first;
  EXPECT_EQ(WEXITSTATUS(status), 1) << first;
  EXPECT_NE(first.find("stopped by signal 15"), std::string::npos) << first;
  for (const char* name : {"ppo-seed0", "ppo-seed1"}) {
    EXPECT_FALSE(fs::exists(run(name) / "summary.json")) << name << "\n" << first;
    EXPECT_NE(read_file(run(name) / "train.log").find("stopped by signal 2 "), std::string::npos)
        << read_file(run(name) / "train.log");
  }
  const auto again = run_command(kOnsac + " sweep " + quoted(f.string()) + " --jobs 2");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("resume ppo-seed0"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("resume ppo-seed1"), std::string::npos) << again.output;
  for (const char* name : {"ppo-seed0", "ppo-seed1"})
    EXPECT_TRUE(fs::exists(run(name) / "summary.json")) << name;
}

// A real Slurm for one test: tests/sweep/slurm_cluster.sh starts munged, slurmctld and slurmd for
// one node on localhost in dir_/cluster (or says why it cannot, and the test is skipped), and
// stops them after the test.
class SlurmSweep : public SweepCommand {
 protected:
  void SetUp() override {
    SweepCommand::SetUp();
    cluster_ = dir_ / "cluster";
    const auto up = run_command("bash " + quoted(kScript) + " start " + quoted(cluster_.string()));
    if (up.exit_code == 77) GTEST_SKIP() << "Slurm cannot be started here: " << up.output;
    ASSERT_EQ(up.exit_code, 0) << up.output;
    started_ = true;
    setenv("SLURM_CONF", (cluster_ / "slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    if (started_)
      (void)run_command("bash " + quoted(kScript) + " stop " + quoted(cluster_.string()));
    SweepCommand::TearDown();
  }

  const std::string kScript = ONSAC_SLURM_SCRIPT;
  fs::path cluster_;
  bool started_ = false;
};

// The sweep is submitted as a job array, every run must finish, and a second submission finds
// nothing to do.
TEST_F(SlurmSweep, JobArrayRunsEveryRun) {
  const fs::path& cluster = cluster_;
  std::ofstream(dir_ / "sweep.toml")
      << "[sweep]\nname = \"slurm\"\nout = \"" << (dir_ / "out").string()
      << "\"\nseeds = [0, 1]\n[[variant]]\nname = \"random\"\n"
         "config = \""
      << (kData / "random_tiny.toml").string()
      << "\"\n[slurm]\ntime = \"00:05:00\"\nmem = \"100M\"\n";
  const auto sub = run_command(kOnsac + " sweep " + quoted((dir_ / "sweep.toml").string()) +
                               " --launcher slurm");
  ASSERT_EQ(sub.exit_code, 0) << sub.output;
  const std::string job = number_line(sub.output);
  ASSERT_FALSE(job.empty()) << sub.output;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "slurm" / "sweep.sbatch"));
  const bool done = wait_for(
      [&] {
        std::this_thread::sleep_for(200ms);
        return run_command("squeue -h -j " + job).output.find_first_not_of(" \n") ==
               std::string::npos;
      },
      50s);
  ASSERT_TRUE(done) << run_command("squeue -a").output << read_file(cluster / "slurmctld.log");
  for (const char* name : {"random-seed0", "random-seed1"}) {
    EXPECT_TRUE(fs::exists(run(name) / "summary.json"))
        << name << "\n"
        << run_command("cat " + quoted((dir_ / "out" / "slurm").string()) + "/*.log").output
        << read_file(cluster / "slurmd.log");
  }
  // Each array task wrote its own log, and said which run it ran.
  const auto logs =
      run_command("cat " + quoted((dir_ / "out" / "slurm").string()) + "/" + job + "_*.log");
  EXPECT_NE(logs.output.find("start random-seed0 (run 0"), std::string::npos) << logs.output;
  EXPECT_NE(logs.output.find("start random-seed1 (run 1"), std::string::npos) << logs.output;

  const auto again = run_command(kOnsac + " sweep " + quoted((dir_ / "sweep.toml").string()) +
                                 " --launcher slurm");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("all 2 runs are finished; nothing to submit"), std::string::npos)
      << again.output;
}

// A requeued array task (scontrol requeue: Slurm signals the running task, which checkpoints, and
// starts it again later) resumes its run from the checkpoint, and the run ends exactly as an
// uninterrupted run of its seed.
TEST_F(SlurmSweep, RequeuedTaskResumesItsCheckpoint) {
  const fs::path& cluster = cluster_;

  // 96 iterations of 1024 steps, a checkpoint after each: long enough to be requeued part way
  // (about 1.4 s on a fast idle machine after the first checkpoint, against tens of ms for the
  // requeue to reach the task).
  const fs::path f =
      ppo_sweep("[4]", "set = [\"train.total_steps=98304\"]\n[slurm]\nmem = \"200M\"\n");
  const auto sub = run_command(kOnsac + " sweep " + quoted(f.string()) + " --launcher slurm");
  ASSERT_EQ(sub.exit_code, 0) << sub.output;
  const std::string job = number_line(sub.output);
  ASSERT_FALSE(job.empty()) << sub.output;
  ASSERT_TRUE(wait_for([&] { return fs::exists(run("ppo-seed4") / "checkpoint.bin"); }, 40s))
      << read_file(cluster / "slurmctld.log");
  ASSERT_FALSE(fs::exists(run("ppo-seed4") / "summary.json")) << "finished before the requeue";
  const auto rq = run_command("scontrol requeue " + job + "_0");
  ASSERT_EQ(rq.exit_code, 0) << rq.output;
  const bool done = wait_for(
      [&] {
        std::this_thread::sleep_for(200ms);
        return fs::exists(run("ppo-seed4") / "summary.json") &&
               run_command("squeue -h -j " + job).output.find_first_not_of(" \n") ==
                   std::string::npos;
      },
      50s);
  const std::string logs =
      run_command("cat " + quoted((dir_ / "out" / "slurm").string()) + "/*.log").output;
  ASSERT_TRUE(done) << logs << run_command("squeue -a").output;
  EXPECT_NE(logs.find("start ppo-seed4 (run 0"), std::string::npos) << logs;
  EXPECT_NE(logs.find("resume ppo-seed4 (run 0"), std::string::npos) << logs;
  const auto ref = run_command(
      kOnsac + " train --config " + quoted((kData / "ppo_tiny.toml").string()) +
      " --set train.total_steps=98304 --seed 4 --out " + quoted((dir_ / "reference").string()));
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(metrics_without_time(run("ppo-seed4")), metrics_without_time(dir_ / "reference"));
}

}  // namespace
}  // namespace onsac::test
