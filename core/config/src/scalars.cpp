// Strict conversion of TOML scalars to member types: integers are accepted where a float is
// expected; nothing else is converted.
#include <onsac/config/binding.hpp>
#include <onsac/config/suggest.hpp>

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

namespace onsac::config::detail {

namespace {

bool looks_numeric(std::string_view s) {
  double d = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), d);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// A hint for the commonest mistakes of each expected type.
std::string type_hint(const toml::node& n, std::string_view expected) {
  const bool want_number =
      expected == "a float" || expected == "an integer" || expected == "an unsigned integer";
  if (const auto* s = n.as_string(); s != nullptr) {
    if (want_number && looks_numeric(s->get())) return "remove the quotes: " + s->get();
    if (expected == "a boolean" && (s->get() == "true" || s->get() == "false")) {
      return "remove the quotes: " + s->get();
    }
  }
  if (const auto* f = n.as_floating_point(); f != nullptr && expected != "a float") {
    const double v = f->get();
    if (want_number && std::isfinite(v) && v == std::trunc(v) && std::fabs(v) < 9.2e18) {
      return "write " + std::to_string(static_cast<std::int64_t>(v)) +
             " (an integer has no decimal point)";
    }
  }
  if (expected == "a boolean" && (n.is_integer() || n.is_floating_point())) {
    return "write true or false";
  }
  return {};
}

std::string number_text(long double v) {
  toml::table t;
  if (v == std::trunc(v) && std::fabs(v) < 9.2e18L) {
    t.insert("v", static_cast<std::int64_t>(v));
  } else {
    t.insert("v", static_cast<double>(v));
  }
  return format_value(*t.get("v"));
}

void out_of_range(const toml::node& n, const std::string& path, long double v,
                  const std::string& constraint, Diagnostics& d) {
  d.error(location_of(n.source()), path,
          "value " + number_text(v) + " is out of range: must be " + constraint);
}

bool check_bounds(const toml::node& n, long double v, const std::string& path,
                  const ScalarChecks& c, Diagnostics& d) {
  for (const Bound& b : c.bounds) {
    if (!b.contains(v)) {
      out_of_range(n, path, v, b.describe(), d);
      return false;
    }
  }
  return true;
}

// An integer node that must fit [lo, hi].
bool read_integer(const toml::node& n, std::int64_t lo, std::int64_t hi, const char* range_name,
                  std::int64_t& out, const std::string& path, const ScalarChecks& c, Diagnostics& d,
                  const std::string& expected) {
  const auto* i = n.as_integer();
  if (i == nullptr) {
    type_error(n, path, expected, d);
    return false;
  }
  const std::int64_t v = i->get();
  if (v < lo || v > hi) {
    out_of_range(n, path, static_cast<long double>(v), range_name, d);
    return false;
  }
  if (!check_bounds(n, static_cast<long double>(v), path, c, d)) return false;
  out = v;
  return true;
}

}  // namespace

const char* kind_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string plural(std::string type) {
  if (type.starts_with("array")) return "arrays" + type.substr(5);
  if (type.starts_with("table")) return "tables" + type.substr(5);
  return type + "s";
}

std::string with_article(std::string type) {
  const char c = type.empty() ? 'x' : type.front();
  const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
  return (vowel ? "an " : "a ") + type;
}

void type_error(const toml::node& n, const std::string& path, const std::string& expected,
                Diagnostics& d) {
  d.error(location_of(n.source()), path, "expected " + expected + ", got " + kind_name(n),
          type_hint(n, expected));
}

void array_size_error(const toml::array& a, const std::string& path, const std::string& expected,
                      Diagnostics& d) {
  d.error(location_of(a.source()), path,
          "expected " + expected + ", got an array of " + std::to_string(a.size()) +
              (a.size() == 1 ? " element" : " elements"));
}

bool read_scalar(const toml::node& n, bool& out, const std::string& path, const ScalarChecks&,
                 Diagnostics& d) {
  const auto* b = n.as_boolean();
  if (b == nullptr) {
    type_error(n, path, "a boolean", d);
    return false;
  }
  out = b->get();
  return true;
}

bool read_scalar(const toml::node& n, int& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d) {
  std::int64_t v = 0;
  if (!read_integer(n, std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                    "a 32-bit integer [-2147483648, 2147483647]", v, path, c, d, "an integer")) {
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool read_scalar(const toml::node& n, std::int64_t& out, const std::string& path,
                 const ScalarChecks& c, Diagnostics& d) {
  return read_integer(n, std::numeric_limits<std::int64_t>::min(),
                      std::numeric_limits<std::int64_t>::max(), "a 64-bit integer", out, path, c, d,
                      "an integer");
}

bool read_scalar(const toml::node& n, std::uint64_t& out, const std::string& path,
                 const ScalarChecks& c, Diagnostics& d) {
  std::int64_t v = 0;
  if (!read_integer(n, 0, std::numeric_limits<std::int64_t>::max(), ">= 0 (an unsigned integer)", v,
                    path, c, d, "an unsigned integer")) {
    return false;
  }
  out = static_cast<std::uint64_t>(v);
  return true;
}

bool read_scalar(const toml::node& n, double& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d) {
  double v = 0.0;
  if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    type_error(n, path, "a float", d);
    return false;
  }
  if (!check_bounds(n, v, path, c, d)) return false;
  out = v;
  return true;
}

bool read_scalar(const toml::node& n, float& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d) {
  double v = 0.0;
  if (!read_scalar(n, v, path, c, d)) return false;
  // Finite doubles below (2 - 2^-24) * 2^127 round to a finite float (at most FLT_MAX, whose
  // shortest form 3.4028235e+38 is itself slightly above FLT_MAX as a double).
  constexpr double kFloatLimit = 0x1.ffffffp127;
  if (std::isfinite(v) && std::fabs(v) >= kFloatLimit) {
    out_of_range(n, path, v, "a 32-bit float (magnitude <= 3.4028235e+38)", d);
    return false;
  }
  out = static_cast<float>(v);
  return true;
}

bool read_scalar(const toml::node& n, std::string& out, const std::string& path,
                 const ScalarChecks& c, Diagnostics& d) {
  const auto* s = n.as_string();
  if (s == nullptr) {
    type_error(n, path, "a string", d);
    return false;
  }
  for (const OneOf* choices : c.choices) {
    if (!choices->contains(s->get())) {
      std::string message = format_value(*s) + " is not " + choices->describe();
      if (auto near = suggest(s->get(), choices->choices)) {
        message += "; did you mean " + format_value(toml::value<std::string>(*near)) + "?";
      }
      d.error(location_of(n.source()), path, std::move(message));
      return false;
    }
  }
  out = s->get();
  return true;
}

}  // namespace onsac::config::detail
