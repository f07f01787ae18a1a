#include <onsac/env/env.hpp>
#include <onsac/env/resources.hpp>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <system_error>

namespace onsac::env {
namespace fs = std::filesystem;

std::vector<fs::path> data_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("ONSAC_DATA_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path() / ".." / "share" / "onsac").lexically_normal());
  return dirs;
}

fs::path find_data_file(const fs::path& relative) {
  const std::vector<fs::path> dirs = data_dirs();
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::is_regular_file(d / relative, ec)) return d / relative;
  }
  std::string msg = "cannot find the resource file '";
  msg.append(relative.generic_string()).append("'; searched:");
  for (const fs::path& d : dirs) msg.append(" ").append(d.string());
  msg.append(" (set ONSAC_DATA_DIR to the folder that holds sims/)");
  throw std::runtime_error(msg);
}

fs::path model_path(const TaskParams& params, const fs::path& config_dir) {
  const auto& xml = std::visit(
      [](const auto& p) -> const auto& { return p.xml_file; }, params);
  if (xml) {
    const fs::path p(*xml);
    return p.is_absolute() ? p : config_dir / p;
  }
  return find_data_file(default_model(params));
}

}  // namespace onsac::env
