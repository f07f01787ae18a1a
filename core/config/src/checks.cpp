#include <onsac/config/checks.hpp>

#include <onsac/config/document.hpp>

#include <cmath>

namespace onsac::config {

namespace {

std::string number(double v) {
  toml::table t;
  t.insert("v", v);
  std::string s = format_value(*t.get("v"));
  // Bounds read better without a trailing ".0": "[0, 1]" rather than "[0.0, 1.0]".
  if (s.size() > 2 && s.ends_with(".0")) s.resize(s.size() - 2);
  return s;
}

}  // namespace

bool Bound::contains(long double v) const {
  if (std::isnan(v)) return false;
  const bool lo_ok = lo_open ? v > static_cast<long double>(lo) : v >= static_cast<long double>(lo);
  const bool hi_ok = hi_open ? v < static_cast<long double>(hi) : v <= static_cast<long double>(hi);
  return lo_ok && hi_ok;
}

std::string Bound::describe() const {
  const bool has_lo = lo != -std::numeric_limits<double>::infinity();
  const bool has_hi = hi != std::numeric_limits<double>::infinity();
  if (has_lo && has_hi) {
    return std::string(lo_open ? "(" : "[") + number(lo) + ", " + number(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + number(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + number(hi);
  return {};
}

Bound range(double lo, double hi, Interval kind) {
  return Bound{lo, hi, kind == Interval::open || kind == Interval::left_open,
               kind == Interval::open || kind == Interval::right_open};
}
Bound at_least(double lo) { return Bound{.lo = lo}; }
Bound at_most(double hi) { return Bound{.hi = hi}; }
Bound greater_than(double lo) { return Bound{.lo = lo, .lo_open = true}; }
Bound less_than(double hi) { return Bound{.hi = hi, .hi_open = true}; }
Bound positive() { return greater_than(0.0); }
Bound non_negative() { return at_least(0.0); }
Bound unit_interval() { return range(0.0, 1.0); }
Bound open_unit_interval() { return range(0.0, 1.0, Interval::open); }

bool OneOf::contains(std::string_view s) const {
  for (const std::string& c : choices) {
    if (c == s) return true;
  }
  return false;
}

std::string OneOf::describe() const {
  std::string out = "one of ";
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) out += ", ";
    out += format_value(toml::value<std::string>(choices[i]));
  }
  return out;
}

OneOf one_of(std::initializer_list<std::string_view> choices) {
  OneOf o;
  for (std::string_view c : choices) o.choices.emplace_back(c);
  return o;
}
OneOf one_of(std::vector<std::string> choices) { return OneOf{std::move(choices)}; }

}  // namespace onsac::config
