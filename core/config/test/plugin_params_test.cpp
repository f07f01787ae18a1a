// resolve_params: a plugin's parameter list checked on the host with the usual messages.
#include <onsac/config/plugin_params.hpp>
#include <onsac/config/run_config.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace onsac::config::test {
namespace {

// Written out field by field (not with the SDK helpers) so the test states every spec value.
const onsac_param_spec kSpecs[] = {
    {"learning_rate", ONSAC_PARAM_FLOAT, ONSAC_PARAM_MIN_EXCLUSIVE, 1e-3, nullptr, 0.0, HUGE_VAL,
     nullptr, "step size"},
    {"decay", ONSAC_PARAM_FLOAT, ONSAC_PARAM_MAX_EXCLUSIVE, 0.9, nullptr, 0.0, 1.0, nullptr,
     "decay of the squared-gradient average"},
    {"centered", ONSAC_PARAM_BOOL, 0u, 0.0, nullptr, 0.0, 1.0, nullptr, "centred variant"},
    {"eps_placement", ONSAC_PARAM_STRING, 0u, 0.0, "inside", 0.0, 0.0, "inside|outside",
     "eps inside (optax) or outside (PyTorch) the square root"},
    {"warmup", ONSAC_PARAM_INT, 0u, 10.0, nullptr, 1.0, 100.0, nullptr, "warm-up steps"},
    {"label", ONSAC_PARAM_STRING, 0u, 0.0, nullptr, 0.0, 0.0, nullptr, "free text"},
};
constexpr std::size_t kN = sizeof(kSpecs) / sizeof(kSpecs[0]);

struct Sections {
  std::map<std::string, PluginSection> optimizer;
  template <class V>
  void visit(V& v) {
    v("optimizer", optimizer, "optimizers");
  }
};

PluginSection section_of(std::string_view text, const std::string& role = "actor") {
  auto doc = Document::parse(text, "p.toml");
  return read<Sections>(doc).optimizer.at(role);
}

ConfigError resolve_error(std::string_view text) {
  try {
    (void)resolve_params(section_of(text), kSpecs, kN);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError for\n" << text;
  return ConfigError(std::vector<Diagnostic>{});
}

TEST(PluginParams, DefaultsAreFilledInSpecOrder) {
  const auto s = section_of("[optimizer.actor]\nplugin = \"rmsprop\"\n");
  EXPECT_EQ(s.plugin, "rmsprop");
  EXPECT_TRUE(s.params.empty());
  const ResolvedParams r = resolve_params(s, kSpecs, kN);
  ASSERT_EQ(r.size(), kN);
  const onsac_param_value* v = r.data();
  EXPECT_STREQ(v[0].name, "learning_rate");
  EXPECT_EQ(v[0].type, static_cast<uint32_t>(ONSAC_PARAM_FLOAT));
  EXPECT_EQ(v[0].number, 1e-3);
  EXPECT_STREQ(v[1].name, "decay");
  EXPECT_EQ(v[1].number, 0.9);
  EXPECT_STREQ(v[2].name, "centered");
  EXPECT_EQ(v[2].number, 0.0);
  EXPECT_STREQ(v[3].name, "eps_placement");
  EXPECT_STREQ(v[3].string, "inside");
  EXPECT_STREQ(v[4].name, "warmup");
  EXPECT_EQ(v[4].integer, 10);
  EXPECT_STREQ(v[5].name, "label");
  EXPECT_STREQ(v[5].string, "");  // a null default string is the empty string
  EXPECT_EQ(v[0].string, nullptr);
}

TEST(PluginParams, GivenValuesAreTaken) {
  const auto s = section_of(
      "[optimizer.actor]\n"
      "plugin = \"rmsprop\"\n"
      "learning_rate = 3\n"  // an integer where a float is expected
      "decay = 0.95\n"
      "centered = true\n"
      "eps_placement = \"outside\"\n"
      "warmup = 100\n"
      "label = 'say \"hi\"'\n");
  const ResolvedParams r = resolve_params(s, kSpecs, kN);
  EXPECT_EQ(r.find("learning_rate")->number, 3.0);
  EXPECT_EQ(r.find("decay")->number, 0.95);
  EXPECT_EQ(r.find("centered")->number, 1.0);
  EXPECT_STREQ(r.find("eps_placement")->string, "outside");
  EXPECT_EQ(r.find("warmup")->integer, 100);
  EXPECT_STREQ(r.find("label")->string, "say \"hi\"");
  EXPECT_EQ(r.find("nope"), nullptr);
}

TEST(PluginParams, UnknownKeyWithSuggestionFromSpecNames) {
  const auto e = resolve_error(
      "[optimizer.actor]\n"
      "plugin = \"rmsprop\"\n"
      "  lerning_rate = 3e-4\n"
      "momentum = 0.9\n");
  EXPECT_EQ(std::string(e.what()),
            "p.toml:3:3: error: optimizer.actor.lerning_rate: unknown parameter 'lerning_rate' of "
            "plugin 'rmsprop'; did you mean 'learning_rate'?\n"
            "p.toml:4:1: error: optimizer.actor.momentum: unknown parameter 'momentum' of plugin "
            "'rmsprop'\n"
            "  hint: the parameters of plugin 'rmsprop' are: learning_rate, decay, centered, "
            "eps_placement, warmup, label");
}

TEST(PluginParams, MisspelledParameterInAFile) {
  const char* root = std::getenv("ONSAC_SOURCE_DIR");
  const auto file =
      std::filesystem::path(root ? root : ".") / "core/config/test/data/plugin_typo.toml";
  auto doc = Document::load(file);
  const RunConfig c = read<RunConfig>(doc);
  try {
    (void)resolve_params(c.optimizer.at("actor"), kSpecs, kN);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() +
                                         ":4:3: error: optimizer.actor.lerning_rate: unknown "
                                         "parameter 'lerning_rate' of plugin 'rmsprop'; did you "
                                         "mean 'learning_rate'?");
  }
}

TEST(PluginParams, TypesAreStrict) {
  const auto e = resolve_error(
      "[optimizer.actor]\n"
      "plugin = \"rmsprop\"\n"
      "learning_rate = \"0.1\"\n"
      "centered = 1\n"
      "warmup = 2.0\n"
      "eps_placement = true\n");
  ASSERT_EQ(e.diagnostics().size(), 4u);
  EXPECT_EQ(e.diagnostics()[0].message, "expected a float, got a string");
  EXPECT_EQ(e.diagnostics()[0].where, (SourceLocation{"p.toml", 3, 17}));
  EXPECT_EQ(e.diagnostics()[1].message, "expected a boolean, got an integer");
  EXPECT_EQ(e.diagnostics()[2].message, "expected an integer, got a float");
  EXPECT_EQ(e.diagnostics()[3].message, "expected a string, got a boolean");
}

TEST(PluginParams, RangesHonourTheExclusiveFlags) {
  auto first = [](std::string_view line) {
    return resolve_error("[optimizer.actor]\nplugin = \"rmsprop\"\n" + std::string(line) + "\n")
        .diagnostics()
        .at(0)
        .message;
  };
  EXPECT_EQ(first("learning_rate = 0"), "value 0 is out of range: must be > 0");
  EXPECT_EQ(first("learning_rate = -1e-9"), "value -1e-9 is out of range: must be > 0");
  EXPECT_EQ(first("decay = 1.0"), "value 1 is out of range: must be [0, 1)");
  EXPECT_EQ(first("decay = -0.1"), "value -0.1 is out of range: must be [0, 1)");
  EXPECT_EQ(first("warmup = 0"), "value 0 is out of range: must be [1, 100]");
  EXPECT_EQ(first("warmup = 101"), "value 101 is out of range: must be [1, 100]");
  EXPECT_EQ(first("learning_rate = nan"), "nan is not a valid value");
  // the ends that are included
  const auto ok = resolve_params(
      section_of("[optimizer.actor]\nplugin = \"x\"\ndecay = 0\nwarmup = 1\nlearning_rate = inf\n"),
      kSpecs, kN);
  EXPECT_EQ(ok.find("decay")->number, 0.0);
  EXPECT_EQ(ok.find("warmup")->integer, 1);
  EXPECT_TRUE(std::isinf(ok.find("learning_rate")->number));
}

TEST(PluginParams, ChoicesWithSuggestion) {
  const auto e =
      resolve_error("[optimizer.actor]\nplugin = \"rmsprop\"\neps_placement = \"insde\"\n");
  ASSERT_EQ(e.diagnostics().size(), 1u);
  EXPECT_EQ(e.diagnostics()[0].str(),
            "p.toml:3:17: error: optimizer.actor.eps_placement: \"insde\" is not one of "
            "\"inside\", \"outside\"; did you mean \"inside\"?");
  // no choices: any string
  EXPECT_STREQ(
      resolve_params(section_of("[optimizer.actor]\nplugin = \"x\"\nlabel = \"anything\"\n"),
                     kSpecs, kN)
          .find("label")
          ->string,
      "anything");
}

TEST(PluginParams, PointersStayValidAcrossCopiesAndMoves) {
  // long and short (SSO) strings
  const std::string long_label(100, 'z');
  ResolvedParams r;
  {
    const auto s = section_of("[optimizer.actor]\nplugin = \"x\"\nlabel = \"" + long_label +
                              "\"\neps_placement = \"outside\"\n");
    ResolvedParams original = resolve_params(s, kSpecs, kN);
    ResolvedParams copy = original;
    r = std::move(original);
    EXPECT_STREQ(copy.find("label")->string, long_label.c_str());
    EXPECT_STREQ(copy.find("eps_placement")->string, "outside");
    EXPECT_NE(copy.find("label")->string, r.find("label")->string);  // each owns its strings
  }
  EXPECT_STREQ(r.find("label")->string, long_label.c_str());
  EXPECT_STREQ(r.find("eps_placement")->string, "outside");
  EXPECT_STREQ(r.data()[0].name, "learning_rate");
  ResolvedParams assigned;
  assigned = r;
  EXPECT_STREQ(assigned.find("eps_placement")->string, "outside");
  EXPECT_EQ(assigned.find("eps_placement")->string, assigned.data()[3].string);
}

TEST(PluginParams, ResolvedValuesWriteBackIntoTheResolvedConfig) {
  auto doc = Document::parse(
      "[optimizer.actor]\nplugin = \"rmsprop\"\ndecay = 0.95\nlearning_rate = 1\n", "p.toml");
  RunConfig c = read<RunConfig>(doc);
  PluginSection& actor = c.optimizer.at("actor");
  const ResolvedParams r = resolve_params(actor, kSpecs, kN);
  actor.params = r.table();
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("[optimizer.actor]\n"
                      "centered = false\n"
                      "decay = 0.95\n"
                      "eps_placement = \"inside\"\n"
                      "label = \"\"\n"
                      "learning_rate = 1.0\n"
                      "plugin = \"rmsprop\"\n"
                      "warmup = 10\n"),
            std::string::npos)
      << text;
  // reading the resolved config gives the same values again
  auto again = Document::parse(text, "resolved.toml");
  const RunConfig c2 = read<RunConfig>(again);
  EXPECT_EQ(c2, c);
  const ResolvedParams r2 = resolve_params(c2.optimizer.at("actor"), kSpecs, kN);
  ASSERT_EQ(r2.size(), r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_STREQ(r2.data()[i].name, r.data()[i].name);
    EXPECT_EQ(r2.data()[i].number, r.data()[i].number);
    EXPECT_EQ(r2.data()[i].integer, r.data()[i].integer);
    EXPECT_EQ(r2.data()[i].string == nullptr, r.data()[i].string == nullptr);
    if (r.data()[i].string) {
      EXPECT_STREQ(r2.data()[i].string, r.data()[i].string);
    }
  }
}

