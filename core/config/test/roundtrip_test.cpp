// The resolved config reads back to exactly the same values.
#include "fixtures.hpp"
#include "test_util.hpp"

#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace onsac::config::test {
namespace {

template <class T>
T round_trip(const T& value) {
  const std::string text = to_toml(value);
  auto doc = Document::parse(text, "resolved.toml");
  return read<T>(doc);
}

struct Numbers {
  std::vector<double> d;
  double nan = std::numeric_limits<double>::quiet_NaN();
  template <class V>
  void visit(V& v) {
    v("d", d, "doubles");
    v("nan", nan, "a NaN");
  }
};

TEST(RoundTrip, EveryKindOfMember) {
  Everything e;
  e.flag = true;
  e.count = 9;
  e.big = std::numeric_limits<std::int64_t>::min();
  e.seed = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  e.rate = 1.0 / 3.0;
  e.scale = 0.1f;
  e.name = "quote \" backslash \\ newline \n tab \t bell \x07 del \x7f unicode \xc3\xa9 'single'";
  e.dims = {7, 8, 9};
  e.weights = {0.0,
               5e-324,
               2.2250738585072014e-308,
               1.7976931348623157e308,
               std::numeric_limits<double>::infinity(),
               0.1,
               1e22,
               123456789.125,
               1e-7};
  e.sizes = {-1, 0, 2147483647};
  e.tags = {"", "a b", "x=y", "[not a table]"};
  e.clip = 1e-300;
  e.note = "";
  e.layer = Layer{1, "relu"};
  e.heads = {{"pi", Layer{2, "elu"}}, {"q 1", Layer{3, "tanh"}}, {"", Layer{4, "relu"}}};
  e.gamma = 0.0;
  e.tau = 1.0;
  e.temperature = std::numeric_limits<double>::infinity();
  e.window = {-std::numeric_limits<double>::infinity(), -0.0};
  const Everything back = round_trip(e);
  EXPECT_EQ(back, e);
  EXPECT_TRUE(std::signbit(back.window[1]));  // -0.0 keeps its sign
  for (std::size_t i = 0; i < e.weights.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.weights[i]),
              std::bit_cast<std::uint64_t>(e.weights[i]));
  }
}

TEST(RoundTrip, DefaultsAreWrittenAndUnsetOptionalsLeftOut) {
  const Everything e;
  const std::string text = to_toml(e);
  EXPECT_EQ(text.find("clip"), std::string::npos);
  EXPECT_EQ(text.find("note"), std::string::npos);
  EXPECT_NE(text.find("count = 3\n"), std::string::npos);
  EXPECT_NE(text.find("\n[layer]\nactivation = \"tanh\"\nwidth = 256\n"), std::string::npos)
      << text;
  EXPECT_EQ(round_trip(e), e);
  EXPECT_EQ(to_toml(HopperParams{}),
            "forward_reward_weight = 1.0\n"
            "frame_skip = 4\n"
            "healthy_z_range = [0.7, inf]\n"
            "terminate_when_unhealthy = true\n"
            "xml_file = \"\"\n");
}

TEST(RoundTrip, RandomDoublesAreExact) {
  std::mt19937_64 rng(12345);
  Numbers n;
  for (int i = 0; i < 2000; ++i) {
    double d = 0.0;
    do {
      d = std::bit_cast<double>(rng());
    } while (std::isnan(d));
    n.d.push_back(d);
  }
  const Numbers back = round_trip(n);
  ASSERT_EQ(back.d.size(), n.d.size());
  for (std::size_t i = 0; i < n.d.size(); ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(back.d[i]), std::bit_cast<std::uint64_t>(n.d[i]))
        << "index " << i;
  }
  EXPECT_TRUE(std::isnan(back.nan));  // NaN != NaN, so checked on its own
}

TEST(RoundTrip, FloatsKeepTheirShortestForm) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    float f = 0.0f;
    do {
      f = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    } while (!std::isfinite(f));
    Everything e;
    e.scale = f;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(round_trip(e).scale), std::bit_cast<std::uint32_t>(f))
        << f;
  }
  Everything e;
  e.scale = 0.1f;
  EXPECT_NE(to_toml(e).find("scale = 0.1\n"), std::string::npos);
}

TEST(RoundTrip, FormatValueTexts) {
  auto text = [](double d) { return format_value(toml::value<double>(d)); };
  EXPECT_EQ(text(0.1), "0.1");
  EXPECT_EQ(text(3e-4), "3e-4");  // to_chars picks the shorter form
  EXPECT_EQ(text(1e-300), "1e-300");
  EXPECT_EQ(text(1.5e-7), "1.5e-7");
  EXPECT_EQ(text(1e22), "1e+22");
  EXPECT_EQ(text(100.0), "100.0");
  EXPECT_EQ(text(-0.0), "-0.0");
  EXPECT_EQ(text(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(text(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(text(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_value(toml::value<std::string>("a\"b\\c\nd\x01")), "\"a\\\"b\\\\c\\nd\\u0001\"");
  EXPECT_EQ(format_key("plain_key-1"), "plain_key-1");
  EXPECT_EQ(format_key("has space"), "\"has space\"");
  EXPECT_EQ(format_key(""), "\"\"");
  EXPECT_EQ(join_key("a.b", "c.d"), "a.b.\"c.d\"");
}

TEST(RoundTrip, UnsignedValuesBeyondInt64CannotBeWritten) {
  Everything e;
  e.seed = std::numeric_limits<std::uint64_t>::max();
  EXPECT_THROW((void)to_toml(e), std::out_of_range);
}

struct RawEnv {
  std::string task;
  RawTable params;
  template <class V>
  void visit(V& v) {
    v("task", task, "");
    v("params", params, "");
  }
  bool operator==(const RawEnv&) const = default;
};
struct RawTop {
  RawEnv env;
  template <class V>
  void visit(V& v) {
    v("env", env, "");
  }
  bool operator==(const RawTop&) const = default;
};

TEST(RoundTrip, RawTablesAndNestedArraysOfTables) {
  // a raw table carries whatever was written, including inline tables in arrays and dates
  const std::string text =
      "[env]\n"
      "task = \"Hopper-v5\"\n"
      "[env.params]\n"
      "list = [{ a = 1 }, { b = [1.5, \"x\"] }]\n"
      "when = 1979-05-27T07:32:00Z\n"
      "[env.params.sub.deeper]\n"
      "k = -0.25\n";
  auto doc = Document::parse(text, "raw.toml");
  const RawTop t = read<RawTop>(doc);
  const std::string written = to_toml(t);
  EXPECT_EQ(written,
            "[env]\n"
            "task = \"Hopper-v5\"\n"
            "\n"
            "[env.params]\n"
            "list = [{ a = 1 }, { b = [1.5, \"x\"] }]\n"
            "when = 1979-05-27T07:32:00Z\n"
            "\n"
            "[env.params.sub.deeper]\n"
            "k = -0.25\n");
  EXPECT_EQ(round_trip(t), t);
}

}  // namespace
}  // namespace onsac::config::test
