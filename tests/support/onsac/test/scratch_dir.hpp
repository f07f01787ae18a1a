// Scratch space for tests under the system's temporary directory, one tree per test process:
//   scratch_root("onsac_ckpt_test")          -> <tmp>/onsac_ckpt_test_<pid>/ (created)
//   scratch_dir("onsac_train_cli", "resume") -> <tmp>/onsac_train_cli_<pid>/resume/ (emptied)
// Every tree handed out is removed when the process exits, unless a test of the process failed:
// then it stays for a look (ctest runs one test per process, so it holds that test's files).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <set>
#include <string>

namespace onsac::test {

namespace detail {
class ScratchRoots {
 public:
  static ScratchRoots& instance() {
    static ScratchRoots roots;
    return roots;
  }
  void add(const std::filesystem::path& root) {
    const std::lock_guard<std::mutex> lock(mutex_);
    roots_.insert(root);
  }
  ~ScratchRoots() {
    // GoogleTest's UnitTest singleton is never destroyed, so it can be asked here.
    if (::testing::UnitTest::GetInstance()->Failed()) return;
    std::error_code ec;
    for (const auto& r : roots_) std::filesystem::remove_all(r, ec);
  }

 private:
  std::mutex mutex_;
  std::set<std::filesystem::path> roots_;
};
}  // namespace detail

inline std::filesystem::path scratch_root(const std::string& prefix) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root);
  detail::ScratchRoots::instance().add(root);
  return root;
}

inline std::filesystem::path scratch_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = scratch_root(prefix) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace onsac::test
