#include <onsac/config/binding.hpp>
#include <onsac/config/suggest.hpp>

#include <algorithm>
#include <stdexcept>

namespace onsac::config {

namespace {

std::string table_name(const std::string& path) {
  return path.empty() ? std::string("the top-level table") : "[" + path + "]";
}

std::string list(const std::vector<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) {
    if (!out.empty()) out += ", ";
    out += k;
  }
  return out;
}

}  // namespace

// ---- Reader ----

Reader::Reader(const toml::table* table, std::string path, SourceLocation where,
               detail::ReadCtx& ctx, std::span<const std::string> hidden)
    : table_(table), path_(std::move(path)), where_(std::move(where)), ctx_(ctx), hidden_(hidden) {}

void Reader::declare(std::string_view key) {
  if (std::find(declared_.begin(), declared_.end(), key) != declared_.end()) {
    throw std::logic_error("config key '" + join_key(path_, key) +
                           "' is declared twice in visit()");
  }
  declared_.emplace_back(key);
}

const toml::node* Reader::find(std::string_view key) const {
  if (table_ == nullptr) return nullptr;
  if (std::find(hidden_.begin(), hidden_.end(), key) != hidden_.end()) return nullptr;
  return table_->get(key);
}

void Reader::missing(std::string_view key, const std::string& path) {
  ctx_.diagnostics->error(
      where_, path, "missing required key '" + std::string(key) + "' in " + table_name(path_));
}

void Reader::rest(RawTable& out, std::string_view /*doc*/) { rest_ = &out; }

void Reader::finish() {
  if (rest_ != nullptr) {
    std::vector<std::string> hidden(hidden_.begin(), hidden_.end());
    hidden.insert(hidden.end(), declared_.begin(), declared_.end());
    *rest_ = detail::RawAccess::capture(table_ ? ctx_.owner : nullptr, table_, path_, where_,
                                        std::move(hidden));
    return;
  }
  if (table_ == nullptr) return;
  for (auto&& [k, v] : *table_) {
    const std::string_view key = k.str();
    if (std::find(hidden_.begin(), hidden_.end(), key) != hidden_.end()) continue;
    if (std::find(declared_.begin(), declared_.end(), key) != declared_.end()) continue;
    std::string message = "unknown key '" + std::string(key) + "' in " + table_name(path_);
    std::string hint;
    if (auto near = suggest(key, declared_)) {
      message += "; did you mean '" + *near + "'?";
    } else if (declared_.empty()) {
      hint = table_name(path_) + " takes no keys";
    } else {
      hint = "the keys of " + table_name(path_) + " are: " + list(declared_);
    }
    ctx_.diagnostics->error(location_of(k.source()), join_key(path_, key), std::move(message),
                            std::move(hint));
  }
}

// ---- Validator ----

void Validator::error_at(std::string_view key, std::string message, std::string hint) {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  diagnostics_.error(n ? location_of(n->source()) : where_, join_key(path_, key),
                     std::move(message), std::move(hint));
}

void Validator::error(std::string message, std::string hint) {
  diagnostics_.error(where_, path_, std::move(message), std::move(hint));
}

// ---- Writer / Describer ----

void Writer::rest(const RawTable& raw, std::string_view /*doc*/) {
  for (auto&& [k, v] : raw.copy()) out_.insert_or_assign(k, std::move(v));
}

void Describer::rest(const RawTable& /*raw*/, std::string_view doc) {
  out_.push_back(
      KeyDoc{prefix_.empty() ? std::string("*") : prefix_ + ".*", "any", {}, std::string(doc), {}});
}

std::string format_description(std::span<const KeyDoc> keys) {
  std::size_t key_w = 0;
  std::size_t type_w = 0;
  for (const KeyDoc& k : keys) {
    key_w = std::max(key_w, k.key.size());
    type_w = std::max(type_w, k.type.size());
  }
  std::string out;
  for (const KeyDoc& k : keys) {
    std::string line = k.key;
    line.resize(key_w + 2, ' ');
    line += k.type;
    if (!k.default_value.empty()) {
      line.resize(key_w + 2 + type_w + 2, ' ');
      line += "= " + k.default_value;
    }
    out += line + "\n";
    std::string detail = k.doc;
    if (!k.constraint.empty()) {
      if (!detail.empty()) detail += ' ';
      detail += '(';
      detail += k.constraint;
      detail += ')';
    }
    if (!detail.empty()) out += "    " + detail + "\n";
  }
  return out;
}

}  // namespace onsac::config
