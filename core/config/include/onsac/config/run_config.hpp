// The top-level run configuration. Each section is a plain struct with a visit(); adding a section
// is a three-line change here (include its header, add the member, add one v(...) line) -- see
// core/config/README.md.
#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>
#include <onsac/config/plugin_params.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace onsac::config {

struct RunSection {
  std::uint64_t seed = 0;
  std::string name = "onsac";
  std::string out;  // empty: runs/<name>-<seed>

  template <class V>
  void visit(V& v) {
    v("seed", seed, "seed of every random stream of the run");
    v("name", name, "name of the run (used in the default run directory)");
    v("out", out, "run directory; empty for runs/<name>-<seed>");
  }
  // `out`, or runs/<name>-<seed> when it is empty.
  std::filesystem::path directory() const;
  bool operator==(const RunSection&) const = default;
};

struct PluginsSection {
  std::vector<std::string> path;  // relative entries are relative to the config file's folder

  template <class V>
  void visit(V& v) {
    v("path", path,
      "extra plugin directories or .so files, searched first (relative to the config file)");
  }
  // The directories with relative entries resolved against `base` (Document::base_directory()).
  std::vector<std::filesystem::path> directories(const std::filesystem::path& base) const;
  bool operator==(const PluginsSection&) const = default;
};

struct RunConfig {
  std::string algorithm = "onsac";
  RunSection run;
  PluginsSection plugins;
  std::map<std::string, PluginSection> optimizer;  // by role: actor, critic, temperature, ...

  template <class V>
  void visit(V& v) {
    v("algorithm", algorithm, "training algorithm");
    v("run", run, "what the run is called, where it writes, how it is seeded");
    v("plugins", plugins, "where plugins are searched");
    v("optimizer", optimizer, "one optimizer plugin per role: [optimizer.actor], ...");
  }
  bool operator==(const RunConfig&) const = default;
};

}  // namespace onsac::config
