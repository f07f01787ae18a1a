#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace onsac::config {

namespace {

constexpr std::string_view kWhitespace = " \t";

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(kWhitespace);
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(kWhitespace);
  return s.substr(b, e - b + 1);
}

std::size_t assignment_sign(std::string_view s);

// Line `n` (1-based) of text, without its line break; empty past the end.
std::string_view line_of(std::string_view text, std::size_t n) {
  std::size_t start = 0;
  for (std::size_t i = 1; i < n && start != std::string_view::npos; ++i) {
    start = text.find('\n', start);
    if (start != std::string_view::npos) ++start;
  }
  if (start == std::string_view::npos || start > text.size()) return {};
  std::string_view line = text.substr(start);
  line = line.substr(0, line.find('\n'));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// The table of the last [header] (or [[header]]) of text before `at`: "" for the root.
std::string table_before(std::string_view text, const char* at) {
  std::string table;
  for (std::size_t pos = 0; pos < text.size() && text.data() + pos < at;) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view l = trim(text.substr(pos, end - pos));
    if (l.size() > 2 && l.front() == '[') {
      l.remove_prefix(l[1] == '[' ? 2 : 1);
      table = std::string(trim(l.substr(0, l.find(']'))));
    }
    pos = end + 1;
  }
  return table;
}

// A syntax error, with the key of its line when the error lies in that key's value (an error at
// the start of a line is often the previous line's unfinished value), and a hint: the usual fix
// for a bare word as a value, otherwise the line as written.
Diagnostic parse_diagnostic(const toml::parse_error& e, std::string_view text,
                            std::string_view name) {
  const std::string_view line = line_of(text, e.source().begin.line);
  const std::string_view stripped = trim(line);
  std::string key, hint;
  const std::size_t eq = assignment_sign(line);
  const bool in_value = !stripped.empty() && stripped.front() != '[' && stripped.front() != '#' &&
                        eq != std::string_view::npos && e.source().begin.column > eq + 1;
  if (in_value) {
    const std::string_view written_key = trim(line.substr(0, eq));
    const std::string table = table_before(text, line.data());
    key = table.empty() ? std::string(written_key) : table + "." + std::string(written_key);
    std::string_view value = trim(line.substr(eq + 1));
    if (const auto hash = value.find(" #"); hash != std::string_view::npos)
      value = trim(value.substr(0, hash));
    const bool bare_word = !value.empty() && std::all_of(value.begin(), value.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    });
    const bool number_like =
        !value.empty() &&
        (std::isdigit(static_cast<unsigned char>(value[0])) || value[0] == '-' || value[0] == '.');
    if (bare_word && !number_like)
      hint =
          "strings need quotes: " + std::string(written_key) + " = \"" + std::string(value) + "\"";
  }
  if (hint.empty() && (in_value || (!stripped.empty() && stripped.front() == '[')))
    hint = "the line reads: " + std::string(stripped);
  return Diagnostic{location_of(e.source(), name), std::move(key), std::string(e.description()),
                    std::move(hint)};
}

std::shared_ptr<toml::table> parse_text(std::string_view text, const std::string& name) {
  try {
    return std::make_shared<toml::table>(toml::parse(text, std::string_view(name)));
  } catch (const toml::parse_error& e) {
    throw ConfigError(parse_diagnostic(e, text, name));
  }
}

// Position of the first '=' outside quotes, or npos.
std::size_t assignment_sign(std::string_view s) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '=') {
      return i;
    }
  }
  return std::string_view::npos;
}

std::string basic_string(std::string_view s) {
  toml::value<std::string> v{std::string(s)};
  return format_value(v);
}

// Moves the override tree `src` into `dst`. Tables that the override's dotted key implies are
// descended into; the final value (including an inline table) replaces what was there.
void merge(toml::table& dst, toml::table& src, const std::string& path, const SourceLocation& where,
           const std::string& key_text) {
  for (auto&& [k, v] : src) {
    const std::string sub_path = join_key(path, k.str());
    toml::table* src_table = v.as_table();
    if (src_table != nullptr && !src_table->is_inline()) {
      toml::node* existing = dst.get(k.str());
      if (existing == nullptr) {
        dst.insert_or_assign(k, std::move(v));
        continue;
      }
      toml::table* dst_table = existing->as_table();
      if (dst_table == nullptr) {
        throw ConfigError(Diagnostic{where,
                                     key_text,
                                     "cannot set a key inside '" + sub_path + "', which is " +
                                         detail::kind_name(*existing) + " in " +
                                         location_of(existing->source()).str(),
                                     {}});
      }
      merge(*dst_table, *src_table, sub_path, where, key_text);
    } else {
      dst.insert_or_assign(k, std::move(v));
    }
  }
}

}  // namespace

SourceLocation location_of(const toml::source_region& region, std::string_view fallback) {
  SourceLocation loc;
  loc.source = region.path ? *region.path : std::string(fallback);
  loc.line = region.begin.line;
  loc.column = region.begin.column;
  return loc;
}

// ---- Document ----

Document::Document() : Document(std::make_shared<toml::table>(), "<empty>", ".") {}

Document::Document(std::shared_ptr<toml::table> root, std::string name, std::filesystem::path base)
    : root_(std::move(root)), name_(std::move(name)), base_(std::move(base)) {}

Document::Document(Document&&) noexcept = default;
Document& Document::operator=(Document&&) noexcept = default;
Document::~Document() = default;

