// The monitor killed mid-run: by default the run goes on without it and ends normally, every
// process saying the monitor left; with --require-monitor it is a fault that stops the run. A
// monitor started mid-run records from the first step it has for every column and says which.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
namespace fs = std::filesystem;
using std::chrono::duration;
using std::chrono::seconds;
using Time = std::chrono::steady_clock::time_point;

constexpr int kAgents = 9;

class MonitorFault : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dsr-monitor-fault-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    shm_before_ = SharedMemoryEntries();
  }
  void TearDown() override {
    group_.WaitAll(seconds(10));
    // Only the SIGKILLed monitor may leave segments (it cannot remove them): exactly those it held.
    for (const std::string& entry : SharedMemoryLeftBehind(shm_before_)) {
      EXPECT_TRUE(HeldByVictim(entry)) << "/dev/shm/" << entry << " left by a process that ended by itself";
      fs::remove(fs::path("/dev/shm") / entry);
    }
    if (!HasFailure()) fs::remove_all(dir_);
    else std::cerr << "logs kept in " << dir_ << "\n";
  }
  // Starts the network with its own domain and run id (from the pid, one per test).
  void Start(const std::string& steps, const std::vector<std::string>& more = {}) {
    const int test = ::testing::UnitTest::GetInstance()->current_test_info()->line() % 7;
    common_ = {"--graph", "grid:3x3", "--steps", steps, "--domain", std::to_string(1 + (getpid() + 31 * test) % 200),
               "--run-id", "monitor-fault-" + std::to_string(getpid()) + "-" + std::to_string(test)};
    common_.insert(common_.end(), more.begin(), more.end());
    SpawnNetwork(group_, {DSR_AGENT, DSR_SOURCE, DSR_MONITOR}, kAgents, common_, dir_.string(), true);
  }
  std::string Path(const std::string& f) const { return (dir_ / f).string(); }
  Child& ChildNamed(const std::string& name) {
    for (Child& c : group_.children())
      if (c.name == name) return c;
    throw std::out_of_range(name);
  }
  // Waits until records flow (the monitor's readout is in the band), then SIGKILLs the monitor.
  Time KillMonitorMidRun() {
    EXPECT_TRUE(WaitForText(Path("agent-1.log"), ": GO ", seconds(60))) << ReadFile(Path("agent-1.log"));
    EXPECT_TRUE(WaitForText(Path("monitor.log"), "within 2%", seconds(30))) << ReadFile(Path("monitor.log"));
    const pid_t pid = ChildNamed("monitor").pid;
    victim_shm_ = SharedMemoryHeldBy(pid);
    kill(pid, SIGKILL);
    return std::chrono::steady_clock::now();
  }
  bool HeldByVictim(const std::string& entry) const {
    auto held = [&](const std::string& e) { return std::binary_search(victim_shm_.begin(), victim_shm_.end(), e); };
    // A port's semaphore "sem.<port>_mutex" is open only while the port is used.
    const std::string sem = "sem.", mutex = "_mutex";
    if (entry.rfind(sem, 0) == 0 && entry.size() > sem.size() + mutex.size() &&
        entry.compare(entry.size() - mutex.size(), mutex.size(), mutex) == 0)
      return held(entry) || held(entry.substr(sem.size(), entry.size() - sem.size() - mutex.size()));
    return held(entry);
  }
  // Seconds from `since` until `text` is in `log` (polled), or -1.
  static double SecondsUntil(const std::string& log, const std::string& text, Time since) {
    if (!WaitForText(log, text, seconds(20))) return -1;
    return duration<double>(std::chrono::steady_clock::now() - since).count();
  }
  std::string AllLogs() {
    std::string all;
    for (const Child& c : group_.children()) all += "--- " + c.name + "\n" + ReadFile(c.log);
    return all;
  }
  // A second monitor, started now ("monitor 2", monitor-2.log, run-2.csv, run-2.json).
  void SpawnSecondMonitor(const std::vector<std::string>& more) {
    std::vector<std::string> argv{DSR_MONITOR, "--quiet", "--csv", Path("run-2.csv"), "--metrics-json", Path("run-2.json")};
    argv.insert(argv.end(), more.begin(), more.end());
    argv.insert(argv.end(), common_.begin(), common_.end());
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
    ProcessGroup sim;
    sim.Spawn("dsr-sim", {DSR_SIM, "--graph", "grid:3x3", "--steps", steps, "--csv", Path("sim.csv")}, Path("sim.log"));
    ASSERT_TRUE(sim.WaitAll(seconds(60)));
    ASSERT_EQ(sim.children().front().status, 0) << ReadFile(Path("sim.log"));
    // dsr-sim's header, then its rows from..N.
    std::istringstream reference(ReadFile(Path("sim.csv")));
    std::string line, expected;
    for (long row = -1; std::getline(reference, line); ++row)
      if (row < 0 || row >= from) expected += line + "\n";
    const std::string csv = ReadFile(Path("run-2.csv"));
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), std::stol(steps) - from + 2);
    EXPECT_TRUE(csv == expected) << "the joined monitor's rows differ from dsr-sim's rows " << from << ".." << steps;
  }

  fs::path dir_;
  std::vector<std::string> shm_before_, common_, victim_shm_;
  ProcessGroup group_;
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
TEST_F(MonitorFault, AMonitorRestartedAfterAKillRecordsTheRestOfTheRunExactly) {
  Start("30000");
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
  ExpectSecondRecordEqualsTheSimulatorFrom("30000");
}

// A second monitor beside the first (--join: a participant id of its own); both record to the end.
TEST_F(MonitorFault, ASecondMonitorBesideTheFirstRecordsFromWhereItJoined) {
  Start("30000");
  ASSERT_TRUE(WaitForText(Path("monitor.log"), "within 2%", seconds(60))) << ReadFile(Path("monitor.log"));
  SpawnSecondMonitor({"--join"});
  ASSERT_TRUE(group_.WaitAll(seconds(120))) << "some process had to be killed\n" << AllLogs();
  for (const Child& c : group_.children()) EXPECT_EQ(c.status, 0) << c.name << "\n" << ReadFile(c.log);
  EXPECT_NE(ReadFile(Path("monitor-2.log")).find("monitor: joining a run under way"), std::string::npos);
  EXPECT_NE(ReadFile(Path("monitor.log")).find("30000 steps recorded in full"), std::string::npos);
  ExpectSecondRecordEqualsTheSimulatorFrom("30000");
  EXPECT_TRUE(SharedMemoryLeftBehind(shm_before_).empty()) << "/dev/shm entries left behind";
}

}  // namespace
}  // namespace dsr::test
