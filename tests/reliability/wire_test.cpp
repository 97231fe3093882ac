// Bad input on the wire and at start: a second process with an agent's id refuses to run before any
// step and the run goes on; a process with another scenario stops everyone, named; forged samples
// on an agent's state topic are dropped and counted and change no bit of the trajectory.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <regex>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"
#include "process_test.hpp"

namespace dsr::test {
namespace {

using namespace dsr::support;
using std::chrono::seconds;

// Only a process that had to be SIGKILLed leaves segments: anything left is a failure.
class Wire : public ProcessTest {
 protected:
  Wire() : ProcessTest("wire", SharedMemoryCheck::kNothingLeft) {}

  std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& more = {}) const {
    args.insert(args.end(), more.begin(), more.end());
    return WithRun(std::move(args));
  }
  // Agent `id` of `scenario` in `group`, named "agent I" (log agent-I.log) unless told otherwise.
  void SpawnAgent(ProcessGroup& group, int id, const std::vector<std::string>& scenario,
                  const std::string& name = "") {
    const std::string n = name.empty() ? "agent-" + std::to_string(id) : name;
    group.Spawn(name.empty() ? "agent " + std::to_string(id) : name,
                With({DSR_AGENT, "--id", std::to_string(id)}, scenario), Path(n + ".log"));
  }
  void SpawnSourceAndMonitor(ProcessGroup& group, const std::vector<std::string>& scenario) {
    group.Spawn("source", With({DSR_SOURCE}, scenario), Path("source.log"));
    group.Spawn("monitor", With({DSR_MONITOR, "--quiet", "--csv", Path("run.csv"), "--metrics-json", Path("run.json")},
                                scenario),
                Path("monitor.log"));
  }
  // The network ended by itself, every process with status 0, the CSV equal to dsr-sim's.
  void ExpectBitIdenticalRun(ProcessGroup& network, const std::vector<std::string>& scenario) {
    EXPECT_TRUE(network.WaitAll(seconds(60))) << "some process had to be killed";
    for (const Child& c : network.children())
      EXPECT_EQ(c.status, 0) << c.name << " exited with " << c.status << ":\n" << ReadFile(c.log);
    const std::string reference = ReferenceCsv(scenario);
    ASSERT_FALSE(reference.empty());
    const std::string csv = ReadFile(Path("run.csv"));
    ASSERT_FALSE(csv.empty()) << "the monitor wrote no CSV";
    EXPECT_TRUE(SameBytes(csv, reference)) << "the run differs from dsr-sim";
  }

