// The monitor killed mid-run: by default the run goes on without it and ends normally, every
// process saying the monitor left; with --require-monitor it is a fault that stops the run. A
// monitor started mid-run records from the first step it has for every column and says which.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"
#include "process_test.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
using std::chrono::duration;
using std::chrono::seconds;

constexpr int kAgents = 9;

// Only the SIGKILLed monitor may leave segments (it cannot remove them): exactly those it held.
class MonitorFault : public ProcessTest {
 protected:
  MonitorFault() : ProcessTest("monitor-fault", SharedMemoryCheck::kOnlyWhatKilledHeld) {}
  // Starts the network with the test's own domain and run id.
  void Start(const std::string& steps, const std::vector<std::string>& more = {}) {
    common_ = {"--graph", "grid:3x3", "--steps", steps};
    common_.insert(common_.end(), more.begin(), more.end());
    NetworkStart start;
    start.readout = true;
    StartNetwork(kAgents, common_, start);
  }
  // Waits until records flow (the monitor's readout is in the band), then SIGKILLs the monitor.
  Time KillMonitorMidRun() { return KillMidRun("monitor"); }
  // Seconds from `since` until `text` is in `log` (polled), or -1.
  static double SecondsUntil(const std::string& log, const std::string& text, Time since) {
    if (!WaitForText(log, text, seconds(20))) return -1;
    return duration<double>(std::chrono::steady_clock::now() - since).count();
  }
  // A second monitor, started now ("monitor 2", monitor-2.log, run-2.csv, run-2.json).
  void SpawnSecondMonitor(const std::vector<std::string>& more) {
    std::vector<std::string> argv{DSR_MONITOR, "--quiet", "--csv", Path("run-2.csv"), "--metrics-json", Path("run-2.json")};
    argv.insert(argv.end(), more.begin(), more.end());
    const std::vector<std::string> common = WithRun(common_);
    argv.insert(argv.end(), common.begin(), common.end());
    group_.Spawn("monitor 2", argv, Path("monitor-2.log"));
  }
  // The second monitor says from which step its record is complete; its CSV holds exactly the
  // rows K..N of dsr-sim's, byte for byte, and its JSON says complete_from K, complete false.
  void ExpectSecondRecordEqualsTheSimulatorFrom(const std::string& steps) {
    const std::string log = ReadFile(Path("monitor-2.log"));
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, std::regex("record complete from step ([0-9]+)"))) << log;
    const long from = std::stol(m[1]);
    EXPECT_GT(from, 0);
    std::cout << "second monitor: record complete from step " << from << "\n";
    const std::string json = ReadFile(Path("run-2.json"));
    EXPECT_NE(json.find("\"complete\": false"), std::string::npos) << json;
    EXPECT_NE(json.find("\"complete_from\": " + std::to_string(from) + ","), std::string::npos) << json;
    const std::string reference = ReferenceCsv({"--graph", "grid:3x3", "--steps", steps}, "sim.csv");
    ASSERT_FALSE(reference.empty());
    const std::string expected = RowsFrom(reference, from);  // dsr-sim's header, then its rows from..N
    const std::string csv = ReadFile(Path("run-2.csv"));
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), std::stol(steps) - from + 2);
    EXPECT_TRUE(SameBytes(csv, expected)) << "the joined monitor's rows differ from dsr-sim's rows " << from << ".." << steps;
  }

  std::vector<std::string> common_;  // the options of every process, before RunOptions()
};

TEST_F(MonitorFault, AKilledMonitorLeavesTheRunGoingOnToANormalEnd) {
  Start("30000");
  const Time killed_at = KillMonitorMidRun();
  const double noticed_s = SecondsUntil(Path("source.log"), "the monitor lost", killed_at);
  ASSERT_TRUE(group_.WaitAll(seconds(120))) << "some process had to be killed\n" << AllLogs();
  double last_exit_s = 0;
  for (const Child& c : group_.children()) {
    if (c.name == "monitor") continue;
    EXPECT_EQ(c.status, 0) << c.name << "\n" << ReadFile(c.log);
    const std::string log = ReadFile(c.log);
    EXPECT_NE(log.find("the monitor lost (silent for 0.8 s)"), std::string::npos) << c.name << "\n" << log;
    EXPECT_NE(log.find("the run goes on without it"), std::string::npos) << c.name << "\n" << log;
    last_exit_s = std::max(last_exit_s, duration<double>(c.ended_at - killed_at).count());
  }
  EXPECT_NE(ReadFile(Path("source.log")).find("the monitor is gone: ending without it"), std::string::npos);
  // The source ends within a second of the last agent, not after a wait for the dead monitor.
  const double source_lag_s = duration<double>(ChildNamed("source").ended_at - ChildNamed("agent 9").ended_at).count();
  EXPECT_LT(source_lag_s, 3.0);
  std::cout << "the source noticed the monitor gone " << noticed_s << " s after the kill; the run ended "
            << last_exit_s << " s after it, the source " << source_lag_s << " s after agent 9\n";
  EXPECT_GT(noticed_s, 0);
}

