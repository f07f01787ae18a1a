#include <onsac/train/progress.hpp>

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <string>

namespace onsac::train {
namespace {

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(Progress::format_duration(12.4), "12s");
  EXPECT_EQ(Progress::format_duration(187), "3m07s");
  EXPECT_EQ(Progress::format_duration(3720), "1h02m");
  EXPECT_EQ(Progress::format_duration(-1), "?");
}

TEST(Progress, LineShowsStepsPercentRateAndEta) {
  Progress p(1000, false, stderr, 30);
  // 250 steps in 5 s = 50 steps/s; 750 to go = 15 s.
  const std::string l = p.line(250, "return 12.5", 5.0);
  EXPECT_EQ(l, "250/1000 steps ( 25.0%) | 50 steps/s | ETA 15s | return 12.5");
}

TEST(Progress, PlainOutputWritesWholeLinesAndFinishes) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress p(100, false, f, 0.0);
    p.update(10, "a");
    p.update(20, "b");
    p.finish("done");
  }
  std::rewind(f);
  char buf[512] = {0};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const std::string out(buf, n);
  EXPECT_NE(out.find("10/100 steps"), std::string::npos) << out;
  EXPECT_NE(out.find("20/100 steps"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << "no carriage returns off a terminal";
  EXPECT_EQ(out.substr(out.size() - 5), "done\n");
}

TEST(StopSignal, SigtermBecomesAFlagAndIsAcknowledgedAtOnce) {
  StopSignal stop;
  EXPECT_FALSE(stop.requested());
  ::testing::internal::CaptureStderr();
  std::raise(SIGTERM);
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(stop.requested());
  EXPECT_EQ(stop.signal_number(), SIGTERM);
  EXPECT_NE(said.find("stop requested (SIGTERM): the checkpoint is written when the current "
                      "iteration ends; send it again to stop at once without one"),
            std::string::npos)
      << said;
}

// A process started with SIGINT ignored (a background job of a script) keeps ignoring it.
TEST(StopSignal, AnIgnoredSignalStaysIgnored) {
  struct sigaction ign = {}, before = {}, during = {}, after = {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGINT, &ign, &before);
  {
    StopSignal stop;
    sigaction(SIGINT, nullptr, &during);
    std::raise(SIGINT);
    EXPECT_FALSE(stop.requested());
  }
  sigaction(SIGINT, nullptr, &after);
  sigaction(SIGINT, &before, nullptr);
  EXPECT_EQ(during.sa_handler, SIG_IGN);
  EXPECT_EQ(after.sa_handler, SIG_IGN);
}

}  // namespace
}  // namespace onsac::train
