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

// One run of the probe with `arg`, waited for up to `limit`: whether it ended, its status, its
// output, and how long it ran.
struct ProbeRun {
  bool ended = false;
  int status = -1;
  std::string out;
  double seconds = 0;
};

ProbeRun RunProbe(const std::string& arg, std::chrono::seconds limit) {
  const std::string log =
      (fs::temp_directory_path() / ("dsr-watchdog" + arg + "-" + std::to_string(getpid()) + ".log")).string();
  ProcessGroup group;
  const auto started = std::chrono::steady_clock::now();
  group.Spawn("probe", {DSR_WATCHDOG_PROBE, arg}, log);
  ProbeRun run;
  run.ended = group.WaitAll(limit);
  run.status = group.at("probe").status;
  run.seconds = std::chrono::duration<double>(group.at("probe").ended_at - started).count();
  run.out = ReadFile(log);
  fs::remove(log);
  return run;
}

TEST(Watchdog, EndsAProcessWhoseMainThreadIsStuckWithStatusFiveAndOneLine) {
  const ProbeRun run = RunProbe("1000", std::chrono::seconds(30));
  ASSERT_TRUE(run.ended) << "the watchdog did not end the stuck process";
  EXPECT_EQ(run.status, 5) << run.out;
  EXPECT_NE(run.out.find("probe: stuck"), std::string::npos) << run.out;  // it was alive, then stuck
  EXPECT_NE(run.out.find("watchdog probe: the main thread has been stuck past its limit"), std::string::npos) << run.out;
  // Alive for 1 s, then a limit of 0.3 s; generous for a busy machine.
  EXPECT_GT(run.seconds, 1.0);
  EXPECT_LT(run.seconds, 10.0);
}

// The watchdog sleeps until the deadline it saw; a KeepAlive bringing it nearer wakes it.
TEST(Watchdog, SeesALimitBroughtNearerAtOnce) {
  const ProbeRun run = RunProbe("--nearer", std::chrono::seconds(30));
  ASSERT_TRUE(run.ended) << "the watchdog slept to its first limit of 60 s";
  EXPECT_EQ(run.status, 5) << run.out;
  EXPECT_NE(run.out.find("watchdog probe: the main thread has been stuck past its limit"), std::string::npos) << run.out;
}

// A main loop that waits long between its looks still notices SIGINT at once: the handler posts,
// the watchdog's thread wakes the loop.
TEST(Watchdog, AStopSignalWakesTheMainLoop) {
  const ProbeRun run = RunProbe("--signal", std::chrono::seconds(90));
  ASSERT_TRUE(run.ended);
  EXPECT_EQ(run.status, 0) << run.out;
  EXPECT_EQ(run.out, "probe: woken by SIGINT\n");
}

TEST(Watchdog, AnExceptionEscapingAThreadEndsTheProcessWithStatusSixAndOneLine) {
  const ProbeRun run = RunProbe("--throw", std::chrono::seconds(30));
  ASSERT_TRUE(run.ended);
  EXPECT_EQ(run.status, 6) << run.out;
  EXPECT_EQ(run.out, "dsr-watchdog-probe: fatal: an exception escaped one of its threads: "
                     "Interprocess mutex timeout when locking (probe)\n");
}

}  // namespace
}  // namespace dsr::test
