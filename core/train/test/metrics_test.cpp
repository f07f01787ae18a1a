#include <onsac/train/metrics.hpp>

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace onsac::train {
namespace {
namespace fs = std::filesystem;

fs::path scratch_dir(const std::string& name) {
  return onsac::test::scratch_dir("onsac_metrics_test", name);
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(MetricsLog, WritesCsvAndJsonLinesWithExactDoubles) {
  const auto dir = scratch_dir("a");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    MetricsLog log(dir, {"env_steps", "return", "loss"});
    log.write({1000, 0.1, nan});
    log.write({2000, -3.5e-300, 2.0 / 3.0});
  }
  EXPECT_EQ(slurp(dir / "metrics.csv"),
            "env_steps,return,loss\n1000,0.1,\n2000,-3.5e-300,0.6666666666666666\n");
  std::ifstream in(dir / "metrics.jsonl");
  std::string line;
  std::getline(in, line);
  const auto j0 = nlohmann::json::parse(line);
  EXPECT_EQ(j0["env_steps"].get<double>(), 1000);
  EXPECT_TRUE(j0["loss"].is_null());
  std::getline(in, line);
  const auto j1 = nlohmann::json::parse(line);
  EXPECT_EQ(j1["loss"].get<double>(), 2.0 / 3.0);  // bit-exact round trip
}

TEST(MetricsLog, ResumeDropsRowsAfterTheCheckpoint) {
  const auto dir = scratch_dir("b");
  {
    MetricsLog log(dir, {"env_steps", "x"});
    for (int s = 1; s <= 5; ++s) log.write({s * 100.0, s * 1.0});
  }
  {
    MetricsLog log(dir, {"env_steps", "x"}, 300);  // the checkpoint was taken at 300
    log.write({400, 40});
  }
  EXPECT_EQ(slurp(dir / "metrics.csv"), "env_steps,x\n100,1\n200,2\n300,3\n400,40\n");
  const std::string jsonl = slurp(dir / "metrics.jsonl");
  EXPECT_EQ(
      jsonl,
      "{\"env_steps\":100,\"x\":1}\n{\"env_steps\":200,\"x\":2}\n{\"env_steps\":300,\"x\":3}\n"
      "{\"env_steps\":400,\"x\":40}\n");
}

// A crash or a full disk can leave a torn last row (even one cut inside its counter); a resume
// keeps only whole rows, so the log stays parseable.
TEST(MetricsLog, ResumeDropsTornRows) {
  const auto dir = scratch_dir("torn");
  {
    MetricsLog log(dir, {"env_steps", "x"});
    for (int s = 1; s <= 3; ++s) log.write({s * 100.0, s * 1.0});
  }
  std::ofstream(dir / "metrics.csv", std::ios::app) << "1";  // "1" of "1000,...": no newline
  std::ofstream(dir / "metrics.jsonl", std::ios::app) << "{\"env_steps\":1";
  {
    MetricsLog log(dir, {"env_steps", "x"}, 300);
    log.write({400, 4});
  }
  EXPECT_EQ(slurp(dir / "metrics.csv"), "env_steps,x\n100,1\n200,2\n300,3\n400,4\n");
  EXPECT_EQ(slurp(dir / "metrics.jsonl"),
            "{\"env_steps\":100,\"x\":1}\n{\"env_steps\":200,\"x\":2}\n"
            "{\"env_steps\":300,\"x\":3}\n{\"env_steps\":400,\"x\":4}\n");
  // A row with the wrong number of fields (a torn line followed by others) is dropped as well.
  std::ofstream(dir / "metrics.csv", std::ios::app) << "5\n";
  { MetricsLog log(dir, {"env_steps", "x"}, 400); }
  EXPECT_EQ(slurp(dir / "metrics.csv"), "env_steps,x\n100,1\n200,2\n300,3\n400,4\n");
}

TEST(MetricsLog, WrongRowWidthIsAnError) {
  MetricsLog log(scratch_dir("c"), {"a", "b"});
  EXPECT_THROW(log.write({1.0}), std::invalid_argument);
  EXPECT_THROW(log.column("c"), std::out_of_range);
  EXPECT_EQ(log.column("b"), 1u);
}

}  // namespace
}  // namespace onsac::train
