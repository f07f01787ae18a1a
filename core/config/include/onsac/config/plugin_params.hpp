// Plugin sections: tables such as
//
//   [optimizer.actor]
//   plugin = "rmsprop"
//   learning_rate = 3e-4
//   decay = 0.9
//
// whose keys other than `plugin` are only known once the plugin is loaded. The section is read
// like any struct (PluginSection); the remaining keys are kept with their positions and checked
// later against the plugin's onsac_param_spec list by resolve_params(), which gives unknown keys,
// wrong types, ranges and choices the same messages as every other key. The result owns plain
// onsac_param_value records for the plugin's create() and can be written back into the resolved
// config.
#pragma once

#include <onsac/plugin.h>
#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>
#include <onsac/config/document.hpp>

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace onsac::config {

struct PluginSection {
  std::string plugin;  // the plugin's name
  RawTable params;     // every other key, with positions

  template <class V>
  void visit(V& v) {
    v("plugin", plugin, "name of the plugin (`onsac plugins` lists them)", required());
    v.rest(params, "the plugin's parameters (`onsac plugins --verbose` lists them)");
  }
  // Where `plugin = ...` is written, for "unknown plugin" errors.
  SourceLocation plugin_location() const { return params.location_of("plugin"); }
  std::string plugin_key() const { return join_key(params.path(), "plugin"); }

  bool operator==(const PluginSection&) const = default;
};

// The resolved parameters of one plugin: one value per spec, in spec order. Owns every string it
// points to; the pointers stay valid while the object lives (also across copies and moves).
class ResolvedParams {
 public:
  ResolvedParams() = default;
  ResolvedParams(const ResolvedParams& other);
  ResolvedParams& operator=(const ResolvedParams& other);
  ResolvedParams(ResolvedParams&& other) noexcept;
  ResolvedParams& operator=(ResolvedParams&& other) noexcept;
  ~ResolvedParams() = default;

  const onsac_param_value* data() const noexcept { return values_.data(); }
  std::size_t size() const noexcept { return values_.size(); }
  std::span<const onsac_param_value> values() const noexcept { return values_; }
  // The value named `name`, or nullptr.
  const onsac_param_value* find(std::string_view name) const;

  // Every resolved value (defaults included) as a table, to write back into the resolved config:
  //   section.params = resolved.table();
  RawTable table() const;

 private:
  friend ResolvedParams resolve_params(const RawTable&, const onsac_param_spec*, std::size_t,
                                       std::string_view);
  void relink();

  std::string path_;
  std::vector<std::string> names_;
  std::vector<std::string> strings_;  // STRING values; empty for the others
  std::vector<onsac_param_value> values_;
};

// Checks the keys of `params` against the plugin's specs (unknown key with a suggestion from the
// spec names, type, range with the exclusive flags, choices), fills in defaults, and returns the
// values in spec order. Throws ConfigError with every problem; std::invalid_argument for a
// malformed spec list (a plugin bug).
ResolvedParams resolve_params(const RawTable& params, const onsac_param_spec* specs, std::size_t n,
                              std::string_view plugin_name);
inline ResolvedParams resolve_params(const PluginSection& section, const onsac_param_spec* specs,
                                     std::size_t n) {
  return resolve_params(section.params, specs, n, section.plugin);
}

// The documentation of a plugin's parameters, in the format of describe(); keys get `prefix`.
std::vector<KeyDoc> describe_params(const onsac_param_spec* specs, std::size_t n,
                                    std::string_view prefix = {});
// The bound of a FLOAT / INT spec (min/max with the exclusive flags).
Bound bound_of(const onsac_param_spec& spec);

}  // namespace onsac::config
