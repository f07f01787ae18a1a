// Binding TOML tables to plain structs. A struct opts in with one member template; that single
// declaration drives strict reading, writing the resolved config, and the documentation:
//
//   struct HopperParams {
//     double forward_reward_weight = 1.0;
//     int frame_skip = 4;
//     template <class V> void visit(V& v) {
//       v("forward_reward_weight", forward_reward_weight, "weight of the forward reward");
//       v("frame_skip", frame_skip, "physics substeps per env step", onsac::config::at_least(1));
//     }
//     // optional: cross-field checks, run after every field was read without error
//     void validate(onsac::config::Validator& v) const;
//   };
//
//   auto p = onsac::config::read<HopperParams>(doc);           // throws ConfigError (all errors)
//   std::string text = onsac::config::to_toml(p);               // every field, defaults included
//   auto keys = onsac::config::describe<HopperParams>();        // key, type, default, doc, check
//
// Member types: bool, int, int64_t, uint64_t, double, float, std::string, std::array<T, N>,
// std::vector<T>, std::optional<T> (absent key: the member keeps its initial value; nullopt is not
// written), Located<T> (the value and where it was written), a struct with visit() (a sub-table;
// an absent sub-table reads as an empty one), std::map<std::string, T> (a table whose keys are
// chosen by the user; entries merge onto the initial map) and RawTable (a sub-table kept as
// written, bound later with bind<T>()). `v.rest(raw)` in a visit() keeps every key the struct did
// not declare in `raw` instead of rejecting it (see PluginSection).
//
// Strictness: unknown keys are errors with a near-miss suggestion; an integer is accepted where a
// float is expected and nothing else is converted (no float -> int, int -> bool, string -> number);
// an integer that does not fit the member is out of range.
#pragma once

#include <onsac/config/checks.hpp>
#include <onsac/config/diagnostics.hpp>
#include <onsac/config/document.hpp>

#include <array>
#include <concepts>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace onsac::config {

// A value together with where it was written, for checks made after reading (e.g. "unknown task",
// "unknown plugin"): raise a Diagnostic{x.where, x.key, ...}. Compares by value only.
template <class T>
struct Located {
  T value{};
  SourceLocation where;  // of the value; of the enclosing table when the key is absent
  std::string key;       // full key path

  const T& operator*() const noexcept { return value; }
  const T* operator->() const noexcept { return &value; }
  bool operator==(const Located& other) const { return value == other.value; }
};

// Handed to a struct's `void validate(Validator&) const` for cross-field checks.
class Validator {
 public:
  Validator(const toml::table* table, const std::string& path, const SourceLocation& where,
            Diagnostics& diagnostics)
      : table_(table), path_(path), where_(where), diagnostics_(diagnostics) {}

  // An error located at the value of `key` (a key of this table), or at the table if it is absent.
  void error_at(std::string_view key, std::string message, std::string hint = {});
  // An error about the table as a whole.
  void error(std::string message, std::string hint = {});
  // Key path of the table being validated.
  const std::string& path() const noexcept { return path_; }

 private:
  const toml::table* table_;
  const std::string& path_;
  const SourceLocation& where_;
  Diagnostics& diagnostics_;
};

// One line of the documentation of a config: `onsac config --describe`.
struct KeyDoc {
  std::string key;            // full key path; "<name>" stands for a user-chosen map key
  std::string type;           // "float", "array of 2 floats", "table", ...
  std::string default_value;  // as TOML, "(required)", "(unset)", or empty for tables
  std::string doc;
  std::string constraint;  // "[0, 1]", "one of \"a\", \"b\"", ...; may be empty
};

// An aligned, human-readable listing of `keys`.
std::string format_description(std::span<const KeyDoc> keys);

namespace detail {

struct VisitProbe {
  template <class M, class... C>
  void operator()(std::string_view, M&, std::string_view, const C&...) {}
  void rest(RawTable&, std::string_view = {}) {}
};

template <class T>
concept Visitable = requires(T& t, VisitProbe& p) {
  t.visit(p);
};
template <class T>
concept HasValidate = requires(const T& t, Validator& v) {
  t.validate(v);
};

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};
template <class T>
struct is_located : std::false_type {};
template <class T>
struct is_located<Located<T>> : std::true_type {};
template <class T>
struct is_std_array : std::false_type {};
template <class T, std::size_t N>
struct is_std_array<std::array<T, N>> : std::true_type {};
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_string_map : std::false_type {};
template <class T, class C, class A>
struct is_string_map<std::map<std::string, T, C, A>> : std::true_type {};

