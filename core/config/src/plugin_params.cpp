#include <onsac/config/plugin_params.hpp>
#include <onsac/config/suggest.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace onsac::config {

namespace {

std::vector<std::string> split_choices(const char* choices) {
  std::vector<std::string> out;
  if (choices == nullptr) return out;
  std::string_view s(choices);
  while (true) {
    const auto bar = s.find('|');
    out.emplace_back(s.substr(0, bar));
    if (bar == std::string_view::npos) break;
    s.remove_prefix(bar + 1);
  }
  return out;
}

const char* type_word(uint32_t type) {
  switch (type) {
    case ONSAC_PARAM_FLOAT:
      return "float";
    case ONSAC_PARAM_INT:
      return "integer";
    case ONSAC_PARAM_BOOL:
      return "boolean";
    case ONSAC_PARAM_STRING:
      return "string";
    default:
      return nullptr;
  }
}

void check_specs(const onsac_param_spec* specs, std::size_t n, std::string_view plugin) {
  if (n > 0 && specs == nullptr) {
    throw std::invalid_argument("plugin '" + std::string(plugin) + "': null parameter list");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (specs[i].name == nullptr || *specs[i].name == '\0') {
      throw std::invalid_argument("plugin '" + std::string(plugin) + "': parameter " +
                                  std::to_string(i) + " has no name");
    }
    if (specs[i].type == ONSAC_PARAM_INT) {
      const double d = specs[i].default_number;
      if (!(d >= -0x1p63 && d < 0x1p63) || d != std::trunc(d)) {
        throw std::invalid_argument("plugin '" + std::string(plugin) + "': parameter '" +
                                    specs[i].name + "' has a default that is not an int64");
      }
    }
    if (type_word(specs[i].type) == nullptr) {
      throw std::invalid_argument("plugin '" + std::string(plugin) + "': parameter '" +
                                  specs[i].name + "' has the unknown type " +
                                  std::to_string(specs[i].type));
    }
  }
}

}  // namespace

Bound bound_of(const onsac_param_spec& spec) {
  return Bound{spec.min_value, spec.max_value, (spec.flags & ONSAC_PARAM_MIN_EXCLUSIVE) != 0,
               (spec.flags & ONSAC_PARAM_MAX_EXCLUSIVE) != 0};
}

// ---- ResolvedParams ----

ResolvedParams::ResolvedParams(const ResolvedParams& other)
    : path_(other.path_), names_(other.names_), strings_(other.strings_), values_(other.values_) {
  relink();
}

ResolvedParams& ResolvedParams::operator=(const ResolvedParams& other) {
  if (this != &other) {
    path_ = other.path_;
    names_ = other.names_;
    strings_ = other.strings_;
    values_ = other.values_;
    relink();
  }
  return *this;
}

ResolvedParams::ResolvedParams(ResolvedParams&& other) noexcept
    : path_(std::move(other.path_)),
      names_(std::move(other.names_)),
      strings_(std::move(other.strings_)),
      values_(std::move(other.values_)) {
  relink();
}

ResolvedParams& ResolvedParams::operator=(ResolvedParams&& other) noexcept {
  path_ = std::move(other.path_);
  names_ = std::move(other.names_);
  strings_ = std::move(other.strings_);
  values_ = std::move(other.values_);
  relink();
  return *this;
}

void ResolvedParams::relink() {
  for (std::size_t i = 0; i < values_.size(); ++i) {
    values_[i].name = names_[i].c_str();
    values_[i].string = values_[i].type == ONSAC_PARAM_STRING ? strings_[i].c_str() : nullptr;
  }
}

const onsac_param_value* ResolvedParams::find(std::string_view name) const {
  for (const onsac_param_value& v : values_) {
    if (name == v.name) return &v;
  }
  return nullptr;
}

RawTable ResolvedParams::table() const {
  toml::table t;
  for (const onsac_param_value& v : values_) {
    switch (v.type) {
      case ONSAC_PARAM_FLOAT:
        t.insert_or_assign(v.name, v.number);
        break;
      case ONSAC_PARAM_INT:
        t.insert_or_assign(v.name, v.integer);
        break;
      case ONSAC_PARAM_BOOL:
        t.insert_or_assign(v.name, v.number != 0.0);
        break;
      case ONSAC_PARAM_STRING:
        t.insert_or_assign(v.name, std::string(v.string));
        break;
      default:
        break;
    }
  }
  return RawTable(std::move(t), path_);
}

// ---- resolve_params ----