  void ExpectInjectionsDroppedAndCounted(const std::string& topics, const std::vector<std::string>& inject,
                                         const std::string& claim, const std::vector<int>& listeners,
                                         const std::string& sender_reason);
};

const std::vector<std::string> kGrid{"--graph", "grid:3x3", "--steps", "1500"};

// The duplicate starts after the first agent 5 and before the barrier can complete (agent 9 is
// started only once the duplicate has gone): it is refused before GO, the run then completes.
TEST_F(Wire, ASecondAgentWithTheSameIdRefusesBeforeTheStartAndTheRunGoesOn) {
  ProcessGroup network, duplicate;
  for (int id = 1; id <= 8; ++id) SpawnAgent(network, id, kGrid);
  SpawnSourceAndMonitor(network, kGrid);
  ASSERT_TRUE(WaitForText(Path("agent-5.log"), "DDS entities created", seconds(30))) << ReadFile(Path("agent-5.log"));
  SpawnAgent(duplicate, 5, kGrid, "agent-5-again");
  ASSERT_TRUE(duplicate.WaitAll(seconds(30))) << ReadFile(Path("agent-5-again.log"));
  SpawnAgent(network, 9, kGrid);
  ExpectBitIdenticalRun(network, kGrid);

  const std::string log = ReadFile(Path("agent-5-again.log"));
  EXPECT_EQ(duplicate.at("agent-5-again").status, 2) << log;
  EXPECT_TRUE(std::regex_search(log, std::regex("agent 5: refusing to run: agent 5 is already process [0-9]+ in run wire-"
                                                "[0-9-]+ \\(domain [0-9]+\\); a second agent 5 may not join\n")))
      << log;
  EXPECT_EQ(log.find(": GO "), std::string::npos) << log;
  EXPECT_NE(ReadFile(Path("source.log")).find("source: refused a second agent 5 (process " +
                                              std::to_string(duplicate.at("agent-5-again").pid) + ")"),
            std::string::npos)
      << ReadFile(Path("source.log"));
}

// The same, joining a run under way: the GO it finds names the other agent 5, so it never steps.
// The run is long enough (about 14 s at grid:3x3's 7000-9000 steps/s) to still be under way when
// the duplicate has discovered it: 20000 steps ended before, on a loaded machine.
TEST_F(Wire, ASecondAgentJoiningARunUnderWayRefusesAndChangesNoBit) {
  const std::vector<std::string> scenario{"--graph", "grid:3x3", "--steps", "100000"};
  ProcessGroup network, duplicate;
  for (int id = 1; id <= 9; ++id) SpawnAgent(network, id, scenario);
  SpawnSourceAndMonitor(network, scenario);
  ASSERT_TRUE(WaitForText(Path("agent-5.log"), ": GO ", seconds(30))) << ReadFile(Path("agent-5.log"));
  SpawnAgent(duplicate, 5, scenario, "agent-5-again");
  ASSERT_TRUE(duplicate.WaitAll(seconds(30))) << ReadFile(Path("agent-5-again.log"));
  for (const Child& c : network.children()) EXPECT_TRUE(c.running()) << c.name << " stopped early";
  ExpectBitIdenticalRun(network, scenario);
  const std::string log = ReadFile(Path("agent-5-again.log"));
  EXPECT_EQ(duplicate.at("agent-5-again").status, 2) << log;
  EXPECT_NE(log.find("agent 5: refusing to run: "), std::string::npos) << log;
  EXPECT_EQ(log.find(": GO "), std::string::npos) << log;
}

// Agent 5 started with another --beta: the source names it, everyone stops non-zero before any
// step, and the monitor writes nothing as complete.
TEST_F(Wire, AnAgentWithADifferentBetaStopsEveryoneNamedAndNothingIsWrittenAsComplete) {
  const std::vector<std::string> scenario{"--graph", "grid:3x3", "--steps", "1500", "--beta", "0.9"};
  std::vector<std::string> odd = scenario;
  odd.back() = "0.8";
  ProcessGroup network;
  for (int id = 1; id <= 9; ++id) SpawnAgent(network, id, id == 5 ? odd : scenario);
  SpawnSourceAndMonitor(network, scenario);
  ASSERT_TRUE(network.WaitAll(seconds(40))) << "some process had to be killed";
  for (const Child& c : network.children()) {
    const std::string log = ReadFile(c.log);
    EXPECT_NE(c.status, 0) << c.name << ":\n" << log;
    EXPECT_NE(log.find("agent 5 runs a different scenario"), std::string::npos) << c.name << ":\n" << log;
    EXPECT_EQ(log.find(": GO "), std::string::npos) << c.name << ":\n" << log;
  }
  const std::string json = ReadFile(Path("run.json"));
  EXPECT_NE(json.find("\"complete\": false"), std::string::npos) << json;
  EXPECT_EQ(json.find("\"complete\": true"), std::string::npos) << json;
  const std::string csv = ReadFile(Path("run.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1) << "only the header: " << csv;
}

// A probe writes bad variants of real states for the whole run on the topics `inject` (they reach
// the agents `listeners`), claiming agent `claim` in the wrong-sender ones. Every listener drops and
// counts them by reason (`sender_reason` for the wrong sender); the others see none; the run stays
// bit-identical to dsr-sim.
void Wire::ExpectInjectionsDroppedAndCounted(const std::string& topics, const std::vector<std::string>& inject,
                                             const std::string& claim, const std::vector<int>& listeners,
                                             const std::string& sender_reason) {
  const std::vector<std::string> scenario{"--graph", "grid:3x3", "--steps", "3000", "--topics", topics};
  std::vector<std::string> probe_args{DSR_PROBE, "--inject"};
  probe_args.insert(probe_args.end(), inject.begin(), inject.end());
  probe_args.insert(probe_args.end(), {"--claim", claim});
  ProcessGroup probe;
  probe.Spawn("probe", With(probe_args), Path("probe.log"));
  ASSERT_TRUE(WaitForText(Path("probe.log"), "probe: ready", seconds(30))) << ReadFile(Path("probe.log"));
  ProcessGroup network;
  for (int id = 1; id <= 9; ++id) SpawnAgent(network, id, scenario);
  SpawnSourceAndMonitor(network, scenario);
  ExpectBitIdenticalRun(network, scenario);
  kill(probe.at("probe").pid, SIGTERM);
  ASSERT_TRUE(probe.WaitAll(seconds(20)));
  const std::string probe_log = ReadFile(Path("probe.log"));
  EXPECT_EQ(probe.at("probe").status, 0) << probe_log;
  std::smatch injected;
  ASSERT_TRUE(std::regex_search(probe_log, injected, std::regex("injected ([0-9]+)"))) << probe_log;
  EXPECT_GE(std::stol(injected[1]), 80) << probe_log;

  for (int id = 1; id <= 9; ++id) {
    const std::string log = ReadFile(Path("agent-" + std::to_string(id) + ".log"));
    if (std::find(listeners.begin(), listeners.end(), id) == listeners.end()) {
      EXPECT_EQ(log.find("dropped"), std::string::npos) << log;
      continue;
    }
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, std::regex("agent " + std::to_string(id) +
                                                     ": dropped ([0-9]+) bad sample\\(s\\) \\(([^;]*); also ignored "
                                                     "([0-9]+) repeated or past-step ones\\); the first: ")))
        << log;
    const std::string reasons = m[2];
    for (const std::string& reason : {std::string("not finite"), std::string("too far ahead"),
                                      std::string("of another run"), sender_reason})
      EXPECT_TRUE(std::regex_search(reasons, std::regex("[1-9][0-9]* " + reason)))
          << "agent " << id << " counted no sample " << reason << ": " << reasons;
    EXPECT_EQ(reasons.find("conflicting"), std::string::npos) << reasons;
    EXPECT_GT(std::stol(m[3]), 0);
  }
}

// Per sender: agents 3 and 9 (9 is also read by the source) on their own topics, naming agent 5
// (an in-neighbour of every listener of 3 and 9): the topic tells the lie.
TEST_F(Wire, BadSamplesOnStateTopicsAreDroppedCountedAndChangeNoBit) {
  ExpectInjectionsDroppedAndCounted("per-sender", {"state/3", "state/9"}, "5", {2, 6, 8},
                                    "naming another agent than its topic");
}

// Per receiver (the default): on the inboxes of agents 2 and 8, naming agent 4, which is neither's
// in-neighbour.
TEST_F(Wire, BadSamplesOnInboxTopicsAreDroppedCountedAndChangeNoBit) {
  ExpectInjectionsDroppedAndCounted("per-receiver", {"inbox/2", "inbox/8"}, "4", {2, 8}, "unexpected sender");
}

}  // namespace
}  // namespace dsr::test
