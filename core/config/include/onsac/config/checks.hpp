// Constraints attached to a key in a struct's visit():
//
//   v("frame_skip", frame_skip, "physics substeps per env step", at_least(1));
//   v("gamma", gamma, "discount", range(0.0, 1.0, Interval::right_open));
//   v("solver", solver, "constraint solver", one_of({"newton", "cg", "pgs"}));
//   v("plugin", plugin, "optimizer plugin", required());
//   v("range", z_range, "healthy height", satisfies([](const std::array<double, 2>& r) {
//       return r[0] < r[1]; }, "the lower bound must be below the upper bound"));
//
// Bounds and choices constrain every scalar of the member: the value itself, each element of an
// array, the value of an engaged optional. A predicate receives the whole member, after it has been
// read without error. required() makes a missing key an error (the default is to keep the member's
// initial value).
#pragma once

#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace onsac::config {

// A numeric interval; an infinite end is no bound.
struct Bound {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // value > lo instead of value >= lo
  bool hi_open = false;  // value < hi instead of value <= hi

  // NaN is outside every bound. long double holds every int64 exactly.
  bool contains(long double v) const;
  // "[0, 1]", "(0, 1]", ">= 1", "> 0", "< 1"; empty when unbounded.
  std::string describe() const;
};

enum class Interval { closed, open, left_open, right_open };

Bound range(double lo, double hi, Interval kind = Interval::closed);
Bound at_least(double lo);
Bound at_most(double hi);
Bound greater_than(double lo);
Bound less_than(double hi);
Bound positive();            // > 0
Bound non_negative();        // >= 0
Bound unit_interval();       // [0, 1]
Bound open_unit_interval();  // (0, 1)

// The value of a string must be one of a fixed list.
struct OneOf {
  std::vector<std::string> choices;
  bool contains(std::string_view s) const;
  std::string describe() const;  // one of "a", "b"
};

OneOf one_of(std::initializer_list<std::string_view> choices);
OneOf one_of(std::vector<std::string> choices);

struct Required {
  std::string describe() const { return "required"; }
};
constexpr Required required() { return {}; }

// A custom test of the whole member; `message` is both the error and the documentation.
template <class F>
struct Predicate {
  F test;
  std::string message;
  std::string describe() const { return message; }
};

template <class F>
Predicate<F> satisfies(F test, std::string message) {
  return Predicate<F>{std::move(test), std::move(message)};
}

namespace detail {
template <class C>
struct is_predicate : std::false_type {};
template <class F>
struct is_predicate<Predicate<F>> : std::true_type {};
}  // namespace detail

template <class C>
concept Check = std::same_as<C, Bound> || std::same_as<C, OneOf> || std::same_as<C, Required> ||
    detail::is_predicate<C>::value;

}  // namespace onsac::config