template <class M>
struct scalar_of {
  using type = M;
};
template <class T>
struct scalar_of<std::optional<T>> : scalar_of<T> {};
template <class T>
struct scalar_of<Located<T>> : scalar_of<T> {};
template <class T, std::size_t N>
struct scalar_of<std::array<T, N>> : scalar_of<T> {};
template <class T, class A>
struct scalar_of<std::vector<T, A>> : scalar_of<T> {};
template <class T, class C, class A>
struct scalar_of<std::map<std::string, T, C, A>> : scalar_of<T> {};
template <class M>
using scalar_of_t = typename scalar_of<M>::type;

template <class T>
concept Scalar = std::same_as<T, bool> || std::same_as<T, int> || std::same_as<T, std::int64_t> ||
    std::same_as<T, std::uint64_t> || std::same_as<T, double> || std::same_as<T, float> ||
    std::same_as<T, std::string>;
template <class T>
concept Numeric = Scalar<T> && std::is_arithmetic_v<T> && !std::same_as<T, bool>;
template <class>
inline constexpr bool dependent_false = false;

std::string plural(std::string type);
std::string with_article(std::string type);

template <class M>
std::string type_name() {
  if constexpr (std::same_as<M, bool>) {
    return "boolean";
  } else if constexpr (std::same_as<M, std::uint64_t>) {
    return "unsigned integer";
  } else if constexpr (std::integral<M>) {
    return "integer";
  } else if constexpr (std::floating_point<M>) {
    return "float";
  } else if constexpr (std::same_as<M, std::string>) {
    return "string";
  } else if constexpr (is_optional<M>::value) {
    return type_name<typename M::value_type>();
  } else if constexpr (is_located<M>::value) {
    return type_name<decltype(M::value)>();
  } else if constexpr (is_std_array<M>::value) {
    return "array of " + std::to_string(std::tuple_size_v<M>) + " " +
           plural(type_name<typename M::value_type>());
  } else if constexpr (is_vector<M>::value) {
    return "array of " + plural(type_name<typename M::value_type>());
  } else if constexpr (is_string_map<M>::value) {
    return "table of " + plural(type_name<typename M::mapped_type>());
  } else {
    return "table";
  }
}

// What the host reads with; keeps the parsed tree alive for RawTable captures.
struct ReadCtx {
  Diagnostics* diagnostics;
  std::shared_ptr<const toml::table> owner;
};

struct ScalarChecks {
  std::span<const Bound> bounds;
  std::span<const OneOf* const> choices;
};

// Strict scalar conversions; each reports its own errors and returns whether the value was taken.
bool read_scalar(const toml::node& n, bool& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d);
bool read_scalar(const toml::node& n, int& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d);
bool read_scalar(const toml::node& n, std::int64_t& out, const std::string& path,
                 const ScalarChecks& c, Diagnostics& d);
bool read_scalar(const toml::node& n, std::uint64_t& out, const std::string& path,
                 const ScalarChecks& c, Diagnostics& d);
bool read_scalar(const toml::node& n, double& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d);
bool read_scalar(const toml::node& n, float& out, const std::string& path, const ScalarChecks& c,
                 Diagnostics& d);
bool read_scalar(const toml::node& n, std::string& out, const std::string& path,
                 const ScalarChecks& c, Diagnostics& d);

// "a string", "an integer", "a table", ... for messages.
const char* kind_name(const toml::node& n);
void type_error(const toml::node& n, const std::string& path, const std::string& expected,
                Diagnostics& d);
void array_size_error(const toml::array& a, const std::string& path, const std::string& expected,
                      Diagnostics& d);

struct RawAccess {
  static RawTable capture(std::shared_ptr<const toml::table> owner, const toml::table* table,
                          std::string path, SourceLocation where, std::vector<std::string> hidden);
  static const toml::table* table(const RawTable& r) { return r.table_.get(); }
  static const std::shared_ptr<const toml::table>& owner(const RawTable& r) { return r.table_; }
  static const std::vector<std::string>& hidden(const RawTable& r) { return r.hidden_; }
};

