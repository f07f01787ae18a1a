#include <onsac/optimizer.hpp>
#include <onsac/plugin_host/registry.hpp>

#include <gtest/gtest.h>

#include <elf.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace onsac::host {
namespace {
namespace fs = std::filesystem;

const fs::path kRoot = ONSAC_TEST_PLUGIN_ROOT;

const Rejection* rejection_of(const PluginRegistry& r, const std::string& filename) {
  for (const auto& x : r.rejected())
    if (x.file.filename() == filename) return &x;
  return nullptr;
}

onsac_param_value value(const char* name, double x) {
  return onsac_param_value{name, ONSAC_PARAM_FLOAT, x, 0, nullptr};
}
onsac_param_value flag(const char* name, bool b) {
  return onsac_param_value{name, ONSAC_PARAM_BOOL, b ? 1.0 : 0.0, 0, nullptr};
}

TEST(PluginRegistry, MixedDirectoryKeepsTheGoodPluginAndExplainsTheOthers) {
  PluginRegistry reg({{kRoot / "mixed", "test"}});
  ASSERT_EQ(reg.plugins().size(), 1u);
  const PluginDescriptor& d = reg.plugins()[0];
  EXPECT_EQ(d.name, "fixture-sgd");
  EXPECT_EQ(d.kind, static_cast<uint32_t>(ONSAC_PLUGIN_OPTIMIZER));
  EXPECT_EQ(d.version, "0.3.1");
  EXPECT_EQ(d.capabilities, (std::vector<std::string>{"flat", "test"}));
  ASSERT_EQ(d.params.size(), 2u);
  EXPECT_STREQ(d.params[0].name, "learning_rate");

  ASSERT_EQ(reg.rejected().size(), 3u);
  const Rejection* abi = rejection_of(reg, "onsac_fixture_abi_mismatch.so");
  ASSERT_NE(abi, nullptr);
  EXPECT_NE(abi->reason.find("plugin ABI version mismatch"), std::string::npos) << abi->reason;
  EXPECT_NE(abi->reason.find("version " + std::to_string(ONSAC_PLUGIN_ABI_VERSION + 1)),
            std::string::npos)
      << abi->reason;
  EXPECT_NE(abi->reason.find("speaks version " + std::to_string(ONSAC_PLUGIN_ABI_VERSION)),
            std::string::npos)
      << abi->reason;

  const Rejection* lib = rejection_of(reg, "onsac_fixture_not_a_plugin.so");
  ASSERT_NE(lib, nullptr);
  EXPECT_NE(lib->reason.find("exports no 'onsac_plugin_entry'"), std::string::npos) << lib->reason;
  EXPECT_TRUE(lib->not_a_plugin);
  // Refused from its symbol table: it was never loaded (its constructor would have left a mark).
  EXPECT_EQ(std::getenv("ONSAC_FIXTURE_NOT_A_PLUGIN_LOADED"), nullptr);

  const Rejection* garbage = rejection_of(reg, "garbage.so");
  ASSERT_NE(garbage, nullptr);
  EXPECT_NE(garbage->reason.find("cannot be loaded"), std::string::npos) << garbage->reason;
}

TEST(PluginRegistry, CompilerLayoutAndParameterMismatchesAreRefused) {
  PluginRegistry reg({{kRoot / "bad", "test"}});
  EXPECT_TRUE(reg.plugins().empty());
  const Rejection* compiler = rejection_of(reg, "onsac_fixture_tampered_2.so");
  ASSERT_NE(compiler, nullptr);
  EXPECT_NE(compiler->reason.find("compiler mismatch"), std::string::npos);
  EXPECT_NE(compiler->reason.find("gcc 4.8.5"), std::string::npos);
  EXPECT_NE(compiler->reason.find(ONSAC_COMPILER_ID), std::string::npos);

  const Rejection* layout = rejection_of(reg, "onsac_fixture_tampered_3.so");
  ASSERT_NE(layout, nullptr);
  EXPECT_NE(layout->reason.find("layout mismatch of onsac::Optimizer"), std::string::npos);
  const std::string host_size = std::to_string(sizeof(onsac::Optimizer)) + " bytes";
  const std::string plugin_size = std::to_string(sizeof(onsac::Optimizer) + 8) + " bytes";
  EXPECT_NE(layout->reason.find("plugin " + plugin_size), std::string::npos) << layout->reason;
  EXPECT_NE(layout->reason.find("host " + host_size), std::string::npos) << layout->reason;

  const Rejection* params = rejection_of(reg, "onsac_fixture_tampered_4.so");
  ASSERT_NE(params, nullptr);
  EXPECT_NE(params->reason.find("outside its own range"), std::string::npos) << params->reason;
}

TEST(PluginRegistry, FirstInSearchOrderWinsAndLaterOnesAreShadowed) {
  PluginRegistry reg({{kRoot / "shadow", "first"}, {kRoot / "mixed", "second"}});
  const PluginDescriptor& d = reg.find(ONSAC_PLUGIN_OPTIMIZER, "fixture-sgd");
  EXPECT_EQ(d.file.parent_path().filename(), "shadow");
  const Rejection* shadowed = rejection_of(reg, "onsac_fixture_good.so");
  ASSERT_NE(shadowed, nullptr);
  EXPECT_NE(shadowed->reason.find("shadowed"), std::string::npos);
}

TEST(PluginRegistry, UnknownNameGivesSuggestionAndSearchPath) {
  PluginRegistry reg({{kRoot / "mixed", "test"}});
  try {
    reg.find(ONSAC_PLUGIN_OPTIMIZER, "fixture-sdg");
    FAIL() << "expected PluginError";
  } catch (const PluginError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no optimizer plugin named 'fixture-sdg'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'fixture-sgd'?"), std::string::npos) << msg;
    EXPECT_NE(msg.find((kRoot / "mixed").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("ONSAC_PLUGIN_PATH"), std::string::npos) << msg;
  }
  EXPECT_THROW(reg.find(ONSAC_PLUGIN_ENVIRONMENT, "fixture-sgd"), PluginError);
}

TEST(PluginRegistry, CreatedObjectWorksAndOutlivesTheRegistry) {
  std::shared_ptr<Optimizer> opt;
  {
    PluginRegistry reg({{kRoot / "mixed", "test"}});
    const auto& d = reg.find(ONSAC_PLUGIN_OPTIMIZER, "fixture-sgd");
    const onsac_param_value params[] = {value("learning_rate", 0.5), flag("fail", false)};
    onsac_create_request req{params, 2, 3, nullptr};
    opt = create<Optimizer>(d, req);
  }  // registry gone; the object's deleter still holds the library
  ASSERT_EQ(opt->size(), 3u);
  float p[3] = {1.0f, 2.0f, 3.0f};
  const float g[3] = {1.0f, -2.0f, 0.0f};
  opt->step(p, g);
  EXPECT_FLOAT_EQ(p[0], 0.5f);
  EXPECT_FLOAT_EQ(p[1], 3.0f);
  EXPECT_FLOAT_EQ(p[2], 3.0f);
  EXPECT_EQ(opt->step_count(), 1u);
  EXPECT_DOUBLE_EQ(opt->learning_rate(), 0.5);
  opt.reset();  // runs the plugin's destroy() while the library is mapped
}

TEST(PluginRegistry, FactoryErrorsAndWrongKindAreReportedNotThrownAcross) {
  PluginRegistry reg({{kRoot / "mixed", "test"}});
  const auto& d = reg.find(ONSAC_PLUGIN_OPTIMIZER, "fixture-sgd");
  const onsac_param_value params[] = {value("learning_rate", 0.5), flag("fail", true)};
  onsac_create_request req{params, 2, 3, nullptr};
  try {
    create<Optimizer>(d, req);
    FAIL() << "expected PluginError";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("asked to fail"), std::string::npos) << e.what();
  }
  EXPECT_THROW(create<Physics>(d, req), PluginError);
}

TEST(PluginRegistry, InspectSingleFileAndDirectFileEntriesInThePath) {
  const PluginDescriptor d = inspect(ONSAC_TEST_GOOD_PLUGIN);
  EXPECT_EQ(d.name, "fixture-sgd");
  PluginRegistry reg({{fs::path(ONSAC_TEST_GOOD_PLUGIN), "config"}});
  EXPECT_EQ(reg.plugins().size(), 1u);
  EXPECT_THROW(inspect(kRoot / "mixed" / "garbage.so"), PluginError);
}

// A truncated copy of a good plugin (an interrupted copy or download) is refused by name before
// dlopen, which would map past the file's end and die of SIGBUS; likewise at any cut.
TEST(PluginRegistry, TruncatedLibraryIsRefusedByNameNotLoaded) {
  const fs::path dir = fs::path(::testing::TempDir()) / "onsac_truncated_plugins";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream in(ONSAC_TEST_GOOD_PLUGIN, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 4096u);
  for (const double cut : {0.1, 0.25, 0.5, 0.75, 0.99}) {
    const fs::path f = dir / ("cut" + std::to_string(static_cast<int>(cut * 100)) + ".so");
    std::ofstream(f, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(static_cast<double>(bytes.size()) * cut));
  }
  {  // a copy without section headers, cut inside its loadable segments (a debug build's file
     // is mostly debug sections past them): only the segments can tell
    Elf64_Ehdr eh;
    std::memcpy(&eh, bytes.data(), sizeof eh);
    std::uint64_t load_end = 0;
    for (int i = 0; i < eh.e_phnum; ++i) {
      Elf64_Phdr ph;
      std::memcpy(&ph, bytes.data() + eh.e_phoff + static_cast<std::size_t>(i) * sizeof ph,
                  sizeof ph);
      if (ph.p_type == PT_LOAD) load_end = std::max(load_end, ph.p_offset + ph.p_filesz);
    }
    ASSERT_GT(load_end, 8192u);
    std::string cut = bytes.substr(0, static_cast<std::size_t>(load_end / 2));
    eh.e_shoff = 0;
    eh.e_shnum = 0;
    eh.e_shstrndx = 0;
    std::memcpy(cut.data(), &eh, sizeof eh);
    std::ofstream(dir / "noshdr.so", std::ios::binary) << cut;
  }
  PluginRegistry reg({{dir, "config"}});
  EXPECT_TRUE(reg.plugins().empty());
  ASSERT_EQ(reg.rejected().size(), 6u);
  for (const Rejection& r : reg.rejected()) {
    EXPECT_NE(r.reason.find("truncated"), std::string::npos) << r.file << ": " << r.reason;
    EXPECT_NE(r.reason.find("the file has "), std::string::npos) << r.reason;
    EXPECT_EQ(r.origin, "config");
    EXPECT_FALSE(r.shadowed);
    EXPECT_FALSE(r.not_a_plugin);
  }
  const Rejection* noshdr = rejection_of(reg, "noshdr.so");
  ASSERT_NE(noshdr, nullptr);
  EXPECT_NE(noshdr->reason.find("loadable segment"), std::string::npos) << noshdr->reason;
  fs::remove_all(dir);
}

// A section table that lies (a .dynsym size of 2^62) is not trusted: no giant allocation, and
// the loader, which reads the program headers, decides (this copy is a good plugin).
TEST(PluginRegistry, ACorruptSectionTableIsNotTrusted) {
  const fs::path dir = fs::path(::testing::TempDir()) / "onsac_corrupt_sections";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream in(ONSAC_TEST_GOOD_PLUGIN, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Elf64_Ehdr eh;
  std::memcpy(&eh, bytes.data(), sizeof eh);
  bool patched = false;
  for (int i = 0; i < eh.e_shnum; ++i) {
    Elf64_Shdr sh;
    const std::size_t at = eh.e_shoff + static_cast<std::size_t>(i) * sizeof sh;
    std::memcpy(&sh, bytes.data() + at, sizeof sh);
    if (sh.sh_type != SHT_DYNSYM) continue;
    sh.sh_size = std::uint64_t{1} << 62;
    std::memcpy(bytes.data() + at, &sh, sizeof sh);
    patched = true;
  }
  ASSERT_TRUE(patched);
  std::ofstream(dir / "lying.so", std::ios::binary) << bytes;
  PluginRegistry reg({{dir, "config"}});
  ASSERT_EQ(reg.plugins().size(), 1u) << (reg.rejected().empty() ? "" : reg.rejected()[0].reason);
  EXPECT_EQ(reg.plugins()[0].name, "fixture-sgd");
  fs::remove_all(dir);
}

// An entry function that throws (anything) is that file's rejection; the scan goes on.
TEST(PluginRegistry, ThrowingEntryFunctionIsARejectionNotACrash) {
  PluginRegistry reg({{kRoot / "throwing", "ONSAC_PLUGIN_PATH"}, {kRoot / "mixed", "test"}});
  EXPECT_NE(reg.try_find(ONSAC_PLUGIN_OPTIMIZER, "fixture-sgd"), nullptr);
  const Rejection* std_ex = rejection_of(reg, "onsac_fixture_tampered_5.so");
  ASSERT_NE(std_ex, nullptr);
  EXPECT_NE(std_ex->reason.find("onsac_plugin_entry threw: the fixture's entry refuses"),
            std::string::npos)
      << std_ex->reason;
  EXPECT_EQ(std_ex->origin, "ONSAC_PLUGIN_PATH");
  const Rejection* other = rejection_of(reg, "onsac_fixture_tampered_6.so");
  ASSERT_NE(other, nullptr);
  EXPECT_NE(other->reason.find("threw a non-standard exception"), std::string::npos)
      << other->reason;
}

TEST(SearchPath, OrderIsConfigThenEnvironmentThenBuildThenInstall) {
  ASSERT_EQ(setenv("ONSAC_PLUGIN_PATH", "/tmp/a:/tmp/b", 1), 0);
  const std::vector<fs::path> from_config = {"/cfg"};
  const auto dirs = search_path(from_config);
  unsetenv("ONSAC_PLUGIN_PATH");
  ASSERT_EQ(dirs.size(), 5u);
  EXPECT_EQ(dirs[0].path, "/cfg");
  EXPECT_EQ(dirs[0].origin, "config");
  EXPECT_EQ(dirs[1].path, "/tmp/a");
  EXPECT_EQ(dirs[2].path, "/tmp/b");
  EXPECT_EQ(dirs[1].origin, "ONSAC_PLUGIN_PATH");
  EXPECT_EQ(dirs[3].origin, "build tree");
  EXPECT_EQ(dirs[3].path.filename(), "plugins");
  EXPECT_EQ(dirs[4].origin, "install tree");
}

}  // namespace
}  // namespace onsac::host