TEST(PluginParams, UnknownPluginIsLocatedAtThePluginKey) {
  const auto s = section_of("[optimizer.actor]\n\nplugin   = \"rmsprp\"\n");
  EXPECT_EQ(s.plugin_location(), (SourceLocation{"p.toml", 3, 12}));
  EXPECT_EQ(s.plugin_key(), "optimizer.actor.plugin");
}

TEST(PluginParams, NoParametersAndMalformedSpecs) {
  const auto s = section_of("[optimizer.actor]\nplugin = \"sgd\"\nlr = 1\n");
  try {
    (void)resolve_params(s, nullptr, 0);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.diagnostics()[0].hint, "plugin 'sgd' takes no parameters");
  }
  EXPECT_EQ(resolve_params(section_of("[optimizer.actor]\nplugin = \"sgd\"\n"), nullptr, 0).size(),
            0u);
  const onsac_param_spec bad[] = {{nullptr, ONSAC_PARAM_FLOAT, 0u, 0, nullptr, 0, 1, nullptr, ""}};
  EXPECT_THROW((void)resolve_params(s.params, bad, 1, "sgd"), std::invalid_argument);
  const onsac_param_spec bad_type[] = {{"x", 99u, 0u, 0, nullptr, 0, 1, nullptr, ""}};
  EXPECT_THROW((void)resolve_params(s.params, bad_type, 1, "sgd"), std::invalid_argument);
  const onsac_param_spec bad_default[] = {
      {"n", ONSAC_PARAM_INT, 0u, 2.5, nullptr, 0, 9, nullptr, ""}};
  EXPECT_THROW((void)resolve_params(s.params, bad_default, 1, "sgd"), std::invalid_argument);
  const onsac_param_spec huge_default[] = {
      {"n", ONSAC_PARAM_INT, 0u, 1e30, nullptr, 0, HUGE_VAL, nullptr, ""}};
  EXPECT_THROW((void)resolve_params(s.params, huge_default, 1, "sgd"), std::invalid_argument);
}

TEST(PluginParams, DescribeParams) {
  const auto keys = describe_params(kSpecs, kN, "optimizer.actor");
  ASSERT_EQ(keys.size(), kN);
  EXPECT_EQ(keys[0].key, "optimizer.actor.learning_rate");
  EXPECT_EQ(keys[0].type, "float");
  EXPECT_EQ(keys[0].default_value, "0.001");
  EXPECT_EQ(keys[0].constraint, "> 0");
  EXPECT_EQ(keys[1].constraint, "[0, 1)");
  EXPECT_EQ(keys[2].type, "boolean");
  EXPECT_EQ(keys[2].default_value, "false");
  EXPECT_EQ(keys[3].default_value, "\"inside\"");
  EXPECT_EQ(keys[3].constraint, "one of \"inside\", \"outside\"");
  EXPECT_EQ(keys[4].type, "integer");
  EXPECT_EQ(keys[4].default_value, "10");
  EXPECT_EQ(keys[4].constraint, "[1, 100]");
  EXPECT_EQ(keys[5].constraint, "");
  EXPECT_EQ(keys[5].doc, "free text");
}

}  // namespace
}  // namespace onsac::config::test