template <class M>
bool read_value(const toml::node& n, M& out, const std::string& path, const ScalarChecks& checks,
                ReadCtx& ctx);
template <class T>
bool read_struct(const toml::table* table, T& out, const std::string& path,
                 const SourceLocation& where, ReadCtx& ctx, std::span<const std::string> hidden);
template <class M, class Sink>
void emit(const M& value, Sink&& sink);

inline void collect(std::vector<Bound>& b, std::vector<const OneOf*>&, const Bound& x) {
  b.push_back(x);
}
inline void collect(std::vector<Bound>&, std::vector<const OneOf*>& o, const OneOf& x) {
  o.push_back(&x);
}
template <class C>
void collect(std::vector<Bound>&, std::vector<const OneOf*>&, const C&) {}

template <class M, class C>
void apply_predicate(const C& check, const M& member, const toml::node& n, const std::string& path,
                     Diagnostics& d) {
  if constexpr (is_predicate<C>::value) {
    static_assert(std::is_invocable_r_v<bool, const decltype(check.test)&, const M&>,
                  "a satisfies() predicate must accept the member's type");
    if (!check.test(member)) d.error(location_of(n.source()), path, check.message);
  }
}

}  // namespace detail

// The visitor that reads a table into a struct (see read() / bind()).
class Reader {
 public:
  Reader(const toml::table* table, std::string path, SourceLocation where, detail::ReadCtx& ctx,
         std::span<const std::string> hidden);

  template <class M, Check... C>
  void operator()(std::string_view key, M& member, std::string_view /*doc*/, const C&... checks) {
    using S = detail::scalar_of_t<M>;
    static_assert(!(std::same_as<C, Bound> || ...) || detail::Numeric<S>,
                  "range checks apply to numeric members");
    static_assert(!(std::same_as<C, OneOf> || ...) || std::same_as<S, std::string>,
                  "one_of() applies to string members");
    declare(key);
    const std::string path = join_key(path_, key);
    const toml::node* n = find(key);
    if (n == nullptr) {
      if constexpr ((std::same_as<C, Required> || ...)) {
        missing(key, path);
      } else {
        absent(member, path);
      }
      return;
    }
    std::vector<Bound> bounds;
    std::vector<const OneOf*> choices;
    (detail::collect(bounds, choices, checks), ...);
    if (detail::read_value(*n, member, path, detail::ScalarChecks{bounds, choices}, ctx_)) {
      (detail::apply_predicate(checks, std::as_const(member), *n, path, *ctx_.diagnostics), ...);
    }
  }

  // Keep every key this struct does not declare in `out` (with positions) instead of rejecting it.
  void rest(RawTable& out, std::string_view doc = {});

  // Reports unknown keys (or fills the rest() table). Called once, after visit().
  void finish();

 private:
  void declare(std::string_view key);
  const toml::node* find(std::string_view key) const;
  void missing(std::string_view key, const std::string& path);

  template <class M>
  void absent(M& member, const std::string& path) {
    if constexpr (detail::Visitable<M>) {
      detail::read_struct(nullptr, member, path, where_, ctx_, {});
    } else if constexpr (std::same_as<M, RawTable>) {
      member = detail::RawAccess::capture(nullptr, nullptr, path, where_, {});
    } else if constexpr (detail::is_located<M>::value) {
      member.where = where_;
      member.key = path;
    }
  }

  const toml::table* table_;
  std::string path_;
  SourceLocation where_;
  detail::ReadCtx& ctx_;
  std::span<const std::string> hidden_;
  std::vector<std::string> declared_;
  RawTable* rest_ = nullptr;
};

// The visitor that writes a struct into a table (see to_table() / to_toml()).
class Writer {
 public:
  explicit Writer(toml::table& out) : out_(out) {}

  template <class M, Check... C>
  void operator()(std::string_view key, const M& member, std::string_view /*doc*/, const C&...) {
    detail::emit(member, [&](auto&& node) {
      out_.insert_or_assign(std::string(key), std::forward<decltype(node)>(node));
    });
  }
  void rest(const RawTable& raw, std::string_view doc = {});

 private:
  toml::table& out_;
};

// The visitor that lists every key (see describe()).
class Describer {
 public:
  Describer(std::vector<KeyDoc>& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}

  template <class M, Check... C>
  void operator()(std::string_view key, const M& member, std::string_view doc, const C&... checks);
  void rest(const RawTable& raw, std::string_view doc = {});

