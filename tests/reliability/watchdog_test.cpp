// The last guards against a hang or a crash: a process whose main thread is stuck past its limit
// is ended by its watchdog, with status 5 and one line, not left hanging; one where an exception
// escapes a thread, with status 6 and one line, not a core dump.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "dsr/support/processes.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
namespace fs = std::filesystem;

TEST(Watchdog, EndsAProcessWhoseMainThreadIsStuckWithStatusFiveAndOneLine) {
  const std::string log = (fs::temp_directory_path() / ("dsr-watchdog-" + std::to_string(getpid()) + ".log")).string();
  ProcessGroup group;
  const auto started = std::chrono::steady_clock::now();
  group.Spawn("probe", {DSR_WATCHDOG_PROBE, "1000"}, log);
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30))) << "the watchdog did not end the stuck process";
  const double after_s = std::chrono::duration<double>(group.at("probe").ended_at - started).count();
  const std::string out = ReadFile(log);
  EXPECT_EQ(group.at("probe").status, 5) << out;
  EXPECT_NE(out.find("probe: stuck"), std::string::npos) << out;  // it was alive, then stuck
  EXPECT_NE(out.find("watchdog probe: the main thread has been stuck past its limit"), std::string::npos) << out;
  // Alive for 1 s, then a limit of 0.3 s; generous for a busy machine.
  EXPECT_GT(after_s, 1.0);
  EXPECT_LT(after_s, 10.0);
  fs::remove(log);
}

// The watchdog sleeps until the deadline it saw; a KeepAlive bringing it nearer wakes it.
TEST(Watchdog, SeesALimitBroughtNearerAtOnce) {
  const std::string log = (fs::temp_directory_path() / ("dsr-nearer-" + std::to_string(getpid()) + ".log")).string();
  ProcessGroup group;
  group.Spawn("probe", {DSR_WATCHDOG_PROBE, "--nearer"}, log);
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30))) << "the watchdog slept to its first limit of 60 s";
  const std::string out = ReadFile(log);
  EXPECT_EQ(group.at("probe").status, 5) << out;
  EXPECT_NE(out.find("watchdog probe: the main thread has been stuck past its limit"), std::string::npos) << out;
  fs::remove(log);
}

// A main loop that waits long between its looks still notices SIGINT at once: the handler posts,
// the watchdog's thread wakes the loop.
TEST(Watchdog, AStopSignalWakesTheMainLoop) {
  const std::string log = (fs::temp_directory_path() / ("dsr-stop-wake-" + std::to_string(getpid()) + ".log")).string();
  ProcessGroup group;
  group.Spawn("probe", {DSR_WATCHDOG_PROBE, "--signal"}, log);
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(90)));
  const std::string out = ReadFile(log);
  EXPECT_EQ(group.at("probe").status, 0) << out;
  EXPECT_EQ(out, "probe: woken by SIGINT\n");
  fs::remove(log);
}

TEST(Watchdog, AnExceptionEscapingAThreadEndsTheProcessWithStatusSixAndOneLine) {
  const std::string log = (fs::temp_directory_path() / ("dsr-terminate-" + std::to_string(getpid()) + ".log")).string();
  ProcessGroup group;
  group.Spawn("probe", {DSR_WATCHDOG_PROBE, "--throw"}, log);
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30)));
  const std::string out = ReadFile(log);
  EXPECT_EQ(group.at("probe").status, 6) << out;
  EXPECT_EQ(out, "dsr-watchdog-probe: fatal: an exception escaped one of its threads: "
                 "Interprocess mutex timeout when locking (probe)\n");
  fs::remove(log);
}

}  // namespace
}  // namespace dsr::test
