// `onsac robustness` through the real executable, on a small case: a PPO policy trained briefly on
// InvertedPendulum with MuJoCo is evaluated on every engine plugin that is built (mujoco always;
// bullet and ode when present), swept over a perturbation, and the matrix is built by training on
// every engine; the report files must exist and parse. Also: the error messages, and that the
// default [env.perturbation] leaves a run's metrics unchanged.
#include "run_command.hpp"
#include "run_support.hpp"

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace onsac::test {
namespace {
namespace fs = std::filesystem;

const std::string kOnsac = ONSAC_EXE;

fs::path scratch(const std::string& name) {
  return onsac::test::scratch_dir("onsac_robustness_cli", name);
}

// PPO on InvertedPendulum-v5 with MuJoCo, two rollouts of 2048 steps.
const char* kPpoJob = R"(algorithm = "ppo"
[env]
plugin = "mujoco"
task = "InvertedPendulum-v5"
[train]
total_steps = 4096
eval_interval = 0
checkpoint_interval = 0
plot = false
[agent]
num_steps = 2048
num_minibatches = 32
update_epochs = 4
[optimizer.agent]
plugin = "adam"
learning_rate = 3e-4
eps = 1e-5
)";

fs::path write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted_cell = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted_cell) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted_cell = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted_cell = true;
    } else if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string at(std::size_t row, const std::string& column) const {
    const auto it = std::find(header.begin(), header.end(), column);
    if (it == header.end()) ADD_FAILURE() << "no column " << column;
    return it == header.end() ? "" : rows[row][static_cast<std::size_t>(it - header.begin())];
  }
};

Csv read_csv(const fs::path& file) {
  Csv c;
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::string line;
  if (std::getline(in, line)) c.header = split_csv_line(line);
  while (std::getline(in, line)) {
    c.rows.push_back(split_csv_line(line));
    EXPECT_EQ(c.rows.back().size(), c.header.size()) << file << ": " << line;
  }
  return c;
}

