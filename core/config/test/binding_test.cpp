// Strict reading of structs: unknown keys, types, ranges, positions, several errors at once.
#include "fixtures.hpp"
#include "test_util.hpp"

#include <onsac/config/binding.hpp>
#include <onsac/config/document.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace onsac::config::test {
namespace {

struct Optimizer {
  double learning_rate = 1e-3;
  double decay = 0.9;
  template <class V>
  void visit(V& v) {
    v("learning_rate", learning_rate, "step size", cfg::positive());
    v("decay", decay, "decay", cfg::unit_interval());
  }
};
struct Optimizers {
  Optimizer actor;
  Optimizer critic;
  template <class V>
  void visit(V& v) {
    v("actor", actor, "actor optimizer");
    v("critic", critic, "critic optimizer");
  }
};
struct Top {
  Optimizers optimizer;
  template <class V>
  void visit(V& v) {
    v("optimizer", optimizer, "optimizers");
  }
};

TEST(Binding, MisspelledKeyGivesPositionAndSuggestion) {
  const std::string text =
      "[optimizer.actor]\n"
      "decay = 0.9\n"
      "  lerning_rate = 3e-4\n";
  const auto errors = errors_of<Top>(text, "configs/run.toml");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].where, (SourceLocation{"configs/run.toml", 3, 3}));
  EXPECT_EQ(errors[0].key, "optimizer.actor.lerning_rate");
  EXPECT_EQ(message_of<Top>(text, "configs/run.toml"),
            "configs/run.toml:3:3: error: optimizer.actor.lerning_rate: unknown key "
            "'lerning_rate' in [optimizer.actor]; did you mean 'learning_rate'?");
}

TEST(Binding, UnknownKeyWithoutNearMissListsTheKeys) {
  const auto errors = errors_of<Optimizer>("momentum = 0.5\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "unknown key 'momentum' in the top-level table");
  EXPECT_EQ(errors[0].hint, "the keys of the top-level table are: learning_rate, decay");
  EXPECT_EQ(errors[0].str(),
            "test.toml:1:1: error: momentum: unknown key 'momentum' in the top-level table\n"
            "  hint: the keys of the top-level table are: learning_rate, decay");
}

TEST(Binding, UnknownNestedTable) {
  const std::string text =
      "[optimizer.actor]\n"
      "decay = 0.5\n"
      "[optimizer.actr]\n"
      "decay = 0.5\n"
      "[optimizer.actor.extra]\n"
      "x = 1\n";
  const auto errors = errors_of<Top>(text);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].where, (SourceLocation{"test.toml", 3, 12}));
  EXPECT_EQ(errors[0].message, "unknown key 'actr' in [optimizer]; did you mean 'actor'?");
  EXPECT_EQ(errors[1].where, (SourceLocation{"test.toml", 5, 18}));
  EXPECT_EQ(errors[1].key, "optimizer.actor.extra");
  EXPECT_EQ(errors[1].message, "unknown key 'extra' in [optimizer.actor]");
}

TEST(Binding, WrongTypeNamesBothTypes) {
  const auto errors = errors_of<HopperParams>("forward_reward_weight = \"2.5\"\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].str(),
            "test.toml:1:25: error: forward_reward_weight: expected a float, got a string\n"
            "  hint: remove the quotes: 2.5");
  const auto table = errors_of<HopperParams>("xml_file = { path = \"a\" }\n");
  ASSERT_EQ(table.size(), 1u);
  EXPECT_EQ(table[0].message, "expected a string, got a table");
}

TEST(Binding, IntegerIsAcceptedAsFloat) {
  const auto p = read_text<HopperParams>("forward_reward_weight = 2\nhealthy_z_range = [1, 3]\n");
  EXPECT_EQ(p.forward_reward_weight, 2.0);
  EXPECT_EQ(p.healthy_z_range, (std::array<double, 2>{1.0, 3.0}));
  EXPECT_EQ(read_text<Everything>("scale = 7\n").scale, 7.0f);
}