ResolvedParams resolve_params(const RawTable& params, const onsac_param_spec* specs, std::size_t n,
                              std::string_view plugin_name) {
  check_specs(specs, n, plugin_name);
  Diagnostics diagnostics;
  const std::string plugin = "plugin '" + std::string(plugin_name) + "'";

  std::vector<std::string> names;
  for (std::size_t i = 0; i < n; ++i) names.emplace_back(specs[i].name);
  for (const std::string& key : params.keys()) {
    if (std::find(names.begin(), names.end(), key) != names.end()) continue;
    std::string message = "unknown parameter '" + key + "' of " + plugin;
    std::string hint;
    if (auto near = suggest(key, names)) {
      message += "; did you mean '" + *near + "'?";
    } else if (names.empty()) {
      hint = plugin + " takes no parameters";
    } else {
      std::string all;
      for (const std::string& name : names) all += (all.empty() ? "" : ", ") + name;
      hint = "the parameters of " + plugin + " are: " + all;
    }
    diagnostics.error(params.key_location(key), join_key(params.path(), key), std::move(message),
                      std::move(hint));
  }

  ResolvedParams out;
  out.path_ = params.path();
  for (std::size_t i = 0; i < n; ++i) {
    const onsac_param_spec& spec = specs[i];
    onsac_param_value value{nullptr, spec.type, 0.0, 0, nullptr};
    std::string text;
    const std::string path = join_key(params.path(), spec.name);
    const toml::node* node = params.contains(spec.name) ? params.get(spec.name) : nullptr;
    const Bound bound = bound_of(spec);
    const std::vector<std::string> choices = split_choices(spec.choices);
    const OneOf one_of_choices{choices};
    const OneOf* choice_ptr = &one_of_choices;
    const detail::ScalarChecks checks{spec.type == ONSAC_PARAM_FLOAT || spec.type == ONSAC_PARAM_INT
                                          ? std::span<const Bound>(&bound, 1)
                                          : std::span<const Bound>(),
                                      choices.empty()
                                          ? std::span<const OneOf* const>()
                                          : std::span<const OneOf* const>(&choice_ptr, 1)};
    switch (spec.type) {
      case ONSAC_PARAM_FLOAT: {
        value.number = spec.default_number;
        if (node && node->is_floating_point() && std::isnan(node->as_floating_point()->get())) {
          diagnostics.error(location_of(node->source()), path, "nan is not a valid value");
        } else if (node) {
          detail::read_scalar(*node, value.number, path, checks, diagnostics);
        }
        break;
      }
      case ONSAC_PARAM_INT: {
        value.integer = static_cast<std::int64_t>(spec.default_number);
        if (node) detail::read_scalar(*node, value.integer, path, checks, diagnostics);
        break;
      }
      case ONSAC_PARAM_BOOL: {
        bool b = spec.default_number != 0.0;
        if (node) detail::read_scalar(*node, b, path, checks, diagnostics);
        value.number = b ? 1.0 : 0.0;
        break;
      }
      case ONSAC_PARAM_STRING: {
        text = spec.default_string ? spec.default_string : "";
        if (node) detail::read_scalar(*node, text, path, checks, diagnostics);
        break;
      }
      default:
        break;
    }
    out.names_.emplace_back(spec.name);
    out.strings_.push_back(std::move(text));
    out.values_.push_back(value);
  }
  diagnostics.throw_if_any();
  out.relink();
  return out;
}

std::vector<KeyDoc> describe_params(const onsac_param_spec* specs, std::size_t n,
                                    std::string_view prefix) {
  check_specs(specs, n, prefix);
  std::vector<KeyDoc> out;
  for (std::size_t i = 0; i < n; ++i) {
    const onsac_param_spec& spec = specs[i];
    KeyDoc d;
    d.key = join_key(prefix, spec.name);
    d.type = type_word(spec.type);
    d.doc = spec.doc ? spec.doc : "";
    toml::table tmp;
    switch (spec.type) {
      case ONSAC_PARAM_FLOAT:
        tmp.insert("v", spec.default_number);
        break;
      case ONSAC_PARAM_INT:
        tmp.insert("v", static_cast<std::int64_t>(spec.default_number));
        break;
      case ONSAC_PARAM_BOOL:
        tmp.insert("v", spec.default_number != 0.0);
        break;
      default:
        tmp.insert("v", std::string(spec.default_string ? spec.default_string : ""));
        break;
    }
    d.default_value = format_value(*tmp.get("v"));
    if (spec.type == ONSAC_PARAM_FLOAT || spec.type == ONSAC_PARAM_INT) {
      d.constraint = bound_of(spec).describe();
    } else if (spec.type == ONSAC_PARAM_STRING && spec.choices != nullptr) {
      d.constraint = OneOf{split_choices(spec.choices)}.describe();
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace onsac::config
