// Positions and error messages of the configuration library.
//
// Every problem found in a configuration becomes one Diagnostic; a whole document is checked before
// anything is reported, and the collected diagnostics are thrown together as one ConfigError whose
// what() is the full, sorted report:
//
//   configs/x.toml:12:3: error: optimizer.actor.lerning_rate: unknown key 'lerning_rate' in
//   [optimizer.actor]; did you mean 'learning_rate'?
//     hint: ...
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace onsac::config {

// Where a value, key or table was written. `source` is the file name as the user gave it, or
// "--set a.b.c" for a command-line override (which has no meaningful line and column).
struct SourceLocation {
  std::string source;
  uint32_t line = 0;  // 1-based; 0 = no position (command line, generated, unreadable file)
  uint32_t column = 0;

  bool from_command_line() const;
  // "file:line:column", or just the source when there is no position.
  std::string str() const;
  bool operator==(const SourceLocation&) const = default;
};

struct Diagnostic {
  SourceLocation where;
  std::string key;      // full key path, e.g. "optimizer.actor.decay"; empty for parse errors
  std::string message;  // what is wrong
  std::string hint;     // how to fix it; may be empty

  // "<where>: error: <key>: <message>" + "\n  hint: <hint>" when there is one.
  std::string str() const;
};

// Thrown for every configuration problem (parse error, unknown key, wrong type, out of range, ...).
// Holds every diagnostic of the document, sorted by position.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  explicit ConfigError(Diagnostic diagnostic);

  const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Sorts diagnostics the way they are reported: file positions by (source, line, column), then
// command-line overrides in the order they were given.
void sort_diagnostics(std::vector<Diagnostic>& diagnostics);

// Collects diagnostics while a document is checked.
class Diagnostics {
 public:
  void add(Diagnostic d) { list_.push_back(std::move(d)); }
  void error(SourceLocation where, std::string key, std::string message, std::string hint = {});
  void append(const ConfigError& e);

  bool empty() const noexcept { return list_.empty(); }
  std::size_t size() const noexcept { return list_.size(); }
  const std::vector<Diagnostic>& list() const noexcept { return list_; }

  // Throws a ConfigError holding everything collected so far, if anything was.
  void throw_if_any() const;

 private:
  std::vector<Diagnostic> list_;
};

}  // namespace onsac::config
