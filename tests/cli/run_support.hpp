// What the run-level tests compare: metrics without the wall-clock columns, and checkpoints
// section by section (all but the one that holds time).
#pragma once

#include <onsac/train/checkpoint.hpp>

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

// Columns that measure time: wall_time and every rate (*_per_s).
inline bool is_time_column(const std::string& name) {
  return name == "wall_time" || name.rfind("time_", 0) == 0 ||  // ON-SAC's time_collect, ...
         (name.size() > 6 && name.compare(name.size() - 6, 6, "_per_s") == 0);
}

// metrics.csv of a run without its time columns.
inline std::string metrics_without_time(const std::filesystem::path& run) {
  std::ifstream in(run / "metrics.csv");
  std::string line, out;
  std::vector<bool> keep;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (header) {
      for (const auto& h : cells) keep.push_back(!is_time_column(h));
      header = false;
    }
    for (size_t i = 0; i < cells.size(); ++i)
      if (i < keep.size() && keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

// Every checkpoint section but time/wall_time is bitwise equal.
inline void expect_same_checkpoints(const std::filesystem::path& a,
                                    const std::filesystem::path& b) {
  const auto ca = train::Checkpoint::read(a / "checkpoint.bin");
  const auto cb = train::Checkpoint::read(b / "checkpoint.bin");
  ASSERT_EQ(ca.names(), cb.names());
  for (const auto& name : ca.names()) {
    if (name == "time/wall_time") continue;
    const auto x = ca.get(name), y = cb.get(name);
    ASSERT_EQ(x.size(), y.size()) << name;
    EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin())) << "section " << name << " differs";
  }
}

// Starts `onsac train --config config --out out` and kills it with SIGKILL as soon as its first
// checkpoint exists. Returns false (with a test failure) if the run ended before it was killed.
inline bool train_and_kill_after_first_checkpoint(const std::string& onsac,
                                                  const std::filesystem::path& config,
                                                  const std::filesystem::path& out,
                                                  std::chrono::seconds patience) {
  const pid_t pid = fork();
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return false;
  }
  if (pid == 0) {
    const std::string c = config.string(), o = out.string();
    execl(onsac.c_str(), onsac.c_str(), "train", "--config", c.c_str(), "--out", o.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (!std::filesystem::exists(out / "checkpoint.bin") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFSIGNALED(status)) {
    ADD_FAILURE() << "the run finished before it could be killed";
    return false;
  }
  return true;
}

}  // namespace onsac::test