bool is_png(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

double number(const std::string& s) {
  EXPECT_FALSE(s.empty());
  return s.empty() ? NAN : std::stod(s);
}

// A markdown table: a header row, a |---| row, then `rows` rows with as many cells.
void expect_markdown_table(const std::string& md, std::size_t rows) {
  std::istringstream in(md);
  std::string line;
  std::vector<std::string> table;
  while (std::getline(in, line))
    if (!line.empty() && line.front() == '|') table.push_back(line);
  ASSERT_GE(table.size(), rows + 2) << md;
  const auto cells = [](const std::string& l) { return std::count(l.begin(), l.end(), '|'); };
  EXPECT_EQ(table[1].rfind("|---", 0), 0u) << md;
  for (std::size_t i = 0; i < rows + 2; ++i)
    EXPECT_EQ(cells(table[i]), cells(table[0])) << table[i];
}

// The engine plugins the executable finds, of mujoco, bullet and ode.
std::vector<std::string> engines() {
  const auto r = run_command(quoted(kOnsac) + " plugins");
  std::vector<std::string> out;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string kind, name;
    l >> kind >> name;
    if (kind == "environment" && (name == "mujoco" || name == "bullet" || name == "ode"))
      out.push_back(name);
  }
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

class RobustnessCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(scratch("pipeline"));
    const fs::path config = write(*dir_ / "ppo.toml", kPpoJob);
    const auto r = run_command(quoted(kOnsac) + " train --config " + quoted(config.string()) +
                               " --out " + quoted((*dir_ / "run").string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_->parent_path());
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* RobustnessCommand::dir_ = nullptr;

TEST_F(RobustnessCommand, EvaluatesTheRunOnEveryEngineAndWritesParsableReports) {
  const auto found = engines();
  ASSERT_NE(std::find(found.begin(), found.end(), "mujoco"), found.end());
  const fs::path out = *dir_ / "cross";
  const auto r = run_command(quoted(kOnsac) + " robustness --run " +
                             quoted((*dir_ / "run").string()) + " --engines " + join(found) +
                             " --episodes 4 --seed 3 --out " + quoted(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const Csv csv = read_csv(out / "robustness.csv");
  EXPECT_EQ(csv.header,
            (std::vector<std::string>{"engine", "policy", "training_engine", "episodes",
                                      "return_mean", "return_ci_low", "return_ci_high",
                                      "return_std", "length_mean", "length_min", "length_max",
                                      "ratio", "ratio_ci_low", "ratio_ci_high", "status"}));
  ASSERT_EQ(csv.rows.size(), 2 * found.size());
  std::set<std::string> seen;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const std::string engine = csv.at(i, "engine"), policy = csv.at(i, "policy");
    seen.insert(engine + "/" + policy);
    EXPECT_TRUE(policy == "mean_action" || policy == "stochastic") << policy;
    EXPECT_EQ(csv.at(i, "status"), "ok") << engine;
    EXPECT_EQ(csv.at(i, "episodes"), "4");
    const double mean = number(csv.at(i, "return_mean"));
    EXPECT_LE(number(csv.at(i, "return_ci_low")), mean);
    EXPECT_GE(number(csv.at(i, "return_ci_high")), mean);
    // InvertedPendulum pays 1 per step but 0 on the step that terminates.
    EXPECT_LE(mean, number(csv.at(i, "length_mean")));
    EXPECT_GE(mean, number(csv.at(i, "length_mean")) - 1);
    EXPECT_GE(number(csv.at(i, "length_min")), 1);
    EXPECT_LE(number(csv.at(i, "length_max")), 1000);
    if (engine == "mujoco") {
      EXPECT_EQ(csv.at(i, "training_engine"), "1");
      EXPECT_DOUBLE_EQ(number(csv.at(i, "ratio")), 1.0);
    } else {
      EXPECT_EQ(csv.at(i, "training_engine"), "0");
      // The engine's mean return over the training engine's, for the same policy mode.
      double mujoco_mean = std::numeric_limits<double>::quiet_NaN();
      for (std::size_t k = 0; k < csv.rows.size(); ++k)
        if (csv.at(k, "engine") == "mujoco" && csv.at(k, "policy") == policy)
          mujoco_mean = number(csv.at(k, "return_mean"));
      ASSERT_TRUE(std::isfinite(mujoco_mean)) << "no mujoco row for " << policy;
      EXPECT_NEAR(number(csv.at(i, "ratio")), mean / mujoco_mean,
                  1e-9 * std::abs(mean / mujoco_mean))
          << engine << "/" << policy;
    }
  }
  for (const auto& e : found) {
    EXPECT_TRUE(seen.count(e + "/mean_action")) << e;
    EXPECT_TRUE(seen.count(e + "/stochastic")) << e;
  }
  const Csv episodes = read_csv(out / "episodes.csv");
  EXPECT_EQ(episodes.rows.size(), 2 * 4 * found.size());
  const std::string md = read(out / "robustness.md");
  expect_markdown_table(md, 2 * found.size());
  EXPECT_NE(md.find("ratio to mujoco"), std::string::npos) << md;
  EXPECT_TRUE(is_png(out / "robustness.png"));

  // The same command again gives the same numbers (seeded evaluation).
  const fs::path again = *dir_ / "cross-again";
  const auto r2 = run_command(quoted(kOnsac) + " robustness --run " +
                              quoted((*dir_ / "run").string()) + " --engines " + join(found) +
                              " --episodes 4 --seed 3 --no-plot --out " + quoted(again.string()));
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_EQ(read(out / "robustness.csv"), read(again / "robustness.csv"));
}

TEST_F(RobustnessCommand, SweepGivesACurvePerPolicyWithTheNominalValueAsReference) {
  const fs::path out = *dir_ / "sweep";
  const auto r =
      run_command(quoted(kOnsac) + " robustness --run " + quoted((*dir_ / "run").string()) +
                  " --sweep actuator --values 0.25,1,2 --episodes 3 --out " + quoted(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = read_csv(out / "sweep_actuator.csv");
  ASSERT_EQ(csv.rows.size(), 6u);
  std::set<double> values;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    EXPECT_EQ(csv.at(i, "engine"), "mujoco");
    EXPECT_EQ(csv.at(i, "perturbation"), "actuator");
    EXPECT_EQ(csv.at(i, "status"), "ok");
    values.insert(number(csv.at(i, "value")));
    if (number(csv.at(i, "value")) == 1.0) {
      EXPECT_DOUBLE_EQ(number(csv.at(i, "ratio")), 1.0);
    }
  }
  EXPECT_EQ(values, (std::set<double>{0.25, 1.0, 2.0}));
  expect_markdown_table(read(out / "sweep_actuator.md"), 6);
  EXPECT_TRUE(is_png(out / "sweep_actuator.png"));
}

TEST_F(RobustnessCommand, MatrixTrainsOnEveryEngineAndEvaluatesEveryPolicyEverywhere) {
  const auto found = engines();
  const fs::path out = *dir_ / "matrix";
  const fs::path config = write(*dir_ / "matrix.toml", kPpoJob);
  const auto r = run_command(
      quoted(kOnsac) + " robustness --train-config " + quoted(config.string()) + " --engines " +
      join(found) + " --seeds 1 --episodes 2 --jobs 2 --set train.total_steps=2048 --out " +
      quoted(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = read_csv(out / "matrix.csv");
  EXPECT_EQ(csv.header,
            (std::vector<std::string>{"train_engine", "eval_engine", "policy", "seeds",
                                      "return_mean", "return_ci_low", "return_ci_high",
                                      "length_mean", "ratio_to_train_engine", "status"}));
  ASSERT_EQ(csv.rows.size(), 2 * found.size() * found.size());
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    EXPECT_EQ(csv.at(i, "status"), "ok") << csv.at(i, "train_engine") << csv.at(i, "eval_engine");
    EXPECT_EQ(csv.at(i, "seeds"), "1");
    if (csv.at(i, "train_engine") == csv.at(i, "eval_engine")) {
      EXPECT_DOUBLE_EQ(number(csv.at(i, "ratio_to_train_engine")), 1.0);
    }
  }
  for (const auto& e : found)
    EXPECT_TRUE(fs::exists(out / "runs" / (e + "-seed0") / "checkpoint.bin")) << e;
  EXPECT_EQ(read_csv(out / "matrix_runs.csv").rows.size(), 2 * found.size() * found.size());
  expect_markdown_table(read(out / "matrix.md"), found.size());
  EXPECT_TRUE(is_png(out / "matrix.png"));
}

TEST_F(RobustnessCommand, ErrorsSayWhatIsWrongAndHowToFixIt) {
  const std::string run = quoted((*dir_ / "run").string());
  auto r = run_command(quoted(kOnsac) + " robustness --run " +
                       quoted((*dir_ / "no-such-run").string()) + " --engines mujoco");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;

  const fs::path empty = *dir_ / "not-trained";
  fs::create_directories(empty);
  fs::copy_file(*dir_ / "run" / "config.toml", empty / "config.toml",
                fs::copy_options::overwrite_existing);
  r = run_command(quoted(kOnsac) + " robustness --run " + quoted(empty.string()) +
                  " --engines mujoco");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("has no checkpoint.bin"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("onsac train --resume"), std::string::npos) << r.output;

  r = run_command(quoted(kOnsac) + " robustness --run " + run + " --engines mujoco,havok");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown engine 'havok'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mujoco"), std::string::npos) << r.output;

  r = run_command(quoted(kOnsac) + " robustness --run " + run +
                  " --perturb mas=2 --engines mujoco");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("did you mean 'mass'?"), std::string::npos) << r.output;

  r = run_command(quoted(kOnsac) + " robustness --engines mujoco");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("give exactly one of --run DIR and --train-config FILE"),
            std::string::npos)
      << r.output;
}

TEST(PerturbationDefaults, AShortRunsMetricsAreUnchangedByTheDefaultTable) {
  const fs::path dir = scratch("defaults");
  const std::string with_table = std::string(kPpoJob) +
                                 "[env.perturbation]\nmass = 1.0\nfriction = 1.0\nactuator = 1.0\n"
                                 "obs_noise = 0.0\naction_delay = 0\n";
  const std::string noisy = std::string(kPpoJob) + "[env.perturbation]\nobs_noise = 0.01\n";
  int i = 0;
  for (const std::string& text : {std::string(kPpoJob), with_table, noisy}) {
    const fs::path c = write(dir / ("job" + std::to_string(i) + ".toml"), text);
    const auto r = run_command(quoted(kOnsac) + " train --config " + quoted(c.string()) +
                               " --set train.total_steps=2048 --out " +
                               quoted((dir / ("run" + std::to_string(i))).string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ++i;
  }
  const std::string plain = metrics_without_time(dir / "run0");
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(plain, metrics_without_time(dir / "run1"));
  EXPECT_NE(plain, metrics_without_time(dir / "run2")) << "the noise changed nothing";
  // The resolved config holds the table, and repeats the run.
  const std::string resolved = read(dir / "run2" / "config.toml");
  EXPECT_NE(resolved.find("[env.perturbation]"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("obs_noise = 0.01"), std::string::npos) << resolved;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace onsac::test
