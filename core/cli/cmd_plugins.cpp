// `onsac plugins`: every plugin found on the search path, and every file rejected with the reason.
#include "command.hpp"

#include <onsac/plugin_host/registry.hpp>

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace onsac::cli {
namespace {

struct PluginsOptions {
  std::vector<std::string> paths;
  bool verbose = false;
};

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

// Shortest text that reads back to the same double.
std::string number(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string describe_param(const onsac_param_spec& p) {
  std::string s;
  switch (p.type) {
    case ONSAC_PARAM_FLOAT:
      s = "float = " + number(p.default_number);
      break;
    case ONSAC_PARAM_INT:
      s = "int = " + number(p.default_number);
      break;
    case ONSAC_PARAM_BOOL:
      s = std::string("bool = ") + (p.default_number != 0.0 ? "true" : "false");
      break;
    default:
      s = std::string("string = \"") + (p.default_string ? p.default_string : "") + "\"";
  }
  if (p.type == ONSAC_PARAM_FLOAT || p.type == ONSAC_PARAM_INT) {
    if (std::isfinite(p.min_value) || std::isfinite(p.max_value))
      s += std::string(" in ") + ((p.flags & ONSAC_PARAM_MIN_EXCLUSIVE) ? "(" : "[") +
           number(p.min_value) + ", " + number(p.max_value) +
           ((p.flags & ONSAC_PARAM_MAX_EXCLUSIVE) ? ")" : "]");
  }
  if (p.type == ONSAC_PARAM_STRING && p.choices) s += std::string(" one of ") + p.choices;
  if (p.doc && *p.doc) s += std::string("  # ") + p.doc;
  return s;
}

int run_plugins(const PluginsOptions& o) {
  std::vector<std::filesystem::path> extra(o.paths.begin(), o.paths.end());
  host::PluginRegistry reg(host::search_path(extra, "--path"));

  std::printf("Plugins found (%zu):\n", reg.plugins().size());
  for (const auto& p : reg.plugins()) {
    std::printf("  %-11s %-12s %-8s %s\n", host::kind_name(p.kind), p.name.c_str(),
                p.version.c_str(), p.file.string().c_str());
    std::printf("              capabilities: %s\n",
                p.capabilities.empty() ? "-" : join(p.capabilities, ", ").c_str());
    if (!p.description.empty()) std::printf("              %s\n", p.description.c_str());
    if (o.verbose)
      for (const auto& spec : p.params)
        std::printf("              %s: %s\n", spec.name, describe_param(spec).c_str());
  }
  std::printf("Rejected files (%zu):\n", reg.rejected().size());
  for (const auto& r : reg.rejected())
    std::printf("  %s\n      %s\n", r.file.string().c_str(), r.reason.c_str());
  std::printf("Search path:\n");
  for (const auto& d : reg.searched()) {
    std::error_code ec;
    const bool exists = std::filesystem::exists(d.path, ec);
    std::printf("  %s (%s)%s\n", d.path.string().c_str(), d.origin.c_str(),
                exists ? "" : " [does not exist]");
  }
  return kSuccess;
}

}  // namespace

void register_plugins(CLI::App& app, Action& action) {
  auto opts = std::make_shared<PluginsOptions>();
  CLI::App* sub = app.add_subcommand(
      "plugins",
      "List every plugin found (kind, name, version, file, capabilities) and every rejected file "
      "with the reason. Search order: --path, ONSAC_PLUGIN_PATH, the build tree, the install "
      "tree.");
  sub->add_option("--path", opts->paths,
                  "Extra plugin directory or file (repeatable), searched first");
  sub->add_flag("-v,--verbose", opts->verbose, "Also list each plugin's parameters");
  sub->callback([opts, &action] { action = [opts] { return run_plugins(*opts); }; });
}

}  // namespace onsac::cli
