// --on-fault wait: an agent SIGKILLed mid-run pauses the network; `dsr-agent --resume` started
// again takes its place from the state its listeners hold, and the run ends bit-identical to
// dsr-sim. Without a resume the pause ends after --wait-timeout, like --on-fault stop.
#include <gtest/gtest.h>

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

constexpr const char* kSteps = "30000";  // long enough to be killed mid-run on a fast machine

class FaultWait : public KilledNetwork {
 protected:
  FaultWait() : KilledNetwork("wait", kSteps) {}
  void SetUp() override {
    KilledNetwork::SetUp();
    common_.insert(common_.end(), {"--on-fault", "wait"});
  }
  Child& Resume(int id, const std::string& log, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv{DSR_AGENT, "--id", std::to_string(id), "--resume"};
    const std::vector<std::string> common = WithRun(common_);
    argv.insert(argv.end(), common.begin(), common.end());
    argv.insert(argv.end(), extra.begin(), extra.end());
    return group_.Spawn("resumed agent " + std::to_string(id), argv, Path(log));
  }
  /// Kills agent 5 mid-run, resumes it, and checks the run ends bit-identical.
  void ResumeAgent5();
  std::vector<std::string> scenario_extra_;  // besides the graph and the steps, for dsr-sim too
};

double SecondsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The same with the hubs in blocks of 4 agents (protocol::ParticipantLayout): agent 5 is in the
// second, whose participants of the source and the monitor pause and resume it.
class FaultWaitInBlocks : public FaultWait {
 protected:
  void SetUp() override {
    FaultWait::SetUp();
    common_.insert(common_.end(), {"--agents-per-hub", "4"});
  }
};

TEST_F(FaultWait, AKilledAgentResumedFromWhatItsListenersHoldFinishesBitIdentical) { ResumeAgent5(); }

// --beta adaptive: the resumed agent takes the schedule from the source's last verdict, its
// first (short) window's summary is dropped with the beta kept, and the run still ends
// bit-identical to dsr-sim --beta adaptive.
class FaultWaitAdaptive : public FaultWait {
 protected:
  void SetUp() override {
    FaultWait::SetUp();
    scenario_extra_ = {"--beta", "adaptive"};
    common_.insert(common_.end(), scenario_extra_.begin(), scenario_extra_.end());
  }
};

TEST_F(FaultWaitAdaptive, AKilledAgentResumedFinishesBitIdenticalToTheAdaptiveSimulation) { ResumeAgent5(); }

TEST_F(FaultWaitInBlocks, AKilledAgentOfAnotherBlockResumedFinishesBitIdentical) { ResumeAgent5(); }

