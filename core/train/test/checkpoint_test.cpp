#include <onsac/train/checkpoint.hpp>

#include <onsac/test/scratch_dir.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <vector>

namespace onsac::train {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return onsac::test::scratch_root("onsac_ckpt_test") / name;
}

TEST(Checkpoint, RoundTripsSectionsBitExactly) {
  Checkpoint c;
  const std::vector<float> params = {1.5f, -0.0f, 3.25e-30f, 7.0f};
  c.put_array<float>("actor/params", params);
  c.put_value<std::uint64_t>("counters/env_steps", 123456789012345ull);
  c.put_value<double>("alpha", 1e-6);
  const fs::path f = scratch("a.ckpt");
  c.write(f);
  EXPECT_FALSE(fs::exists(f.string() + ".tmp"));

  const Checkpoint r = Checkpoint::read(f);
  std::vector<float> back(4);
  r.get_array<float>("actor/params", back);
  EXPECT_EQ(0, std::memcmp(back.data(), params.data(), sizeof(float) * 4));
  EXPECT_EQ(r.get_value<std::uint64_t>("counters/env_steps"), 123456789012345ull);
  EXPECT_EQ(r.get_value<double>("alpha"), 1e-6);
  EXPECT_EQ(r.names(), (std::vector<std::string>{"actor/params", "alpha", "counters/env_steps"}));
}

TEST(Checkpoint, MissingOrMisSizedSectionsAreErrors) {
  Checkpoint c;
  c.put_value<int>("x", 3);
  EXPECT_THROW(c.get("y"), CheckpointError);
  EXPECT_THROW(c.get_value<double>("x"), CheckpointError);
  std::vector<int> two(2);
  EXPECT_THROW(c.get_array<int>("x", two), CheckpointError);
}

TEST(Checkpoint, DamagedTruncatedOrForeignFilesAreRejected) {
  Checkpoint c;
  std::vector<double> big(1000, 2.0);
  c.put_array<double>("big", big);
  const fs::path f = scratch("b.ckpt");
  c.write(f);
  const auto size = fs::file_size(f);

  {  // flip one payload byte
    std::fstream io(f, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(size / 2));
    io.put('\x7f');
  }
  EXPECT_THROW(Checkpoint::read(f), CheckpointError);

  c.write(f);
  fs::resize_file(f, size - 100);
  try {
    Checkpoint::read(f);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos);
  }

  std::ofstream(f, std::ios::trunc) << "hello, not a checkpoint at all......";
  EXPECT_THROW(Checkpoint::read(f), CheckpointError);
  EXPECT_THROW(Checkpoint::read(scratch("does-not-exist")), CheckpointError);
}

TEST(Checkpoint, FailedWriteLeavesThePreviousCheckpointIntact) {
  Checkpoint good;
  good.put_value<int>("generation", 1);
  const fs::path f = scratch("c.ckpt");
  good.write(f);
  // A directory where the temporary file should go makes the write fail before the rename.
  fs::create_directories(f.string() + ".tmp");
  Checkpoint next;
  next.put_value<int>("generation", 2);
  EXPECT_THROW(next.write(f), CheckpointError);
  fs::remove_all(f.string() + ".tmp");
  EXPECT_EQ(Checkpoint::read(f).get_value<int>("generation"), 1);
}

TEST(Checkpoint, FullDiskIsReportedWithTheFix) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "/dev/full is not available on this system";
  // Writing to /dev/full fails with ENOSPC. The temporary name is <file>.tmp, so point a symlink
  // named like the temporary at /dev/full.
  const fs::path f = scratch("d.ckpt");
  fs::remove(f.string() + ".tmp");
  fs::create_symlink("/dev/full", f.string() + ".tmp");
  Checkpoint c;
  std::vector<char> payload(1 << 16, 'x');
  c.put_array<char>("payload", payload);
  try {
    c.write(f);
    FAIL() << "expected ENOSPC";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("disk is full"), std::string::npos) << e.what();
  }
  fs::remove(f.string() + ".tmp");
}

}  // namespace
}  // namespace onsac::train
