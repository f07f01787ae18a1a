#include <onsac/config/run_config.hpp>

namespace onsac::config {

std::filesystem::path RunSection::directory() const {
  if (!out.empty()) return out;
  return std::filesystem::path("runs") / (name + "-" + std::to_string(seed));
}

std::vector<std::filesystem::path> PluginsSection::directories(
    const std::filesystem::path& base) const {
  std::vector<std::filesystem::path> dirs;
  for (const std::string& p : path) {
    const std::filesystem::path dir(p);
    dirs.push_back(dir.is_absolute() ? dir.lexically_normal() : (base / dir).lexically_normal());
  }
  return dirs;
}

}  // namespace onsac::config