void FaultWait::ResumeAgent5() {
  Start();
  // A --resume for an agent that is alive is refused: the run is not paused for it. The refusal
  // comes once its endpoints have matched; 2 s was not always enough for that beside a unit-test
  // run on 2 cores (agent 6 had not matched its state writer yet). It starts once agent 3 holds
  // its participant: started before it, the resume took agent 3's ports and agent 3 a spare id,
  // which its neighbours' graph discovery never reached, and the start barrier was never met.
  ASSERT_TRUE(WaitForText(Path("agent-3.log"), "DDS entities created", seconds(30))) << ReadFile(Path("agent-3.log"));
  Child& early = Resume(3, "early-resume.log", {"--ready-timeout", "6"});
  const auto killed_at = KillMidRun("agent 5");
  ASSERT_TRUE(WaitForText(Path("monitor.log"), "monitor: run paused at step", seconds(20))) << ReadFile(Path("monitor.log"));
  const auto paused_at = std::chrono::steady_clock::now();
  Resume(5, "resumed-5.log");
  ASSERT_TRUE(group_.WaitAll(seconds(120))) << "some process had to be killed";
  const auto ended_at = std::chrono::steady_clock::now();

  EXPECT_EQ(early.status, 2) << ReadFile(early.log);
  EXPECT_NE(ReadFile(early.log).find("is not paused for agent 3"), std::string::npos) << ReadFile(early.log);
  for (const Child& c : group_.children()) {
    if (c.name == "agent 5" || &c == &early) continue;
    EXPECT_EQ(c.status, 0) << c.name << ": " << ReadFile(c.log);
  }
  const std::string source = ReadFile(Path("source.log"));
  EXPECT_TRUE(std::regex_search(source, std::regex("source: pausing the run \\(pause 1\\): agent [0-9]+: agent 5 lost")))
      << source;
  EXPECT_NE(source.find("source: agent 5 resumed as process"), std::string::npos) << source;
  const std::string resumed = ReadFile(Path("resumed-5.log"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(resumed, m, std::regex("agent 5: resumed at step ([0-9]+) \\(pause 1\\), ([0-9.e-]+) s")))
      << resumed;
  EXPECT_GT(std::stol(m[1]), 0);
  const std::string resumed_after = m[2];
  EXPECT_NE(ReadFile(Path("agent-2.log")).find("agent 5 resumed; going on"), std::string::npos);
  const std::string json = ReadFile(Path("run.json"));
  EXPECT_NE(json.find("\"complete\": true"), std::string::npos) << json;

  // The whole trajectory, the steps before the fault, those that died with agent 5's unsent
  // record batch and those after, bit for bit.
  std::vector<std::string> scenario{"--graph", "grid:3x3", "--steps", kSteps};
  scenario.insert(scenario.end(), scenario_extra_.begin(), scenario_extra_.end());
  const std::string reference = ReferenceCsv(scenario, "sim.csv");
  ASSERT_FALSE(reference.empty());
  EXPECT_TRUE(SameBytes(ReadFile(Path("run.csv")), reference)) << "the resumed run differs from dsr-sim";
  std::cout << "measured: paused " << SecondsBetween(killed_at, paused_at) << " s after agent 5 was killed; the "
            << "resumed agent ran again " << resumed_after << " s after its start; the run ended "
            << SecondsBetween(paused_at, ended_at) << " s after that start\n";
}

TEST_F(FaultWait, WithoutAResumeThePauseEndsAfterTheWaitTimeoutWithTheStepsKept) {
  Start({"--wait-timeout", "2"});
  const auto killed_at = KillMidRun("agent 5");
  ASSERT_TRUE(group_.WaitAll(seconds(60))) << "some process had to be killed";
  const Survivors others = ExpectTheOthersStopped("agent 5", killed_at);
  std::cout << "measured: every process ended " << others.last_exit_s
            << " s after agent 5 was killed (--wait-timeout 2)\n";
  EXPECT_LT(others.last_exit_s, 12.0);
  const std::string source = ReadFile(Path("source.log"));
  EXPECT_NE(source.find("it did not resume within 2 s (--wait-timeout)"), std::string::npos) << source;
  const std::string json = ReadFile(Path("run.json"));
  EXPECT_NE(json.find("\"complete\": false"), std::string::npos) << json;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(json, m, std::regex("\"complete_through\": (-?[0-9]+)"))) << json;
  const long through = std::stol(m[1]);
  EXPECT_GE(through, 1);
  const std::string csv = ReadFile(Path("run.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), through + 2) << "header plus rows 0..complete_through";
}

TEST_F(FaultWait, AKilledSourceStillStopsTheRun) {
  Start();
  const auto killed_at = KillMidRun("source");
  ASSERT_TRUE(group_.WaitAll(seconds(60)));
  const Survivors others = ExpectTheOthersStopped("source", killed_at);
  std::cout << "measured: every process ended " << others.last_exit_s << " s after the source was killed\n";
  EXPECT_LT(others.last_exit_s, 6.0);
  EXPECT_NE(ReadFile(Path("agent-9.log")).find("the source lost"), std::string::npos) << ReadFile(Path("agent-9.log"));
  EXPECT_NE(ReadFile(Path("run.json")).find("\"complete\": false"), std::string::npos);
}

// No network: each program refuses its options before any DDS work.
class FaultWaitOptions : public ProcessTest {
 protected:
  FaultWaitOptions() : ProcessTest("wait-options") {}
};

TEST_F(FaultWaitOptions, ResumeNeedsWaitAndWaitNeedsLockstep) {
  ProcessGroup group;
  const std::string log1 = Path("resume-alone.log"), log2 = Path("realtime-wait.log");
  group.Spawn("resume alone", {DSR_AGENT, "--id", "1", "--resume"}, log1);
  group.Spawn("realtime wait", {DSR_AGENT, "--id", "1", "--on-fault", "wait", "--mode", "realtime"}, log2);
  ASSERT_TRUE(group.WaitAll(seconds(30)));
  EXPECT_EQ(group.at("resume alone").status, 2);
  EXPECT_NE(ReadFile(log1).find("--resume: needs --on-fault wait"), std::string::npos) << ReadFile(log1);
  EXPECT_EQ(group.at("realtime wait").status, 2);
  EXPECT_NE(ReadFile(log2).find("--on-fault wait: lockstep only"), std::string::npos) << ReadFile(log2);
}

}  // namespace
}  // namespace dsr::test