 private:
  std::vector<KeyDoc>& out_;
  std::string prefix_;
};

namespace detail {

template <class M>
bool read_value(const toml::node& n, M& out, const std::string& path, const ScalarChecks& checks,
                ReadCtx& ctx) {
  Diagnostics& d = *ctx.diagnostics;
  if constexpr (Scalar<M>) {
    return read_scalar(n, out, path, checks, d);
  } else if constexpr (is_optional<M>::value) {
    typename M::value_type v = out ? *out : typename M::value_type{};
    if (!read_value(n, v, path, checks, ctx)) return false;
    out = std::move(v);
    return true;
  } else if constexpr (is_located<M>::value) {
    out.where = location_of(n.source());
    out.key = path;
    return read_value(n, out.value, path, checks, ctx);
  } else if constexpr (is_std_array<M>::value || is_vector<M>::value) {
    const toml::array* a = n.as_array();
    if (a == nullptr) {
      type_error(n, path, with_article(type_name<M>()), d);
      return false;
    }
    if constexpr (is_std_array<M>::value) {
      if (a->size() != out.size()) {
        array_size_error(*a, path, with_article(type_name<M>()), d);
        return false;
      }
    } else {
      out.assign(a->size(), typename M::value_type{});
    }
    bool ok = true;
    for (std::size_t i = 0; i < a->size(); ++i) {
      ok &= read_value(*a->get(i), out[i], path + "[" + std::to_string(i) + "]", checks, ctx);
    }
    return ok;
  } else if constexpr (is_string_map<M>::value) {
    const toml::table* t = n.as_table();
    if (t == nullptr) {
      type_error(n, path, "a table", d);
      return false;
    }
    bool ok = true;
    for (auto&& [k, v] : *t) {
      auto& slot = out[std::string(k.str())];
      ok &= read_value(v, slot, join_key(path, k.str()), checks, ctx);
    }
    return ok;
  } else if constexpr (std::same_as<M, RawTable>) {
    const toml::table* t = n.as_table();
    if (t == nullptr) {
      type_error(n, path, "a table", d);
      return false;
    }
    out = RawAccess::capture(ctx.owner, t, path, location_of(t->source()), {});
    return true;
  } else if constexpr (Visitable<M>) {
    const toml::table* t = n.as_table();
    if (t == nullptr) {
      type_error(n, path, "a table", d);
      return false;
    }
    return read_struct(t, out, path, location_of(t->source()), ctx, {});
  } else {
    static_assert(dependent_false<M>, "unsupported config member type");
  }
}

template <class T>
bool read_struct(const toml::table* table, T& out, const std::string& path,
                 const SourceLocation& where, ReadCtx& ctx, std::span<const std::string> hidden) {
  static_assert(Visitable<T>, "a config struct needs `template <class V> void visit(V&)`");
  const std::size_t before = ctx.diagnostics->size();
  Reader reader(table, path, where, ctx, hidden);
  out.visit(reader);
  reader.finish();
  if constexpr (HasValidate<T>) {
    if (ctx.diagnostics->size() == before) {
      Validator v(table, path, where, *ctx.diagnostics);
      std::as_const(out).validate(v);
    }
  }
  return ctx.diagnostics->size() == before;
}

// TOML integers are signed 64-bit; larger unsigned values cannot be written (std::out_of_range).
std::int64_t to_toml_integer(std::uint64_t v);
// The double with the shortest decimal form that still reads back to `v` (0.1f -> 0.1).
double float_to_double(float v);

template <class M, class Sink>
void emit(const M& value, Sink&& sink) {
  if constexpr (std::same_as<M, bool> || std::same_as<M, double> || std::same_as<M, std::string>) {
    sink(value);
  } else if constexpr (std::same_as<M, std::uint64_t>) {
    sink(to_toml_integer(value));
  } else if constexpr (std::same_as<M, int> || std::same_as<M, std::int64_t>) {
    sink(static_cast<std::int64_t>(value));
  } else if constexpr (std::same_as<M, float>) {
    sink(float_to_double(value));
  } else if constexpr (is_optional<M>::value) {
    if (value) emit(*value, sink);
  } else if constexpr (is_located<M>::value) {
    emit(value.value, sink);
  } else if constexpr (is_std_array<M>::value || is_vector<M>::value) {
    toml::array a;
    for (const auto& e : value) {
      emit(e, [&](auto&& node) { a.push_back(std::forward<decltype(node)>(node)); });
    }
    sink(std::move(a));
  } else if constexpr (is_string_map<M>::value) {
    toml::table t;
    for (const auto& [k, e] : value) {
      emit(e, [&](auto&& node) { t.insert_or_assign(k, std::forward<decltype(node)>(node)); });
    }
    sink(std::move(t));
  } else if constexpr (std::same_as<M, RawTable>) {
    sink(value.copy());
  } else if constexpr (Visitable<M>) {
    toml::table t;
    M copy = value;
    Writer w(t);
    copy.visit(w);
    sink(std::move(t));
  } else {
    static_assert(dependent_false<M>, "unsupported config member type");
  }
}

template <class M>
std::string default_text(const M& member) {
  if constexpr (is_optional<M>::value) {
    if (!member) return "(unset)";
  }
  if constexpr (Visitable<M> || is_string_map<M>::value || std::same_as<M, RawTable>) {
    return {};
  } else {
    toml::table tmp;
    emit(member,
         [&](auto&& node) { tmp.insert_or_assign("v", std::forward<decltype(node)>(node)); });
    const toml::node* n = tmp.get("v");
    return n ? format_value(*n) : std::string();
  }
}

inline void add_constraint(std::string& out, const Required&) { (void)out; }
template <class C>
void add_constraint(std::string& out, const C& check) {
  std::string s = check.describe();
  if (s.empty()) return;
  if (!out.empty()) out += "; ";
  out += s;
}

template <class M>
void describe_members(const M& member, const std::string& path, std::vector<KeyDoc>& out) {
  if constexpr (Visitable<M>) {
    M copy = member;
    Describer sub(out, path);
    copy.visit(sub);
  } else if constexpr (is_optional<M>::value) {
    if constexpr (Visitable<typename M::value_type>) {
      describe_members(member ? *member : typename M::value_type{}, path, out);
    }
  } else if constexpr (is_string_map<M>::value) {
    using T = typename M::mapped_type;
    if constexpr (Visitable<T>) describe_members(T{}, path + ".<name>", out);
  }
}

}  // namespace detail

