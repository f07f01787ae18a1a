#include <onsac/config/diagnostics.hpp>

#include <algorithm>
#include <string_view>
#include <tuple>

namespace onsac::config {

namespace {

constexpr std::string_view kCommandLinePrefix = "--set ";

std::string join(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const Diagnostic& d : diagnostics) {
    if (!text.empty()) text += '\n';
    text += d.str();
  }
  return text;
}

}  // namespace

bool SourceLocation::from_command_line() const { return source.starts_with(kCommandLinePrefix); }

std::string SourceLocation::str() const {
  if (line == 0 || from_command_line()) return source;
  return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string Diagnostic::str() const {
  std::string text = where.str() + ": error: ";
  if (!key.empty()) text += key + ": ";
  text += message;
  if (!hint.empty()) text += "\n  hint: " + hint;
  return text;
}

void sort_diagnostics(std::vector<Diagnostic>& diagnostics) {
  std::stable_sort(diagnostics.begin(), diagnostics.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     const bool ca = a.where.from_command_line();
                     const bool cb = b.where.from_command_line();
                     if (ca || cb) return !ca && cb;  // overrides last, in the order given
                     return std::tie(a.where.source, a.where.line, a.where.column) <
                            std::tie(b.where.source, b.where.line, b.where.column);
                   });
}

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error([&] {
        sort_diagnostics(diagnostics);
        return join(diagnostics);
      }()),
      diagnostics_(std::move(diagnostics)) {}

ConfigError::ConfigError(Diagnostic diagnostic)
    : ConfigError(std::vector<Diagnostic>{std::move(diagnostic)}) {}

void Diagnostics::error(SourceLocation where, std::string key, std::string message,
                        std::string hint) {
  list_.push_back(
      Diagnostic{std::move(where), std::move(key), std::move(message), std::move(hint)});
}

void Diagnostics::append(const ConfigError& e) {
  list_.insert(list_.end(), e.diagnostics().begin(), e.diagnostics().end());
}

void Diagnostics::throw_if_any() const {
  if (!list_.empty()) throw ConfigError(list_);
}

}  // namespace onsac::config
