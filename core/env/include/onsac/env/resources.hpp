// Where the project's resource files (sims/*.xml) are found at run time, never through a path of
// the build machine. The data directories, in order:
//   1. $ONSAC_DATA_DIR, when set;
//   2. <directory of the running executable>/../share/onsac (the install tree; the build tree has
//      the same layout: <build>/share/onsac/sims links to the source sims/).
#pragma once

#include <onsac/env/task_params.hpp>

#include <filesystem>
#include <vector>

namespace onsac::env {

std::vector<std::filesystem::path> data_dirs();
// The first data directory holding `relative` (e.g. "sims/hopper.xml"); throws
// std::runtime_error naming the file and every directory searched.
std::filesystem::path find_data_file(const std::filesystem::path& relative);
// The model file of a task: its xml_file when set (relative to `config_dir`), otherwise the
// project's model sims/<file> from the data directories.
std::filesystem::path model_path(const TaskParams& params, const std::filesystem::path& config_dir);

}  // namespace onsac::env