template <class M, Check... C>
void Describer::operator()(std::string_view key, const M& member, std::string_view doc,
                           const C&... checks) {
  std::string path = join_key(prefix_, key);
  KeyDoc d;
  d.key = path;
  d.type = detail::type_name<M>();
  if constexpr ((std::same_as<C, Required> || ...)) {
    d.default_value = "(required)";
  } else {
    d.default_value = detail::default_text(member);
  }
  d.doc = std::string(doc);
  (detail::add_constraint(d.constraint, checks), ...);
  out_.push_back(std::move(d));
  detail::describe_members(member, path, out_);
}

// Reads `table` into `out` (members absent from the table keep their values). Every problem of
// the table is collected; then a ConfigError with all of them is thrown.
template <class T>
void bind(const RawTable& table, T& out) {
  Diagnostics diagnostics;
  detail::ReadCtx ctx{&diagnostics, detail::RawAccess::owner(table)};
  detail::read_struct(detail::RawAccess::table(table), out, table.path(), table.location(), ctx,
                      detail::RawAccess::hidden(table));
  diagnostics.throw_if_any();
}
template <class T>
T bind(const RawTable& table) {
  T out{};
  bind(table, out);
  return out;
}

template <class T>
void read(const Document& doc, T& out) {
  bind(doc.table(), out);
}
template <class T>
T read(const Document& doc) {
  return bind<T>(doc.table());
}

// The struct as a TOML table: every member, defaults included (a nullopt optional is left out).
template <class T>
toml::table to_table(const T& value) {
  toml::table out;
  T copy = value;  // visit() is a non-const member template
  Writer w(out);
  copy.visit(w);
  return out;
}
// ... and as TOML text that reads back to an equal struct (see format_toml()).
template <class T>
std::string to_toml(const T& value) {
  return format_toml(to_table(value));
}

// Every key of T with its type, default (taken from `defaults`), doc and constraints.
template <class T>
std::vector<KeyDoc> describe(const T& defaults = T{}) {
  std::vector<KeyDoc> out;
  detail::describe_members(defaults, std::string(), out);
  return out;
}

}  // namespace onsac::config