TEST_F(MonitorFault, WithRequireMonitorAKilledMonitorStopsEveryProcessSoon) {
  Start("1000000", {"--require-monitor"});
  const Time killed_at = KillMonitorMidRun();
  ASSERT_TRUE(group_.WaitAll(seconds(30))) << "some process had to be killed\n" << AllLogs();
  double last_exit_s = 0;
  for (const Child& c : group_.children()) {
    if (c.name == "monitor") continue;
    EXPECT_NE(c.status, 0) << c.name << " exited 0 after the monitor was lost";
    last_exit_s = std::max(last_exit_s, duration<double>(c.ended_at - killed_at).count());
  }
  std::cout << "every process stopped within " << last_exit_s << " s of the monitor's kill\n";
  // Measured about 1.3 s; the bar is generous for a busy machine.
  EXPECT_LT(last_exit_s, 6.0) << "the network took too long to stop";
  // The first to notice names the monitor; the others may stop on its ABORT or its leaving first.
  EXPECT_NE(AllLogs().find("the monitor lost (silent for 0.8 s)"), std::string::npos) << AllLogs();
}

// A monitor restarted after the first was killed, with --join: a participant id of its own, since
// the killed monitor's ports stay dead to its peers until its lease (20 s) ends.
// Long enough that the run is still going when the restarted monitor has joined: without a
// monitor a grid:3x3 runs at up to 8000 steps/s, and 30000 steps once ended first.
constexpr const char* kRestartSteps = "100000";

TEST_F(MonitorFault, AMonitorRestartedAfterAKillRecordsTheRestOfTheRunExactly) {
  Start(kRestartSteps);
  const Time killed_at = KillMonitorMidRun();
  ASSERT_TRUE(WaitForText(Path("source.log"), "the monitor lost", seconds(20))) << ReadFile(Path("source.log"));
  SpawnSecondMonitor({"--join"});
  const double joined_s = SecondsUntil(Path("monitor-2.log"), "record complete from step", killed_at);
  ASSERT_TRUE(group_.WaitAll(seconds(120))) << "some process had to be killed\n" << AllLogs();
  for (const Child& c : group_.children()) {
    if (c.name == "monitor") continue;
    EXPECT_EQ(c.status, 0) << c.name << "\n" << ReadFile(c.log);
  }
  EXPECT_NE(ReadFile(Path("source.log")).find("source: a monitor joined after Zs["), std::string::npos)
      << ReadFile(Path("source.log"));
  std::cout << "the restarted monitor's record was complete " << joined_s << " s after the first was killed\n";
  ExpectSecondRecordEqualsTheSimulatorFrom(kRestartSteps);
}

// A second monitor beside the first (--join: a participant id of its own); both record to the end.
// The run is long enough (about 17 s at grid:3x3's 8700 steps/s) for the second to join it under
// way: at 30000 steps it ended before the second matched.
TEST_F(MonitorFault, ASecondMonitorBesideTheFirstRecordsFromWhereItJoined) {
  Start("150000");
  ASSERT_TRUE(WaitForText(Path("monitor.log"), "within 2%", seconds(60))) << ReadFile(Path("monitor.log"));
  SpawnSecondMonitor({"--join"});
  ASSERT_TRUE(group_.WaitAll(seconds(120))) << "some process had to be killed\n" << AllLogs();
  for (const Child& c : group_.children()) EXPECT_EQ(c.status, 0) << c.name << "\n" << ReadFile(c.log);
  EXPECT_NE(ReadFile(Path("monitor-2.log")).find("monitor: joining a run under way"), std::string::npos);
  EXPECT_NE(ReadFile(Path("monitor.log")).find("150000 steps recorded in full"), std::string::npos);
  ExpectSecondRecordEqualsTheSimulatorFrom("150000");
  EXPECT_TRUE(SharedMemoryLeft().empty()) << "/dev/shm entries left behind";
}

}  // namespace
}  // namespace dsr::test
