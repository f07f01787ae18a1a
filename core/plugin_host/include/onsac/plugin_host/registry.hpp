// The plugin host: finds plugin files, runs the ABI handshake, and creates plugin objects whose
// lifetime keeps their library mapped.
//
// Search order (first match of a kind+name wins; later ones are reported as shadowed):
//   1. the directories (or files) given in the TOML config, [plugins] path;
//   2. the ONSAC_PLUGIN_PATH environment variable (colon separated);
//   3. the build tree's plugin directory, <exe dir>/../plugins;
//   4. the install tree's plugin directory, <exe dir>/../lib/onsac/plugins.
// Every candidate (*.so) is first read as a file: an ELF whose headers or loadable segments reach
// past its end (a truncated copy; dlopen would die of SIGBUS) and a library whose dynamic symbol
// table has no onsac_plugin_entry (not a plugin: it is never loaded, its constructors never run)
// are refused. The others are dlopen()ed with RTLD_NOW | RTLD_LOCAL, asked for their
// onsac_plugin_entry (which may not throw out of the host), and checked: ABI version, info record
// size, compiler identity, and the size/alignment of every exchanged structure. A file that fails
// is kept in rejected() with the reason. Libraries are never unloaded during the process (see
// docs/architecture.md).
#pragma once

#include <onsac/plugin.h>
#include <onsac/plugin_sdk.hpp>

#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace boost::dll {
class shared_library;
}

namespace onsac::host {

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A library that is no onsac plugin at all (no onsac_plugin_entry): e.g. a plugin's dependency
// kept next to it. Its entry may not come from a dependency: it must be in the file's own
// dynamic symbol table.
class NotAPlugin : public PluginError {
 public:
  using PluginError::PluginError;
};

const char* kind_name(uint32_t kind) noexcept;  // "environment", "optimizer", or "unknown"

// One entry of the search path and where it came from ("config", "ONSAC_PLUGIN_PATH", "build
// tree", "install tree").
struct SearchDir {
  std::filesystem::path path;
  std::string origin;
};

// The default search path (steps 2-4 above) preceded by `first` (step 1), labelled `origin`
// ("config" for [plugins] path, "--path" for the command line).
std::vector<SearchDir> search_path(std::span<const std::filesystem::path> first = {},
                                   std::string_view origin = "config");

struct PluginDescriptor {
  std::filesystem::path file;
  uint32_t kind = 0;  // onsac_plugin_kind
  std::string name;
  std::string version;
  std::string compiler;
  std::string description;
  std::vector<std::string> capabilities;
  std::span<const onsac_param_spec> params;  // points into the (never unloaded) library
  const onsac_plugin_info* info = nullptr;
  std::shared_ptr<boost::dll::shared_library> library;

  bool has_capability(std::string_view capability) const noexcept;
  // The plugin's extension `name` (see <onsac/extensions.h>), or nullptr.
  const void* extension(const char* name) const noexcept {
    return info && info->extension ? info->extension(name) : nullptr;
  }
};

struct Rejection {
  std::filesystem::path file;
  std::string reason;
  std::string origin;     // the SearchDir's origin of the file ("config", "ONSAC_PLUGIN_PATH", ...)
  bool shadowed = false;  // a valid plugin whose kind and name an earlier file already has
  bool not_a_plugin = false;  // a library without onsac_plugin_entry (NotAPlugin)
};

// Loads one file and runs the handshake. Throws PluginError naming the file and the reason.
PluginDescriptor inspect(const std::filesystem::path& file);

class PluginRegistry {
 public:
  PluginRegistry() = default;
  explicit PluginRegistry(std::vector<SearchDir> path) { scan(std::move(path)); }

  // Adds every plugin found in `path` (in order) to the registry.
  void scan(std::vector<SearchDir> path);

  const PluginDescriptor* try_find(uint32_t kind, std::string_view name) const noexcept;
  // Throws PluginError listing the plugins of that kind that were found, a near-miss suggestion,
  // the searched directories and the rejected files, and how to extend the search path.
  const PluginDescriptor& find(uint32_t kind, std::string_view name) const;

  std::span<const PluginDescriptor> plugins() const noexcept { return plugins_; }
  std::span<const Rejection> rejected() const noexcept { return rejected_; }
  std::span<const SearchDir> searched() const noexcept { return searched_; }

 private:
  std::vector<PluginDescriptor> plugins_;
  std::vector<Rejection> rejected_;
  std::vector<SearchDir> searched_;
};

namespace detail {
void* create_raw(const PluginDescriptor& plugin, uint32_t expected_kind,
                 const onsac_create_request& request);
}

// Creates an object of the plugin. The returned pointer's deleter calls the plugin's own destroy()
// and holds the library, so the code of the object stays mapped as long as any copy lives.
template <class Interface>
std::shared_ptr<Interface> create(const PluginDescriptor& plugin,
                                  const onsac_create_request& request) {
  void* raw = detail::create_raw(plugin, sdk::kind_of<Interface>::value, request);
  auto library = plugin.library;
  auto destroy = plugin.info->destroy;
  return std::shared_ptr<Interface>(static_cast<Interface*>(raw),
                                    [library, destroy](Interface* object) { destroy(object); });
}

}  // namespace onsac::host