TEST(Binding, FloatIsRejectedAsInteger) {
  const auto errors = errors_of<HopperParams>("frame_skip = 4.0\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].where, (SourceLocation{"test.toml", 1, 14}));
  EXPECT_EQ(errors[0].message, "expected an integer, got a float");
  EXPECT_EQ(errors[0].hint, "write 4 (an integer has no decimal point)");
  EXPECT_EQ(errors_of<Everything>("seed = 1e3\n")[0].message,
            "expected an unsigned integer, got a float");
  EXPECT_EQ(errors_of<Everything>("big = 2.5\n")[0].message, "expected an integer, got a float");
}

TEST(Binding, NothingElseIsCoerced) {
  EXPECT_EQ(errors_of<HopperParams>("terminate_when_unhealthy = 1\n")[0].message,
            "expected a boolean, got an integer");
  EXPECT_EQ(errors_of<HopperParams>("terminate_when_unhealthy = \"true\"\n")[0].message,
            "expected a boolean, got a string");
  EXPECT_EQ(errors_of<HopperParams>("frame_skip = true\n")[0].message,
            "expected an integer, got a boolean");
  EXPECT_EQ(errors_of<HopperParams>("frame_skip = \"4\"\n")[0].message,
            "expected an integer, got a string");
  EXPECT_EQ(errors_of<HopperParams>("forward_reward_weight = false\n")[0].message,
            "expected a float, got a boolean");
  EXPECT_EQ(errors_of<HopperParams>("xml_file = 3\n")[0].message,
            "expected a string, got an integer");
  EXPECT_EQ(errors_of<HopperParams>("xml_file = 1979-05-27\n")[0].message,
            "expected a string, got a date");
}

TEST(Binding, OutOfRangeNamesTheBound) {
  // closed interval, both ends
  EXPECT_EQ(errors_of<Everything>("rate = -0.5\n")[0].message,
            "value -0.5 is out of range: must be [0, 1]");
  EXPECT_EQ(errors_of<Everything>("rate = 1.5\n")[0].message,
            "value 1.5 is out of range: must be [0, 1]");
  EXPECT_EQ(read_text<Everything>("rate = 1\n").rate, 1.0);
  EXPECT_EQ(read_text<Everything>("rate = 0\n").rate, 0.0);
  // right-open: 0 accepted, 1 rejected
  EXPECT_EQ(read_text<Everything>("gamma = 0\n").gamma, 0.0);
  EXPECT_EQ(errors_of<Everything>("gamma = 1.0\n")[0].message,
            "value 1 is out of range: must be [0, 1)");
  // left-open: 0 rejected, 1 accepted, the smallest positive double accepted
  EXPECT_EQ(errors_of<Everything>("tau = 0.0\n")[0].message,
            "value 0 is out of range: must be (0, 1]");
  EXPECT_EQ(read_text<Everything>("tau = 1\n").tau, 1.0);
  EXPECT_EQ(read_text<Everything>("tau = 5e-324\n").tau, std::numeric_limits<double>::denorm_min());
  // one-sided
  EXPECT_EQ(errors_of<Everything>("temperature = 0\n")[0].message,
            "value 0 is out of range: must be > 0");
  EXPECT_EQ(errors_of<Everything>("temperature = -inf\n")[0].message,
            "value -inf is out of range: must be > 0");
  EXPECT_EQ(errors_of<Everything>("temperature = nan\n")[0].message,
            "value nan is out of range: must be > 0");
  EXPECT_EQ(errors_of<HopperParams>("frame_skip = 0\n")[0].message,
            "value 0 is out of range: must be >= 1");
  // integer bounds, both ends
  EXPECT_EQ(errors_of<Everything>("count = -1\n")[0].message,
            "value -1 is out of range: must be [0, 10]");
  EXPECT_EQ(errors_of<Everything>("count = 11\n")[0].message,
            "value 11 is out of range: must be [0, 10]");
  EXPECT_EQ(read_text<Everything>("count = 10\n").count, 10);
}

TEST(Binding, IntegersMustFitTheMember) {
  const auto errors = errors_of<HopperParams>("frame_skip = 3000000000\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message,
            "value 3000000000 is out of range: must be a 32-bit integer [-2147483648, 2147483647]");
  EXPECT_EQ(read_text<HopperParams>("frame_skip = 2147483647\n").frame_skip, 2147483647);
  EXPECT_EQ(errors_of<Everything>("seed = -1\n")[0].message,
            "value -1 is out of range: must be >= 0 (an unsigned integer)");
  EXPECT_EQ(read_text<Everything>("seed = 9223372036854775807\n").seed, 9223372036854775807ull);
  EXPECT_EQ(read_text<Everything>("big = -9223372036854775808\n").big,
            std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(errors_of<Everything>("scale = 1e39\n")[0].message,
            "value 1e+39 is out of range: must be a 32-bit float (magnitude <= 3.4028235e+38)");
  EXPECT_EQ(read_text<Everything>("scale = 3.4028235e+38\n").scale,
            std::numeric_limits<float>::max());
  EXPECT_EQ(read_text<Everything>("scale = -inf\n").scale, -std::numeric_limits<float>::infinity());
}

TEST(Binding, ArrayElementErrorsPointAtTheElement) {
  const std::string text = "healthy_z_range = [0.7, \"high\"]\n";
  const auto errors = errors_of<HopperParams>(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].where, (SourceLocation{"test.toml", 1, 25}));
  EXPECT_EQ(errors[0].key, "healthy_z_range[1]");
  EXPECT_EQ(errors[0].message, "expected a float, got a string");

  const auto size = errors_of<HopperParams>("healthy_z_range = [0.7, 1, 2]\n");
  ASSERT_EQ(size.size(), 1u);
  EXPECT_EQ(size[0].message, "expected an array of 2 floats, got an array of 3 elements");
  EXPECT_EQ(errors_of<HopperParams>("healthy_z_range = 0.7\n")[0].message,
            "expected an array of 2 floats, got a float");

  // element checks of vectors and arrays, each element located
  const auto multi = errors_of<Everything>(
      "weights = [1, -2, 3, -4]\n"
      "dims = [1, 0, 2]\n"
      "tags = [\"a\",\n"
      "  7]\n");
  ASSERT_EQ(multi.size(), 4u);
  EXPECT_EQ(multi[0].key, "weights[1]");
  EXPECT_EQ(multi[0].where, (SourceLocation{"test.toml", 1, 15}));
  EXPECT_EQ(multi[0].message, "value -2 is out of range: must be >= 0");
  EXPECT_EQ(multi[1].key, "weights[3]");
  EXPECT_EQ(multi[2].key, "dims[1]");
  EXPECT_EQ(multi[2].message, "value 0 is out of range: must be >= 1");
  EXPECT_EQ(multi[3].key, "tags[1]");
  EXPECT_EQ(multi[3].where, (SourceLocation{"test.toml", 4, 3}));
  EXPECT_EQ(multi[3].message, "expected a string, got an integer");
}

TEST(Binding, ChoicesWithSuggestion) {
  const auto errors = errors_of<Everything>("[layer]\nactivation = \"rlu\"\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key, "layer.activation");
  EXPECT_EQ(errors[0].message,
            "\"rlu\" is not one of \"tanh\", \"relu\", \"elu\"; did you mean \"relu\"?");
  EXPECT_EQ(read_text<Everything>("[layer]\nactivation = \"elu\"\n").layer.activation, "elu");
}

TEST(Binding, PredicateSeesTheWholeMember) {
  const auto errors = errors_of<Everything>("window = [2, 1]\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].where, (SourceLocation{"test.toml", 1, 10}));
  EXPECT_EQ(errors[0].message, "the first element must be below the second");
  EXPECT_EQ(read_text<Everything>("window = [-1, 1]\n").window, (std::array<double, 2>{-1, 1}));
}

TEST(Binding, ValidateLocatesCrossFieldErrors) {
  const auto errors = errors_of<Schedule>("start = 5\nstop = 3\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].str(), "test.toml:2:8: error: stop: must be greater than start (5)");
  // absent `stop`: located at the table
  const auto absent = errors_of<Schedule>("\n\nstart = 50\n");
  ASSERT_EQ(absent.size(), 1u);
  EXPECT_EQ(absent[0].where, (SourceLocation{"test.toml", 1, 1}));
  // validate() is skipped when a field already failed
  const auto typed = errors_of<Schedule>("start = \"5\"\nstop = -1\n");
  ASSERT_EQ(typed.size(), 1u);
  EXPECT_EQ(typed[0].message, "expected an integer, got a string");
}

struct WithRequired {
  std::string plugin;
  int n = 0;
  template <class V>
  void visit(V& v) {
    v("plugin", plugin, "which plugin", cfg::required());
    v("n", n, "n");
  }
};
struct HasRequired {
  std::map<std::string, WithRequired> roles;
  WithRequired fixed;
  template <class V>
  void visit(V& v) {
    v("roles", roles, "roles");
    v("fixed", fixed, "fixed");
  }
};

TEST(Binding, MissingRequiredKeyIsLocatedAtTheEnclosingTable) {
  const std::string text =
      "[fixed]\n"
      "plugin = \"a\"\n"
      "[roles.actor]\n"
      "n = 2\n";
  const auto errors = errors_of<HasRequired>(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].where, (SourceLocation{"test.toml", 3, 1}));
  EXPECT_EQ(errors[0].key, "roles.actor.plugin");
  EXPECT_EQ(errors[0].message, "missing required key 'plugin' in [roles.actor]");
  // an absent table reads as an empty one: its required key is missing too, located where the
  // table would go (the top-level table here)
  const auto absent = errors_of<HasRequired>("[roles.actor]\nplugin = \"x\"\n");
  ASSERT_EQ(absent.size(), 1u);
  EXPECT_EQ(absent[0].key, "fixed.plugin");
  EXPECT_EQ(absent[0].where, (SourceLocation{"test.toml", 1, 1}));
}

TEST(Binding, SeveralErrorsAreReportedTogetherSortedByLine) {
  const std::string text =
      "rate = 2\n"
      "[layer]\n"
      "widht = 3\n"
      "[heads.pi]\n"
      "width = 0\n"
      "[heads.q]\n"
      "activation = 4\n";
  const std::string expected =
      "test.toml:1:8: error: rate: value 2 is out of range: must be [0, 1]\n"
      "test.toml:3:1: error: layer.widht: unknown key 'widht' in [layer]; did you mean 'width'?\n"
      "test.toml:5:9: error: heads.pi.width: value 0 is out of range: must be > 0\n"
      "test.toml:7:14: error: heads.q.activation: expected a string, got an integer";
  EXPECT_EQ(message_of<Everything>(text), expected);
  // unknown keys of the top level are found after the members; still sorted by line
  const auto errors = errors_of<Everything>("nmae = 1\ncount = 99\nflagg = true\n");
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0].key, "nmae");
  EXPECT_EQ(errors[0].message, "unknown key 'nmae' in the top-level table; did you mean 'name'?");
  EXPECT_EQ(errors[1].key, "count");
  EXPECT_EQ(errors[2].key, "flagg");
}

TEST(Binding, AbsentKeysKeepDefaultsAndEveryKindReads) {
  const Everything defaults;
  EXPECT_EQ(read_text<Everything>(""), defaults);
  const auto e = read_text<Everything>(
      "flag = true\n"
      "count = 7\n"
      "big = -5\n"
      "seed = 42\n"
      "rate = 0.25\n"
      "scale = 0.1\n"
      "name = \"hop\"\n"
      "dims = [4, 5, 6]\n"
      "weights = [0.5, 2]\n"
      "sizes = [64, 64]\n"
      "tags = [\"a\", \"b\"]\n"
      "clip = 0.2\n"
      "layer = { width = 32 }\n"
      "[heads.pi]\n"
      "activation = \"relu\"\n");
  EXPECT_TRUE(e.flag);
  EXPECT_EQ(e.count, 7);
  EXPECT_EQ(e.big, -5);
  EXPECT_EQ(e.seed, 42u);
  EXPECT_EQ(e.rate, 0.25);
  EXPECT_EQ(e.scale, 0.1f);
  EXPECT_EQ(e.name, "hop");
  EXPECT_EQ(e.dims, (std::array<int, 3>{4, 5, 6}));
  EXPECT_EQ(e.weights, (std::vector<double>{0.5, 2.0}));
  EXPECT_EQ(e.sizes, (std::vector<int>{64, 64}));
  EXPECT_EQ(e.tags, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(e.clip, std::optional<double>(0.2));
  EXPECT_EQ(e.note, std::nullopt);
  EXPECT_EQ(e.layer, (Layer{32, "tanh"}));
  ASSERT_EQ(e.heads.size(), 1u);
  EXPECT_EQ(e.heads.at("pi"), (Layer{256, "relu"}));
  // an optional is checked like its value
  EXPECT_EQ(errors_of<Everything>("clip = 0\n")[0].message, "value 0 is out of range: must be > 0");
}

struct WithMapDefaults {
  std::map<std::string, Layer> heads = {{"pi", Layer{64, "tanh"}}, {"q", Layer{128, "relu"}}};
  template <class V>
  void visit(V& v) {
    v("heads", heads, "heads");
  }
};

TEST(Binding, MapEntriesMergeOntoTheInitialMap) {
  const auto m = read_text<WithMapDefaults>("[heads.q]\nwidth = 5\n[heads.v]\nwidth = 7\n");
  ASSERT_EQ(m.heads.size(), 3u);
  EXPECT_EQ(m.heads.at("pi"), (Layer{64, "tanh"}));
  EXPECT_EQ(m.heads.at("q"), (Layer{5, "relu"}));
  EXPECT_EQ(m.heads.at("v"), (Layer{7, "tanh"}));
  EXPECT_EQ(errors_of<WithMapDefaults>("heads = 3\n")[0].message,
            "expected a table, got an integer");
}

struct EnvSection {
  cfg::Located<std::string> task;
  cfg::RawTable params;
  template <class V>
  void visit(V& v) {
    v("task", task, "task name");
    v("params", params, "parameters of the task");
  }
};
struct WithEnv {
  EnvSection env;
  template <class V>
  void visit(V& v) {
    v("env", env, "environment");
  }
};

TEST(Binding, RawTableIsBoundLaterWithPositions) {
  const std::string text =
      "[env]\n"
      "task = \"Hopper-v5\"\n"
      "[env.params]\n"
      "frame_skip = 0\n"
      "forward_reward_weigth = 2\n";
  auto doc = Document::parse(text, "env.toml");
  const auto env_cfg = read<WithEnv>(doc);  // the raw table is not checked yet
  EXPECT_EQ(env_cfg.env.task.value, "Hopper-v5");
  EXPECT_EQ(env_cfg.env.task.where, (SourceLocation{"env.toml", 2, 8}));
  EXPECT_EQ(env_cfg.env.task.key, "env.task");
  EXPECT_EQ(env_cfg.env.params.path(), "env.params");
  EXPECT_EQ(env_cfg.env.params.keys(),
            (std::vector<std::string>{"forward_reward_weigth", "frame_skip"}));
  try {
    (void)bind<HopperParams>(env_cfg.env.params);  // the task picked at run time
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "env.toml:4:14: error: env.params.frame_skip: value 0 is out of range: must be >= 1\n"
              "env.toml:5:1: error: env.params.forward_reward_weigth: unknown key "
              "'forward_reward_weigth' in [env.params]; did you mean 'forward_reward_weight'?");
  }
  // the raw table keeps the document alive
  cfg::RawTable kept = env_cfg.env.params;
  doc = Document();
  EXPECT_EQ(kept.location_of("frame_skip"), (SourceLocation{"env.toml", 4, 14}));

  // absent: an empty table located where it would go; an absent Located knows its key
  auto empty = Document::parse("[env]\n", "env.toml");
  const auto e2 = read<WithEnv>(empty);
  EXPECT_TRUE(e2.env.params.empty());
  EXPECT_EQ(e2.env.task.key, "env.task");
  EXPECT_EQ(e2.env.params.location(), (SourceLocation{"env.toml", 1, 1}));
  EXPECT_EQ(bind<HopperParams>(e2.env.params), HopperParams{});
}

struct Twice {
  int a = 0;
  int b = 0;
  template <class V>
  void visit(V& v) {
    v("a", a, "a");
    v("a", b, "b, declared under a's key by mistake");
  }
};

TEST(Binding, AKeyDeclaredTwiceIsAProgrammingError) {
  auto doc = Document::parse("a = 1\n", "t.toml");
  EXPECT_THROW((void)read<Twice>(doc), std::logic_error);
}

TEST(Binding, DescribeListsEveryKey) {
  const auto keys = describe<HopperParams>();
  ASSERT_EQ(keys.size(), 5u);
  EXPECT_EQ(keys[0].key, "forward_reward_weight");
  EXPECT_EQ(keys[0].type, "float");
  EXPECT_EQ(keys[0].default_value, "1.0");
  EXPECT_EQ(keys[0].doc, "weight of the forward reward");
  EXPECT_EQ(keys[1].type, "array of 2 floats");
  EXPECT_EQ(keys[1].default_value, "[0.7, inf]");
  EXPECT_EQ(keys[2].key, "frame_skip");
  EXPECT_EQ(keys[2].type, "integer");
  EXPECT_EQ(keys[2].default_value, "4");
  EXPECT_EQ(keys[2].constraint, ">= 1");
  EXPECT_EQ(keys[3].default_value, "true");
  EXPECT_EQ(keys[4].default_value, "\"\"");

  const auto all = describe<Everything>();
  auto find = [&](std::string_view k) -> const KeyDoc& {
    for (const KeyDoc& d : all) {
      if (d.key == k) return d;
    }
    throw std::runtime_error("no key " + std::string(k));
  };
  EXPECT_EQ(find("clip").default_value, "(unset)");
  EXPECT_EQ(find("clip").constraint, "> 0");
  EXPECT_EQ(find("layer.activation").constraint, "one of \"tanh\", \"relu\", \"elu\"");
  EXPECT_EQ(find("heads").type, "table of tables");
  EXPECT_EQ(find("heads.<name>.width").default_value, "256");
  EXPECT_EQ(find("gamma").constraint, "[0, 1)");
  EXPECT_EQ(find("window").constraint, "the first element must be below the second");
  EXPECT_EQ(find("tags").type, "array of strings");
  EXPECT_EQ(find("seed").type, "unsigned integer");
  EXPECT_EQ(describe<WithRequired>()[0].default_value, "(required)");
}

TEST(Binding, FormatDescriptionAlignsColumns) {
  const std::vector<KeyDoc> keys = {{"a", "float", "1.0", "the a", "> 0"},
                                    {"bbb", "integer", "(required)", "", ""},
                                    {"c", "table", "", "a table", ""}};
  EXPECT_EQ(format_description(keys),
            "a    float    = 1.0\n"
            "    the a (> 0)\n"
            "bbb  integer  = (required)\n"
            "c    table\n"
            "    a table\n");
}

}  // namespace
}  // namespace onsac::config::test
