// A parsed TOML configuration with source positions, command-line overrides, and raw sub-tables
// that are bound to a typed struct later (plugin sections, task parameters chosen at run time).
//
// TOML++ types appear here because the host needs them; they never cross a plugin boundary
// (plugins receive onsac_param_value records, see plugin_params.hpp).
#pragma once

#include <onsac/config/diagnostics.hpp>

#include <toml++/toml.h>

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace onsac::config {

class RawTable;

class Document {
 public:
  // An empty document (every struct read from it keeps its defaults).
  Document();
  // Parses a file; I/O and parse errors throw ConfigError with file:line:column. Messages name the
  // file as given, and base_directory() is its folder.
  static Document load(const std::filesystem::path& file);
  // Parses text; `name` stands for the file name in messages. base_directory() is ".".
  static Document parse(std::string_view text, std::string name = "<string>");

  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;
  Document(const Document&) = delete;  // raw tables refer into the one parsed tree
  Document& operator=(const Document&) = delete;
  ~Document();

  // `--set a.b.c=value`: the value is parsed as a TOML value (`3`, `"x"`, `[1, 2]`, `{ k = 1 }`);
  // a bare word that is not valid TOML (`Hopper-v5`) is taken as a string. Missing intermediate
  // tables are created; an existing value is replaced. Errors and every later diagnostic about the
  // value are located at "--set a.b.c". Must be called before anything is read from the document.
  void apply_override(std::string_view assignment);
  // All of them; errors of every assignment are reported together.
  void apply_overrides(std::span<const std::string> assignments);

  const std::string& name() const noexcept { return name_; }
  // Folder against which relative paths written in the file are resolved.
  const std::filesystem::path& base_directory() const noexcept { return base_; }
  // The overrides applied so far, as given.
  const std::vector<std::string>& overrides() const noexcept { return overrides_; }

  const toml::table& root() const noexcept { return *root_; }
  // The whole document as a raw table (what read() binds).
  RawTable table() const;

 private:
  Document(std::shared_ptr<toml::table> root, std::string name, std::filesystem::path base);
  std::shared_ptr<toml::table> root_;
  std::string name_;
  std::filesystem::path base_;
  std::vector<std::string> overrides_;
};

namespace detail {
struct RawAccess;
}

// A sub-table kept as written, with its source positions, to be checked later against a struct
// (bind<T>()) or a plugin's parameter list (resolve_params()). Cheap to copy: it shares the parsed
// tree, which stays alive as long as any RawTable refers into it. Some keys of the underlying table
// may be hidden (those already consumed by the enclosing struct, e.g. `plugin` of a plugin
// section).
class RawTable {
 public:
  RawTable() = default;
  // An in-memory table (no source positions), e.g. resolved plugin parameters.
  RawTable(toml::table table, std::string path);

  // Key path of the table, e.g. "optimizer.actor" ("" for the document root).
  const std::string& path() const noexcept { return path_; }
  bool empty() const;
  bool contains(std::string_view key) const;
  // Visible keys in TOML order (sorted).
  std::vector<std::string> keys() const;
  // The visible entries, copied (copies carry no positions).
  toml::table copy() const;
  // The node of a key (hidden keys included), or nullptr.
  const toml::node* get(std::string_view key) const;
  // Where the table is written; for a table absent from the file, where it would go (the nearest
  // enclosing table that exists).
  const SourceLocation& location() const noexcept { return where_; }
  // Where the value of `key` is written (hidden keys included); location() if absent.
  SourceLocation location_of(std::string_view key) const;
  // Where `key` itself is written (hidden keys included); location() if absent.
  SourceLocation key_location(std::string_view key) const;

  // Same visible keys and values (positions are not compared).
  friend bool operator==(const RawTable& a, const RawTable& b);

 private:
  friend struct detail::RawAccess;
  std::shared_ptr<const toml::table> table_;  // null: the table is absent
  std::string path_;
  SourceLocation where_;
  std::vector<std::string> hidden_;
};

// Formats a table as TOML that reads back to the same values: floats in their shortest exact
// form (`0.1`, `1e-300`, `inf`, `nan`), strings escaped, sub-tables as [headers] and tables inside
// arrays inline. Keys that are not bare are quoted.
std::string format_toml(const toml::table& table);
// One value as TOML text (`"x"`, `3`, `[1.0, inf]`, `{ a = 1 }`).
std::string format_value(const toml::node& node);
// A key path component, quoted when it is not a bare key.
std::string format_key(std::string_view key);
// "a.b" + "c" -> "a.b.c" (the component quoted when needed); a root path "" gives just "c".
std::string join_key(std::string_view path, std::string_view key);

// Where a node is written; nodes made in memory report `fallback`.
SourceLocation location_of(const toml::source_region& region,
                           std::string_view fallback = "<generated>");

}  // namespace onsac::config
