// Writing TOML. TOML++'s own printer keeps 17 significant digits (0.1 -> 0.10000000000000001);
// this one writes the shortest form that reads back to the same double.
#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace onsac::config {

namespace {

bool is_bare_key(std::string_view key) {
  if (key.empty()) return false;
  for (char c : key) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += ch;  // UTF-8 passes through
        }
    }
  }
  out += '"';
  return out;
}

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  const auto e = s.find('e');
  if (e == std::string::npos) {
    if (s.find('.') == std::string::npos) s += ".0";
    return s;
  }
  // to_chars writes "3e-04"; drop the exponent's leading zeros.
  std::size_t digits = e + 1;
  if (digits < s.size() && (s[digits] == '-' || s[digits] == '+')) ++digits;
  const auto nonzero = s.find_first_not_of('0', digits);
  if (nonzero != std::string::npos && nonzero > digits) s.erase(digits, nonzero - digits);
  return s;
}

template <class T>
std::string streamed(const T& v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void write_table(std::string& out, const toml::table& table, const std::string& path) {
  for (auto&& [k, v] : table) {
    if (v.is_table()) continue;
    out += format_key(k.str()) + " = " + format_value(v) + "\n";
  }
  for (auto&& [k, v] : table) {
    const toml::table* sub = v.as_table();
    if (sub == nullptr) continue;
    const std::string sub_path = join_key(path, k.str());
    bool has_values = sub->empty();
    for (auto&& [sk, sv] : *sub) has_values |= !sv.is_table();
    if (has_values) {
      if (!out.empty()) out += '\n';
      out += "[" + sub_path + "]\n";
    }
    write_table(out, *sub, sub_path);
  }
}

}  // namespace

std::string format_key(std::string_view key) {
  return is_bare_key(key) ? std::string(key) : quote(key);
}

std::string join_key(std::string_view path, std::string_view key) {
  if (path.empty()) return format_key(key);
  return std::string(path) + "." + format_key(key);
}

std::string format_value(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return quote(node.as_string()->get());
    case toml::node_type::integer:
      return std::to_string(node.as_integer()->get());
    case toml::node_type::floating_point:
      return format_double(node.as_floating_point()->get());
    case toml::node_type::boolean:
      return node.as_boolean()->get() ? "true" : "false";
    case toml::node_type::date:
      return streamed(node.as_date()->get());
    case toml::node_type::time:
      return streamed(node.as_time()->get());
    case toml::node_type::date_time:
      return streamed(node.as_date_time()->get());
    case toml::node_type::array: {
      std::string out = "[";
      const toml::array& a = *node.as_array();
      for (std::size_t i = 0; i < a.size(); ++i) {
        if (i > 0) out += ", ";
        out += format_value(*a.get(i));
      }
      return out + "]";
    }
    case toml::node_type::table: {
      const toml::table& t = *node.as_table();
      if (t.empty()) return "{}";
      std::string out = "{ ";
      bool first = true;
      for (auto&& [k, v] : t) {
        if (!first) out += ", ";
        first = false;
        out += format_key(k.str()) + " = " + format_value(v);
      }
      return out + " }";
    }
    case toml::node_type::none:
      break;
  }
  return {};
}

std::string format_toml(const toml::table& table) {
  std::string out;
  write_table(out, table, std::string());
  return out;
}

namespace detail {

std::int64_t to_toml_integer(std::uint64_t v) {
  if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    throw std::out_of_range("the value " + std::to_string(v) +
                            " does not fit a TOML integer (signed 64-bit)");
  }
  return static_cast<std::int64_t>(v);
}

double float_to_double(float v) {
  if (!std::isfinite(v)) return static_cast<double>(v);
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  double d = 0.0;
  const auto back = std::from_chars(buf, res.ptr, d);
  // Double rounding could in principle pick the neighbouring float; then keep the exact value.
  if (back.ec != std::errc() || static_cast<float>(d) != v) return static_cast<double>(v);
  return d;
}

}  // namespace detail

}  // namespace onsac::config
