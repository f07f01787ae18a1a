// Parsing, parse-error positions, files, and --set overrides.
#include "fixtures.hpp"
#include "test_util.hpp"

#include <onsac/config/document.hpp>
#include <onsac/config/run_config.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace onsac::config::test {
namespace {

std::filesystem::path data_dir() {
  const char* root = std::getenv("ONSAC_SOURCE_DIR");
  return std::filesystem::path(root ? root : ".") / "core" / "config" / "test" / "data";
}

ConfigError error_of(auto&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError";
  return ConfigError(std::vector<Diagnostic>{});
}

TEST(Document, ParseErrorHasItsPosition) {
  const auto e = error_of([] { (void)Document::parse("a = 1\nb = [1, 2\nc = 3\n", "p.toml"); });
  ASSERT_EQ(e.diagnostics().size(), 1u);
  const Diagnostic& d = e.diagnostics()[0];
  EXPECT_EQ(d.where.source, "p.toml");
  EXPECT_EQ(d.where.line, 3u);
  EXPECT_EQ(d.where.column, 1u);
  EXPECT_TRUE(d.key.empty());
  EXPECT_EQ(std::string(e.what()).rfind("p.toml:3:1: error: ", 0), 0u) << e.what();

  const auto dup = error_of([] { (void)Document::parse("x = 1\n  x = 2\n", "dup.toml"); });
  // TOML++ reports a redefinition where it finished reading the key-value pair
  EXPECT_EQ(dup.diagnostics()[0].where, (SourceLocation{"dup.toml", 2, 7}));
  EXPECT_NE(dup.diagnostics()[0].message.find("'x'"), std::string::npos)
      << dup.diagnostics()[0].message;
}

TEST(Document, SyntaxErrorsNameTheKeyAndTheUsualFix) {
  // A bare word as a value: the key (with its table) and the quoted form.
  auto e = error_of([] { (void)Document::parse("[env]\nplugin = mujoco\n", "q.toml"); });
  ASSERT_EQ(e.diagnostics().size(), 1u);
  EXPECT_EQ(e.diagnostics()[0].key, "env.plugin");
  EXPECT_EQ(e.diagnostics()[0].where.line, 2u);
  EXPECT_EQ(e.diagnostics()[0].hint, "strings need quotes: plugin = \"mujoco\"");
  e = error_of([] { (void)Document::parse("x = 1\n[[a.b]]\n  c = d # note\n", "q.toml"); });
  EXPECT_EQ(e.diagnostics()[0].key, "a.b.c");
  EXPECT_EQ(e.diagnostics()[0].hint, "strings need quotes: c = \"d\"");
  // Another malformed value: the key and the line as written.
  e = error_of([] { (void)Document::parse("[agent]\ncritic_updates = = 2000\n", "q.toml"); });
  EXPECT_EQ(e.diagnostics()[0].key, "agent.critic_updates");
  EXPECT_EQ(e.diagnostics()[0].hint, "the line reads: critic_updates = = 2000");
  // A broken header: no key, the line.
  e = error_of([] { (void)Document::parse("a = 1\n[agent\n", "q.toml"); });
  EXPECT_TRUE(e.diagnostics()[0].key.empty());
  EXPECT_EQ(e.diagnostics()[0].hint, "the line reads: [agent");
}

TEST(Document, LoadsFilesAndReportsTheirErrors) {
  const std::filesystem::path file = data_dir() / "misspelled.toml";
  auto doc = Document::load(file);
  EXPECT_EQ(doc.name(), file.string());
  EXPECT_EQ(doc.base_directory(), data_dir());
  const auto e = error_of([&] { (void)read<RunConfig>(doc); });
  EXPECT_EQ(std::string(e.what()), file.string() +
                                       ":4:1: error: run.nmae: unknown key 'nmae' in [run]; did "
                                       "you mean 'name'?");
  // (`lerning_rate` in the plugin section is checked by resolve_params, see plugin_params_test)
}

TEST(Document, FileParseErrorAndMissingFile) {
  const std::filesystem::path file = data_dir() / "parse_error.toml";
  const auto e = error_of([&] { (void)Document::load(file); });
  ASSERT_EQ(e.diagnostics().size(), 1u);
  EXPECT_EQ(e.diagnostics()[0].where.source, file.string());
  EXPECT_EQ(e.diagnostics()[0].where.line, 3u);

  const auto dir = error_of([] { (void)Document::load(data_dir()); });
  EXPECT_EQ(dir.diagnostics()[0].message, "cannot read the file: it is a directory");

  const auto missing = error_of([] { (void)Document::load("no/such/file.toml"); });
  EXPECT_EQ(std::string(missing.what()),
            "no/such/file.toml: error: cannot read the file: No such file or directory");
}

TEST(Document, OverrideSetsAnExistingKey) {
  auto doc = Document::parse("[run]\nseed = 1\nname = \"a\"\n", "o.toml");
  doc.apply_override("run.seed=3");
  doc.apply_override(" run.name = \"hop\" ");
  const auto c = read<RunConfig>(doc);
  EXPECT_EQ(c.run.seed, 3u);
  EXPECT_EQ(c.run.name, "hop");
  EXPECT_EQ(doc.overrides(), (std::vector<std::string>{"run.seed=3", " run.name = \"hop\" "}));
}

TEST(Document, OverrideCreatesNewKeysAndTables) {
  auto doc = Document::parse("[run]\nseed = 1\n", "o.toml");
  doc.apply_override("optimizer.actor.plugin=adam");  // bare word: a string
  doc.apply_override("optimizer.actor.b1=0.8");
  doc.apply_override("plugins.path=[\"a\", \"b\"]");
  doc.apply_override("algorithm='on sac'");
  const auto c = read<RunConfig>(doc);
  ASSERT_EQ(c.optimizer.count("actor"), 1u);
  EXPECT_EQ(c.optimizer.at("actor").plugin, "adam");
  EXPECT_EQ(c.optimizer.at("actor").params.keys(), (std::vector<std::string>{"b1"}));
  EXPECT_EQ(c.run.seed, 1u);
  EXPECT_EQ(c.plugins.path, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(c.algorithm, "on sac");
}

TEST(Document, BareWordsBecomeStrings) {
  auto doc = Document::parse("", "o.toml");
  doc.apply_override("env.task=Hopper-v5");
  doc.apply_override("env.model=sims/hopper.xml");
  doc.apply_override("env.flag=true");
  doc.apply_override("env.n=-3");
  const toml::table& root = doc.root();
  EXPECT_EQ(root["env"]["task"].value_exact<std::string>(),
            std::optional<std::string>("Hopper-v5"));
  EXPECT_EQ(root["env"]["model"].value_exact<std::string>(),
            std::optional<std::string>("sims/hopper.xml"));
  EXPECT_EQ(root["env"]["flag"].value_exact<bool>(), std::optional<bool>(true));
  EXPECT_EQ(root["env"]["n"].value_exact<std::int64_t>(), std::optional<std::int64_t>(-3));
}

TEST(Document, OverrideWithQuotedKeys) {
  auto doc = Document::parse("", "o.toml");
  doc.apply_override("optimizer.\"my=role\".plugin = sgd");
  doc.apply_override("optimizer.'my=role'.lr=0.5");
  const auto c = read<RunConfig>(doc);
  ASSERT_EQ(c.optimizer.count("my=role"), 1u);
  EXPECT_EQ(c.optimizer.at("my=role").plugin, "sgd");
  EXPECT_EQ(c.optimizer.at("my=role").params.path(), "optimizer.\"my=role\"");
  EXPECT_EQ(c.optimizer.at("my=role").params.location_of("lr").source,
            "--set optimizer.'my=role'.lr");
}

TEST(Document, OverrideInlineTableReplacesTheTable) {
  auto doc = Document::parse("[layer]\nwidth = 3\nactivation = \"elu\"\n", "o.toml");
  doc.apply_override("layer={ width = 8 }");
  const auto e = read<Everything>(doc);
  EXPECT_EQ(e.layer, (Layer{8, "tanh"}));  // activation went with the old table
}

TEST(Document, OverrideErrorsAreReportedAsSet) {
  auto doc = Document::parse("[run]\nseed = 1\n", "o.toml");
  doc.apply_override("run.seed=\"three\"");
  doc.apply_override("run.sede=4");
  const auto e = error_of([&] { (void)read<RunConfig>(doc); });
  EXPECT_EQ(std::string(e.what()),
            "--set run.seed: error: run.seed: expected an unsigned integer, got a string\n"
            "--set run.sede: error: run.sede: unknown key 'sede' in [run]; did you mean 'seed'?");
}

TEST(Document, TablesCreatedByAnOverrideAreLocatedThere) {
  auto doc = Document::parse("[run]\nseed = 1\n", "o.toml");
  doc.apply_override("optimizer.actor.learning_rate=0.1");
  const auto e = error_of([&] { (void)read<RunConfig>(doc); });
  EXPECT_EQ(std::string(e.what()),
            "--set optimizer.actor.learning_rate: error: optimizer.actor.plugin: missing required "
            "key 'plugin' in [optimizer.actor]");
}

TEST(Document, OverrideErrorsComeAfterFileErrors) {
  auto doc = Document::parse("[run]\nname = 3\n", "o.toml");
  doc.apply_override("run.seed=-1");
  const auto e = error_of([&] { (void)read<RunConfig>(doc); });
  ASSERT_EQ(e.diagnostics().size(), 2u);
  EXPECT_EQ(e.diagnostics()[0].where, (SourceLocation{"o.toml", 2, 8}));
  EXPECT_EQ(e.diagnostics()[1].where.source, "--set run.seed");
  EXPECT_TRUE(e.diagnostics()[1].where.from_command_line());
}

TEST(Document, MalformedOverrides) {
  auto doc = Document::parse("[run]\nseed = 1\n", "o.toml");
  EXPECT_EQ(std::string(error_of([&] { doc.apply_override("run.seed"); }).what()),
            "--set run.seed: error: run.seed: expected key=value\n  hint: e.g. --set run.seed=3");
  EXPECT_EQ(error_of([&] { doc.apply_override("=3"); }).diagnostics()[0].message,
            "the key is missing");
  EXPECT_EQ(error_of([&] { doc.apply_override("run.seed="); }).diagnostics()[0].message,
            "the value is missing");
  EXPECT_EQ(error_of([&] { doc.apply_override("run..seed=1"); })
                .diagnostics()[0]
                .message.rfind("invalid key: ", 0),
            0u);
  EXPECT_EQ(error_of([&] { doc.apply_override("run.seed=[1, 2"); })
                .diagnostics()[0]
                .message.rfind("invalid value: ", 0),
            0u);
  const auto into_scalar = error_of([&] { doc.apply_override("run.seed.x=1"); });
  EXPECT_EQ(into_scalar.diagnostics()[0].str(),
            "--set run.seed.x: error: run.seed.x: cannot set a key inside 'run.seed', which is an "
            "integer in o.toml:2:8");
  // a failed override leaves the document unchanged
  EXPECT_EQ(read<RunConfig>(doc).run.seed, 1u);
  EXPECT_TRUE(doc.overrides().empty());
}

TEST(Document, ApplyOverridesReportsAllOfThem) {
  auto doc = Document::parse("", "o.toml");
  const std::vector<std::string> sets = {"a", "run.seed=2", "=1"};
  const auto e = error_of([&] { doc.apply_overrides(sets); });
  ASSERT_EQ(e.diagnostics().size(), 2u);
  EXPECT_EQ(e.diagnostics()[0].where.source, "--set a");
  EXPECT_EQ(e.diagnostics()[1].where.source, "--set ");
  EXPECT_EQ(read<RunConfig>(doc).run.seed, 2u);
}

TEST(Document, OverrideAfterReadingIsALogicError) {
  auto doc = Document::parse("[optimizer.actor]\nplugin = \"sgd\"\n", "o.toml");
  const auto c = read<RunConfig>(doc);
  EXPECT_THROW(doc.apply_override("run.seed=1"), std::logic_error);
}

}  // namespace
}  // namespace onsac::config::test
