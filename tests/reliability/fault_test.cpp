// Faults: a process killed with SIGKILL mid-run is named by its neighbours, everyone stops with a
// non-zero status, and the monitor keeps every complete step, marked incomplete.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"
#include "killed_network.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
using std::chrono::seconds;

class Fault : public KilledNetwork {
 protected:
  Fault() : KilledNetwork("fault", "1000000") {}
  void SetUp() override {
    KilledNetwork::SetUp();
    Start();
  }
};

TEST_F(Fault, AKilledAgentIsNamedAndEveryProcessStopsSoonWithTheCompleteStepsKept) {
  const auto killed_at = KillMidRun("agent 5");
  ASSERT_TRUE(group_.WaitAll(seconds(30))) << "some process had to be killed";
  const Survivors others = ExpectTheOthersStopped("agent 5", killed_at);
  // The real figure goes to the README (printed here); the bar is generous for a busy CI.
  std::cout << "measured: every process ended " << others.last_exit_s << " s after agent 5 was killed\n";
  EXPECT_LT(others.last_exit_s, 6.0) << "the network took too long to stop";
  EXPECT_NE(others.logs.find("agent 5 lost"), std::string::npos) << others.logs;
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
  const Survivors others = ExpectTheOthersStopped("source", killed_at);
  // Without the source (also the discovery server) the stop travels by "leaving" samples.
  std::cout << "measured: every process ended " << others.last_exit_s << " s after the source was killed\n";
  EXPECT_LT(others.last_exit_s, 6.0);
  EXPECT_NE(ReadFile(Path("run.json")).find("\"complete\": false"), std::string::npos);
}

// Real time: nobody waits for a neighbour, so nobody stalls on a dead one; the clock itself
// watches for silent peers (before, the run ended only at the monitor's 10 s record timeout,
// 20 s after the kill).
class RealTimeFault : public KilledNetwork {
 protected:
  RealTimeFault() : KilledNetwork("rtfault", "1000000") {}
  void SetUp() override {
    KilledNetwork::SetUp();
    Start({"--mode", "realtime", "--dt", "0.001"});
  }
};

TEST_F(RealTimeFault, AKilledAgentIsNamedAndEveryProcessStopsSoon) {
  const auto killed_at = KillMidRun("agent 5");
  ASSERT_TRUE(group_.WaitAll(seconds(30))) << "some process had to be killed";
  const Survivors others = ExpectTheOthersStopped("agent 5", killed_at);
  std::cout << "measured: every process ended " << others.last_exit_s << " s after agent 5 was killed (real time)\n";
  EXPECT_LT(others.last_exit_s, 6.0) << "the network took too long to stop";
  // By a neighbour that heard it go silent (the others may hear that neighbour leave first).
  EXPECT_NE(others.logs.find("agent 5 lost (silent"), std::string::npos) << others.logs;
  EXPECT_NE(ReadFile(Path("run.json")).find("\"complete\": false"), std::string::npos);
}

}  // namespace
}  // namespace dsr::test
