// Faults: a process killed with SIGKILL mid-run is named by its neighbours, everyone stops with a
// non-zero status, and the monitor keeps every complete step, marked incomplete.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
namespace fs = std::filesystem;
using std::chrono::milliseconds;
using std::chrono::seconds;

class Fault : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dsr-fault-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    shm_before_ = SharedMemoryEntries();
    common_ = {"--graph", "grid:3x3", "--steps", "1000000", "--domain", std::to_string(1 + getpid() % 200),
               "--run-id", "fault-" + std::to_string(getpid())};
    SpawnNetwork(group_, {DSR_AGENT, DSR_SOURCE, DSR_MONITOR}, 9, common_, dir_.string(), true);
  }
  void TearDown() override {
    group_.WaitAll(seconds(10));
    // A SIGKILLed process cannot remove its shared memory: remove what this run left, never a
    // segment that a live process (of a run beside this test) still maps or holds open.
    for (const std::string& entry : SharedMemoryLeftBehind(shm_before_)) fs::remove(fs::path("/dev/shm") / entry);
    EXPECT_EQ(SharedMemoryLeftBehind(shm_before_), std::vector<std::string>{});
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Path(const std::string& f) const { return (dir_ / f).string(); }
  Child& ChildNamed(const std::string& name) {
    for (Child& c : group_.children())
      if (c.name == name) return c;
    throw std::out_of_range(name);
  }
  // Kills `victim` once the run is under way; returns when it was killed.
  std::chrono::steady_clock::time_point KillMidRun(const std::string& victim) {
    EXPECT_TRUE(WaitForText(Path("agent-1.log"), ": GO ", seconds(60))) << ReadFile(Path("agent-1.log"));
    // The monitor's readout says so once the network is in the band: records are flowing.
    EXPECT_TRUE(WaitForText(Path("monitor.log"), "within 2%", seconds(30))) << ReadFile(Path("monitor.log"));
    kill(ChildNamed(victim).pid, SIGKILL);
    return std::chrono::steady_clock::now();
  }

  fs::path dir_;
  std::vector<std::string> shm_before_, common_;
  ProcessGroup group_;
};

TEST_F(Fault, AKilledAgentIsNamedAndEveryProcessStopsSoonWithTheCompleteStepsKept) {
  const auto killed_at = KillMidRun("agent 5");
  ASSERT_TRUE(group_.WaitAll(seconds(30))) << "some process had to be killed";
  std::string messages;
  double last_exit_s = 0;
  for (const Child& c : group_.children()) {
    if (c.name == "agent 5") continue;
    EXPECT_NE(c.status, 0) << c.name << " exited 0 after a fault";
    last_exit_s = std::max(last_exit_s, std::chrono::duration<double>(c.ended_at - killed_at).count());
    messages += ReadFile(c.log);
  }
  // The real figure goes to the README (printed here); the bar is generous for a busy CI.
  std::cout << "measured: every process ended " << last_exit_s << " s after agent 5 was killed\n";
  EXPECT_LT(last_exit_s, 6.0) << "the network took too long to stop";
  EXPECT_NE(messages.find("agent 5 lost"), std::string::npos) << messages;
  const std::string json = ReadFile(Path("run.json"));
  EXPECT_NE(json.find("\"complete\": false"), std::string::npos) << json;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(json, m, std::regex("\"complete_through\": (-?[0-9]+)"))) << json;
  const long through = std::stol(m[1]);
  EXPECT_GE(through, 1);
  const std::string csv = ReadFile(Path("run.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), through + 2) << "header plus rows 0..complete_through";
}

TEST_F(Fault, AKilledSourceIsNamedByItsPinnedAgentAndEveryProcessStopsSoon) {
  const auto killed_at = KillMidRun("source");
  ASSERT_TRUE(group_.WaitAll(seconds(30)));
  EXPECT_NE(ReadFile(Path("agent-9.log")).find("the source lost"), std::string::npos)
      << ReadFile(Path("agent-9.log"));
  double last_exit_s = 0;
  for (const Child& c : group_.children()) {
    if (c.name == "source") continue;
    EXPECT_NE(c.status, 0) << c.name;
    last_exit_s = std::max(last_exit_s, std::chrono::duration<double>(c.ended_at - killed_at).count());
  }
  // Without the source (also the discovery server) the stop travels by "leaving" samples.
  std::cout << "measured: every process ended " << last_exit_s << " s after the source was killed\n";
  EXPECT_LT(last_exit_s, 6.0);
  EXPECT_NE(ReadFile(Path("run.json")).find("\"complete\": false"), std::string::npos);
}

}  // namespace
}  // namespace dsr::test
