#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace onsac::config {
// Readable gtest output for locations.
inline void PrintTo(const SourceLocation& where, std::ostream* os) {
  *os << where.source << ":" << where.line << ":" << where.column;
}
}  // namespace onsac::config

namespace onsac::config::test {

// The diagnostics of reading `text` into T; fails the test if reading succeeds.
template <class T>
std::vector<onsac::config::Diagnostic> errors_of(std::string_view text,
                                                 std::string name = "test.toml") {
  try {
    auto doc = onsac::config::Document::parse(text, std::move(name));
    (void)onsac::config::read<T>(doc);
  } catch (const onsac::config::ConfigError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << text;
  return {};
}

// The full message of reading `text` into T ("" if it succeeds, which fails the test).
template <class T>
std::string message_of(std::string_view text, std::string name = "test.toml") {
  try {
    auto doc = onsac::config::Document::parse(text, std::move(name));
    (void)onsac::config::read<T>(doc);
  } catch (const onsac::config::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << text;
  return {};
}

template <class T>
T read_text(std::string_view text) {
  auto doc = onsac::config::Document::parse(text, "test.toml");
  return onsac::config::read<T>(doc);
}

}  // namespace onsac::config::test
