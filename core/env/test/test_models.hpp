// Where the tests find the MJCF models: Gymnasium's reference files (skipped when the folder is
// absent) and the project's own sims/.
#pragma once

#include <onsac/env/env.hpp>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

namespace testmodels {

namespace fs = std::filesystem;

inline fs::path source_dir() {
  const char* s = std::getenv("ONSAC_SOURCE_DIR");
  return s ? fs::path(s) : fs::path(".");
}
// ../shared/reference/gymnasium-mujoco-assets next to the repository, or "" when absent.
inline fs::path reference_dir() {
  const fs::path p = source_dir() / ".." / "shared" / "reference" / "gymnasium-mujoco-assets";
  return fs::is_directory(p) ? p : fs::path();
}
inline std::string reference_file(std::string_view id) {
  static const std::map<std::string, std::string, std::less<>> files = {
      {"InvertedPendulum-v5", "inverted_pendulum.xml"},
      {"InvertedDoublePendulum-v5", "inverted_double_pendulum.xml"},
      {"Reacher-v5", "reacher.xml"},
      {"Pusher-v5", "pusher_v5.xml"},
      {"Swimmer-v5", "swimmer.xml"},
      {"Hopper-v5", "hopper.xml"},
      {"Walker2d-v5", "walker2d_v5.xml"},
      {"HalfCheetah-v5", "half_cheetah.xml"},
      {"Ant-v5", "ant.xml"},
      {"Humanoid-v5", "humanoid.xml"},
      {"HumanoidStandup-v5", "humanoidstandup.xml"}};
  return files.find(id)->second;
}
// The model of `id` from `source` ("reference" or "sims"); "" when unavailable.
inline fs::path model(std::string_view source, std::string_view id) {
  if (source == "reference") {
    const fs::path d = reference_dir();
    return d.empty() ? fs::path() : d / reference_file(id);
  }
  const onsac::env::TaskParams p = onsac::env::default_task_params(id);
  const fs::path f = source_dir() / onsac::env::default_model(p);
  return fs::is_regular_file(f) ? f : fs::path();
}

}  // namespace testmodels