Document Document::load(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw ConfigError(
        Diagnostic{SourceLocation{name, 0, 0}, {}, "cannot read the file: it is a directory", {}});
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ConfigError(Diagnostic{SourceLocation{name, 0, 0},
                                 {},
                                 "cannot read the file: " + std::string(std::strerror(err)),
                                 {}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::filesystem::path base = file.parent_path();
  if (base.empty()) base = ".";
  return Document(parse_text(text.str(), name), name, std::move(base));
}

Document Document::parse(std::string_view text, std::string name) {
  auto root = parse_text(text, name);
  return Document(std::move(root), std::move(name), ".");
}

void Document::apply_override(std::string_view assignment) {
  if (root_.use_count() > 1) {
    throw std::logic_error("Document::apply_override after raw tables were taken from it");
  }
  const std::size_t eq = assignment_sign(assignment);
  const std::string key_text(trim(assignment.substr(0, eq)));
  const std::string source =
      "--set " + (eq == std::string_view::npos ? std::string(assignment) : key_text);
  const SourceLocation where{source, 0, 0};
  auto fail = [&](std::string message, std::string hint = {}) {
    throw ConfigError(Diagnostic{where, key_text, std::move(message), std::move(hint)});
  };
  if (eq == std::string_view::npos) {
    fail("expected key=value", "e.g. --set run.seed=3");
  }
  if (key_text.empty()) fail("the key is missing", "e.g. --set run.seed=3");
  const std::string_view value_text = trim(assignment.substr(eq + 1));

  // The key alone must be a valid TOML (dotted) key.
  try {
    (void)toml::parse(key_text + " = 0", std::string_view(source));
  } catch (const toml::parse_error& e) {
    fail("invalid key: " + std::string(e.description()),
         "keys are dotted TOML keys, e.g. optimizer.actor.learning_rate");
  }
  if (value_text.empty())
    fail("the value is missing", "write --set " + key_text + "=\"\" for an empty string");

  toml::table parsed;
  try {
    parsed = toml::parse(key_text + " = " + std::string(value_text), std::string_view(source));
  } catch (const toml::parse_error& e) {
    const char first = value_text.front();
    if (first == '"' || first == '\'' || first == '[' || first == '{') {
      fail("invalid value: " + std::string(e.description()));
    }
    // A bare word such as Hopper-v5: take it as a string.
    parsed = toml::parse(key_text + " = " + basic_string(value_text), std::string_view(source));
  }
  merge(*root_, parsed, std::string(), where, key_text);
  overrides_.emplace_back(assignment);
}

void Document::apply_overrides(std::span<const std::string> assignments) {
  Diagnostics diagnostics;
  for (const std::string& a : assignments) {
    try {
      apply_override(a);
    } catch (const ConfigError& e) {
      diagnostics.append(e);
    }
  }
  diagnostics.throw_if_any();
}

RawTable Document::table() const {
  return detail::RawAccess::capture(root_, root_.get(), std::string(),
                                    location_of(root_->source(), name_), {});
}

// ---- RawTable ----

RawTable::RawTable(toml::table table, std::string path)
    : table_(std::make_shared<const toml::table>(std::move(table))),
      path_(std::move(path)),
      where_{"<generated>", 0, 0} {}

namespace detail {

RawTable RawAccess::capture(std::shared_ptr<const toml::table> owner, const toml::table* table,
                            std::string path, SourceLocation where,
                            std::vector<std::string> hidden) {
  RawTable r;
  if (table != nullptr) r.table_ = std::shared_ptr<const toml::table>(std::move(owner), table);
  r.path_ = std::move(path);
  r.where_ = std::move(where);
  r.hidden_ = std::move(hidden);
  return r;
}

}  // namespace detail

namespace {

bool is_hidden(const std::vector<std::string>& hidden, std::string_view key) {
  return std::find(hidden.begin(), hidden.end(), key) != hidden.end();
}

}  // namespace

bool RawTable::empty() const {
  if (!table_) return true;
  for (auto&& [k, v] : *table_) {
    if (!is_hidden(hidden_, k.str())) return false;
  }
  return true;
}

bool RawTable::contains(std::string_view key) const {
  return table_ && !is_hidden(hidden_, key) && table_->contains(key);
}

std::vector<std::string> RawTable::keys() const {
  std::vector<std::string> out;
  if (!table_) return out;
  for (auto&& [k, v] : *table_) {
    if (!is_hidden(hidden_, k.str())) out.emplace_back(k.str());
  }
  return out;
}

toml::table RawTable::copy() const {
  toml::table out;
  if (!table_) return out;
  for (auto&& [k, v] : *table_) {
    if (!is_hidden(hidden_, k.str())) out.insert_or_assign(k.str(), v);
  }
  return out;
}

const toml::node* RawTable::get(std::string_view key) const {
  return table_ ? table_->get(key) : nullptr;
}

SourceLocation RawTable::location_of(std::string_view key) const {
  const toml::node* n = get(key);
  return n ? config::location_of(n->source()) : where_;
}

SourceLocation RawTable::key_location(std::string_view key) const {
  if (!table_) return where_;
  const auto it = table_->find(key);
  return it == table_->end() ? where_ : config::location_of(it->first.source());
}

bool operator==(const RawTable& a, const RawTable& b) { return a.copy() == b.copy(); }

}  // namespace onsac::config
