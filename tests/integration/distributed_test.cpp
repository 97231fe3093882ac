// The distributed run against the reference: real processes over loopback, each test with its
// own DDS domain and run id. The monitor's CSV must equal dsr-sim's byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dsr/support/processes.hpp"
#include "process_test.hpp"

namespace dsr::test {
using namespace dsr::support;
namespace {

struct RunResult {
  std::string csv, reference_csv, metrics_json;
  bool ended_in_time = false;
  std::vector<Child> children;
  std::vector<SocketReport> sockets;  // one per child: everything seen while all were alive
  int scans = 0;
};

// Every address seen over the run, accumulated: processes open sockets at different times.
void ScanSockets(const ProcessGroup& group, RunResult& result) {
  result.sockets.resize(group.children().size());
  for (size_t i = 0; i < group.children().size(); ++i) {
    const SocketReport now = InspectSockets(group.children()[i].pid);
    SocketReport& all = result.sockets[i];
    all.sockets = std::max(all.sockets, now.sockets);
    using List = std::vector<std::string> SocketReport::*;
    for (List list : {&SocketReport::local_addresses, &SocketReport::remote_addresses,
                      &SocketReport::multicast_groups})
      (all.*list).insert((all.*list).end(), (now.*list).begin(), (now.*list).end());
  }
  ++result.scans;
}

class DistributedRun : public ProcessTest {
 protected:
  DistributedRun() : ProcessTest("it") {}

  // Runs n agents, the source and the monitor with `scenario` options, and dsr-sim alongside.
  RunResult Run(int agents, const std::vector<std::string>& scenario, bool inspect_sockets = false,
                const std::vector<std::string>& monitor_options = {}) {
    ProcessGroup group;
    NetworkStart start;
    start.monitor_options = monitor_options;
    StartNetwork(group, agents, scenario, start);
    RunResult result;
    result.ended_in_time = group.WaitAll(std::chrono::seconds(120), [&] {
      if (inspect_sockets) ScanSockets(group, result);
    });
    result.children = group.children();
    result.reference_csv = ReferenceCsv(scenario);
    result.csv = ReadFile(Path("run.csv"));
    result.metrics_json = ReadFile(Path("run.json"));
    return result;
  }

  void ExpectCleanRun(const RunResult& r, bool bit_identical = true) {
    EXPECT_TRUE(r.ended_in_time) << "some process had to be killed";
    for (const Child& c : r.children)
      EXPECT_EQ(c.status, 0) << c.name << " exited with " << c.status << ":\n" << ReadFile(c.log);
    ASSERT_FALSE(r.csv.empty()) << "the monitor wrote no CSV";
    if (bit_identical) {
      EXPECT_TRUE(SameBytes(r.csv, r.reference_csv)) << "the distributed CSV differs from dsr-sim's";
    }
    EXPECT_EQ(SharedMemoryLeft(), std::vector<std::string>{}) << "/dev/shm entries left behind";
  }

  /// Every socket of every process, seen while the run went, was bound to 127.0.0.1.
  static void ExpectBindsLoopbackOnly(const RunResult& r) {
    ASSERT_GT(r.scans, 0);
    for (size_t i = 0; i < r.sockets.size(); ++i)
      for (const std::string& a : r.sockets[i].local_addresses)
        EXPECT_EQ(a, "127.0.0.1") << r.children[i].name << " binds " << a;
  }
};

size_t DataRows(const std::string& csv) {
  return static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')) - 1;
}

TEST_F(DistributedRun, StandardLawOnThePaperGridIsBitIdenticalOverItsWholeSettling) {
  const RunResult r = Run(25, {"--graph", "grid:5x5", "--beta", "0", "--steps", "1400"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 1401u);
  EXPECT_NE(r.metrics_json.find("\"settling_steps\": 1366"), std::string::npos) << r.metrics_json;
}

TEST_F(DistributedRun, DsrOnThePaperGridIsBitIdentical) {
  const RunResult r = Run(25, {"--graph", "grid:5x5", "--beta", "0.95", "--steps", "600"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 601u);
  for (const char* key : {"\"steps_per_s\"", "\"ready_s\"", "\"delta_star\""})
    EXPECT_NE(r.metrics_json.find(key), std::string::npos) << key;
}

TEST_F(DistributedRun, DirectedWeightedGraphWithComplexEigenvaluesIsBitIdentical) {
  const RunResult r = Run(6, {"--graph", DSR_TEST_DATA "/directed6.txt", "--steps", "500",
                              "--profile", "ramp", "--ramp-time", "0.1"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 501u);
}

// The generators of --graph (docs/graphs.md): other degrees, a cycle and random links.
TEST_F(DistributedRun, RingGraphIsBitIdentical) {
  const RunResult r = Run(8, {"--graph", "ring:8", "--steps", "400"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 401u);
}

TEST_F(DistributedRun, TorusGraphIsBitIdentical) {
  const RunResult r = Run(9, {"--graph", "torus:3x3", "--steps", "400", "--profile", "ramp",
                              "--ramp-time", "0.1"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 401u);
}

TEST_F(DistributedRun, SeededGeometricGraphIsBitIdentical) {
  const RunResult r = Run(12, {"--graph", "geometric:12:0.5:3", "--steps", "400"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 401u);
}

// Neighbours' states and Zs two steps late (docs/delay.md): every agent keeps a short history of
// its in-neighbours and steps on their Z[k-2]; a neighbour may run further ahead.
TEST_F(DistributedRun, DelayedLockstepOnADirectedGraphIsBitIdentical) {
  const RunResult r = Run(6, {"--graph", DSR_TEST_DATA "/directed6.txt", "--steps", "500", "--beta", "0.5",
                              "--delay-steps", "2"});
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 501u);
  EXPECT_NE(r.csv, ReferenceCsv({"--graph", DSR_TEST_DATA "/directed6.txt", "--steps", "500", "--beta", "0.5"},
                                "undelayed.csv"));
}

// Vector states (--dim 2|3): each sample carries every component (x in the scalar fields, y[, z]
// beside), each agent runs the unchanged law per component, and the monitor writes the vector CSV
// and dsr-sim's swarm metrics, computed from the rows as they come.

// Component c of a vector CSV (step,t,zs_x,zs_y[,zs_z],z1_x,...) as the scalar CSV's columns
// step,t,zs,z1,...,zn: every value's text unchanged (both write 17 significant digits).
std::string ComponentCsv(const std::string& vector_csv, int dim, int component) {
  std::istringstream in(vector_csv);
  std::string line, out;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    const size_t agents = (cells.size() - 2) / static_cast<size_t>(dim) - 1;
    std::string scalar = cells[0] + "," + cells[1] + ",";
    scalar += header ? "zs" : cells[2 + static_cast<size_t>(component)];
    for (size_t i = 1; i <= agents; ++i)
      scalar += "," + (header ? "z" + std::to_string(i) : cells[2 + i * static_cast<size_t>(dim) + static_cast<size_t>(component)]);
    out += scalar + "\n";
    header = false;
  }
  return out;
}

// Every "key": value line of dsr-sim's metrics JSON is in the monitor's, with the same text.
void ExpectSameMetrics(const std::string& monitor_json, const std::string& reference_json) {
  std::istringstream in(reference_json);
  int keys = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find('"') == std::string::npos) continue;
    if (line.back() == ',') line.pop_back();
    ++keys;
    EXPECT_NE(monitor_json.find(line), std::string::npos) << "dsr-sim's " << line << " not in:\n" << monitor_json;
  }
  EXPECT_GT(keys, 10) << reference_json;
}

TEST_F(DistributedRun, PlanarTurnOnTheGridIsBitIdenticalWithTheSwarmMetricsOfDsrSim) {
  const std::vector<std::string> scenario{"--graph", "grid:3x3", "--dim", "2", "--profile", "turn",
                                          "--ramp-time", "0.1", "--steps", "400"};
  const RunResult r = Run(9, scenario);
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 401u);
  EXPECT_EQ(r.csv.substr(0, r.csv.find('\n')), "step,t,zs_x,zs_y,z1_x,z1_y,z2_x,z2_y,z3_x,z3_y,z4_x,z4_y,z5_x,z5_y,"
                                                 "z6_x,z6_y,z7_x,z7_y,z8_x,z8_y,z9_x,z9_y");
  std::vector<std::string> with_metrics = scenario;
  with_metrics.insert(with_metrics.end(), {"--metrics-json", Path("reference.json")});
  ReferenceCsv(with_metrics, "reference-with-metrics.csv");
  ExpectSameMetrics(r.metrics_json, ReadFile(Path("reference.json")));
  EXPECT_NE(r.metrics_json.find("\"heading_lag_steps\""), std::string::npos) << r.metrics_json;
}

// Each component of the distributed run is the scalar run of that component's source, to the
// last bit: on a directed graph, three components, every state used two steps late.
TEST_F(DistributedRun, SpatialRunOnADirectedGraphWithDelayIsEachComponentsScalarRun) {
  const std::vector<std::string> shared{"--graph", DSR_TEST_DATA "/directed6.txt", "--steps", "500",
                                        "--beta", "0.5", "--delay-steps", "2"};
  std::vector<std::string> scenario = shared;
  scenario.insert(scenario.end(), {"--dim", "3", "--zd", "0.02,-0.01,0.005"});
  const RunResult r = Run(6, scenario);
  ExpectCleanRun(r);
  EXPECT_EQ(DataRows(r.csv), 501u);
  const char* zd[] = {"0.02", "-0.01", "0.005"};
  for (int c = 0; c < 3; ++c) {
    std::vector<std::string> scalar = shared;
    scalar.insert(scalar.end(), {"--zd", zd[c]});
    EXPECT_TRUE(SameBytes(ComponentCsv(r.csv, 3, c), ReferenceCsv(scalar, "scalar-" + std::to_string(c) + ".csv")))
        << "component " << c;
  }
}

// Without a delay too, the planar step: each component the scalar run of its --zd.
TEST_F(DistributedRun, PlanarStepOnADirectedGraphIsEachComponentsScalarRun) {
  const std::vector<std::string> shared{"--graph", DSR_TEST_DATA "/directed6.txt", "--steps", "400"};
  std::vector<std::string> scenario = shared;
  scenario.insert(scenario.end(), {"--dim", "2", "--zd", "0.02,-0.015"});
  const RunResult r = Run(6, scenario);
  ExpectCleanRun(r);
  const char* zd[] = {"0.02", "-0.015"};
  for (int c = 0; c < 2; ++c) {
    std::vector<std::string> scalar = shared;
    scalar.insert(scalar.end(), {"--zd", zd[c]});
    EXPECT_TRUE(SameBytes(ComponentCsv(r.csv, 2, c), ReferenceCsv(scalar, "scalar-" + std::to_string(c) + ".csv")))
        << "component " << c;
  }
}

// Losses and random delays draw per link and step, not per component: a sample's components
// arrive or are lost together, as in dsr-sim.
TEST_F(DistributedRun, PlanarTurnWithDelayAndLossesIsBitIdentical) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--dim", "2", "--profile", "turn", "--steps", "300",
                              "--beta", "0.3", "--delay-steps", "1", "--loss", "0.2", "--seed", "3"});
  ExpectCleanRun(r);
}

// Seeded losses on top of a delay: the same draws in every agent as in dsr-sim.
TEST_F(DistributedRun, DelayedLockstepWithLossesIsBitIdentical) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "300", "--beta", "0.3", "--delay-steps", "1",
                              "--loss", "0.2", "--seed", "3"});
  ExpectCleanRun(r);
}

// --beta adaptive: the agents' summaries, the source's verdicts, the switch at the same step in
// every agent; equal to dsr-sim --beta adaptive and to dsr-sim replaying the monitor's schedule.
TEST_F(DistributedRun, AdaptiveBetaIsBitIdenticalToDsrSimAndToTheReplayOfItsSchedule) {
  const std::vector<std::string> delayed{"--graph", "grid:3x3", "--steps", "300", "--delay-steps", "2"};
  std::vector<std::string> adaptive = delayed;
  adaptive.insert(adaptive.end(), {"--beta", "adaptive"});
  const RunResult r = Run(9, adaptive);
  ExpectCleanRun(r);
  const std::string schedule = ReadFile(Path("beta-schedule.csv"));
  EXPECT_EQ(schedule.rfind("from_step,beta,announced_step,window,", 0), 0u) << schedule;
  EXPECT_NE(schedule.find("\n10,0.53"), std::string::npos) << schedule;  // window 0's choice, from step 10
  EXPECT_NE(r.metrics_json.find("\"beta_mode\": \"adaptive\""), std::string::npos) << r.metrics_json;
  std::vector<std::string> replay = delayed;
  replay.insert(replay.end(), {"--beta-schedule", Path("beta-schedule.csv")});
  EXPECT_TRUE(SameBytes(r.csv, ReferenceCsv(replay, "replay.csv"))) << "the replay of the schedule differs";
  std::vector<std::string> fixed = delayed;
  fixed.insert(fixed.end(), {"--beta", "0"});
  EXPECT_FALSE(SameBytes(r.csv, ReferenceCsv(fixed, "fixed.csv"))) << "the switch changed nothing";
}

// --beta adaptive in real time, over the impaired transport (6 ms at dt = 3 ms: 2 steps): the
// summaries go up as the windows end and the verdicts come down while the clocks run. What real
// time lets one assert: the run settles; every agent's law ran the switches of the monitor's
// schedule, those beta at those steps (a late one, set when it came, is counted in its line);
// the schedule file is a valid replay file.
TEST_F(DistributedRun, AdaptiveBetaInRealTimeRunsTheMonitorsScheduleInEveryAgent) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "1500", "--dt", "0.003", "--mode", "realtime",
                              "--liveliness", "3", "--beta", "adaptive", "--impair", "delay=6"});
  ExpectCleanRun(r, false);
  EXPECT_EQ(DataRows(r.csv), 1501u);
  EXPECT_NE(r.metrics_json.find("\"settled\": true"), std::string::npos) << r.metrics_json;
  EXPECT_NE(r.metrics_json.find("\"beta_mode\": \"adaptive\""), std::string::npos) << r.metrics_json;
  // The schedule's rows after the start, "from_step=beta" as the agents list them (both 17 digits).
  std::istringstream rows(ReadFile(Path("beta-schedule.csv")));
  std::string row, expected;
  std::getline(rows, row);
  EXPECT_EQ(row.rfind("from_step,beta,announced_step,window,", 0), 0u) << row;
  std::getline(rows, row);
  EXPECT_EQ(row.rfind("0,0,", 0), 0u) << "the start row: " << row;
  while (std::getline(rows, row)) {
    const size_t first = row.find(','), second = row.find(',', first + 1);
    expected += " " + row.substr(0, first) + "=" + row.substr(first + 1, second - first - 1);
  }
  EXPECT_FALSE(expected.empty()) << "no switch in the run";
  // A valid replay file: dsr-sim runs it.
  const std::string replay = ReferenceCsv({"--graph", "grid:3x3", "--steps", "1500", "--dt", "0.003", "--beta-schedule",
                                           Path("beta-schedule.csv")},
                                          "replay.csv");
  EXPECT_EQ(DataRows(replay), 1501u);
  int agents = 0;
  for (const Child& c : r.children) {
    if (c.name.rfind("agent", 0) != 0) continue;
    ++agents;
    const std::string log = ReadFile(c.log);
    const std::string mark = ": beta schedule applied:";
    const size_t at = log.find(mark);
    ASSERT_NE(at, std::string::npos) << c.name << ":\n" << log;
    std::string applied = log.substr(at + mark.size(), log.find(" (", at) - at - mark.size());
    // A late switch is listed with "@" and the update it was set at: the same switch.
    std::string same;
    for (size_t i = 0; i < applied.size(); ++i) {
      if (applied[i] != '@') {
        same += applied[i];
        continue;
      }
      while (i + 1 < applied.size() && applied[i + 1] != ' ') ++i;
    }
    EXPECT_EQ(same, expected) << c.name << " ran other betas than the monitor's schedule";
  }
  EXPECT_EQ(agents, 9);
  EXPECT_NE(r.metrics_json.find("\"beta_schedule\": [{\"from_step\": 0,"), std::string::npos) << r.metrics_json;
}

TEST_F(DistributedRun, ReliableStreamsGiveTheSameBits) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "300", "--reliable"});
  ExpectCleanRun(r);
}

// The default layout is an inbox per receiving agent; a topic per sending agent must give the
// same bits, and so must normal scheduling instead of SCHED_BATCH.
TEST_F(DistributedRun, PerSenderTopicsAndNormalSchedulingGiveTheSameBits) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "300", "--topics", "per-sender", "--scheduling", "normal"});
  ExpectCleanRun(r);
}

// The default discovery makes the source the run's discovery server; simple discovery (every
// participant announcing itself to every other on loopback) must work as well.
TEST_F(DistributedRun, SimpleDiscoveryGivesTheSameBits) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "300", "--discovery", "simple"}, true);
  ExpectCleanRun(r);
  ExpectBindsLoopbackOnly(r);
}

// --discovery graph: each agent announces itself only to its in- and out-neighbours, the source
// and the monitors. On a directed graph a listener that is not an in-neighbour must be among them
// too, or its state reader never matches.
TEST_F(DistributedRun, GraphDiscoveryOnADirectedGraphGivesTheSameBits) {
  const RunResult r = Run(8, {"--graph", "digraph:8:0.25:3", "--steps", "300", "--discovery", "graph"}, true);
  ExpectCleanRun(r);
  ExpectBindsLoopbackOnly(r);
}

// The source and the monitor in blocks of 4 agents, a DDS participant each (1-4, 5-8 and 9):
// every agent talks to its block's participants, and the run keeps dsr-sim's bits, with the
// states in inboxes or on a topic per sender, and in real time every step is recorded.
TEST_F(DistributedRun, HubsInBlocksOfAgentsGiveTheSameBits) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "300", "--agents-per-hub", "4"}, true);
  ExpectCleanRun(r);
  ExpectBindsLoopbackOnly(r);
}

TEST_F(DistributedRun, HubsInBlocksWithATopicPerSenderGiveTheSameBits) {
  // A directed graph: agent 1's listeners reach into other blocks than its own.
  const RunResult r = Run(8, {"--graph", "digraph:8:0.25:3", "--steps", "300", "--agents-per-hub", "3",
                              "--topics", "per-sender"});
  ExpectCleanRun(r);
}

TEST_F(DistributedRun, HubsInBlocksInRealTimeRecordEveryStep) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "400", "--dt", "0.003", "--mode", "realtime",
                              "--agents-per-hub", "4"});
  ExpectCleanRun(r, false);
  EXPECT_EQ(DataRows(r.csv), 401u);
  EXPECT_NE(r.metrics_json.find("\"updates\": 3600"), std::string::npos) << r.metrics_json;
}

// Two runs at once on one machine, one in the same domain under another run id and one in
// another domain: neither disturbs the other, both bit-identical to the reference.
TEST_F(DistributedRun, TwoRunsSideBySideAreBothBitIdentical) {
  const std::vector<std::string> scenario{"--graph", "grid:3x3", "--steps", "2000"};
  struct Side {
    std::string name;
    int domain;
    ProcessGroup group;
  };
  Side sides[3] = {{"a", domain(), {}}, {"b", domain(), {}}, {"c", LeaseAnotherDomain().domain(), {}}};
  for (Side& side : sides) {
    NetworkStart start;
    start.dir = Path(side.name);
    start.run_options = {"--domain", std::to_string(side.domain), "--run-id", run_id() + "-" + side.name};
    std::filesystem::create_directories(start.dir);
    StartNetwork(side.group, 9, scenario, start);
  }
  const std::string expected = ReferenceCsv(scenario);
  ASSERT_FALSE(expected.empty());
  for (Side& side : sides) {
    EXPECT_TRUE(side.group.WaitAll(std::chrono::seconds(120))) << "run " << side.name;
    for (const Child& c : side.group.children())
      EXPECT_EQ(c.status, 0) << "run " << side.name << ": " << c.name << ":\n" << ReadFile(c.log);
    EXPECT_TRUE(SameBytes(ReadFile(Path(side.name + "/run.csv")), expected)) << "run " << side.name << " differs";
  }
  EXPECT_EQ(SharedMemoryLeft(), std::vector<std::string>{});
}

// For scripts: the monitor prints the metrics JSON on stdout (the same as its file) and no readout.
TEST_F(DistributedRun, MonitorJsonPrintsTheMetricsForScripts) {
  const RunResult r = Run(4, {"--graph", "grid:2x2", "--steps", "200"}, false, {"--json"});
  ExpectCleanRun(r);
  const std::string log = ReadFile(Path("monitor.log"));
  ASSERT_FALSE(r.metrics_json.empty());
  EXPECT_NE(log.find(r.metrics_json), std::string::npos) << log;
  EXPECT_EQ(log.find('\r'), std::string::npos) << "a live readout in --json mode";
  EXPECT_NE(log.find("monitor: 4 agents, 200 steps recorded in full"), std::string::npos) << log;
}

// Real time: every agent on its own clock with the latest inputs. Every step recorded, and the
// lateness and staleness reported beside the lockstep values.
TEST_F(DistributedRun, RealTimeModeRecordsEveryStepAndReportsLateness) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "400", "--dt", "0.003", "--mode", "realtime"});
  ExpectCleanRun(r, false);
  EXPECT_EQ(DataRows(r.csv), 401u);  // (equal to lockstep's bits when every input was fresh)
  for (const char* key : {"\"mode\": \"realtime\"", "\"late_fraction\"", "\"staleness_mean_steps\"",
                          "\"staleness_p50_steps\"", "\"staleness_p99_steps\"", "\"staleness_histogram_steps\": {\"<=-1\": ",
                          "\"fresh_input_fraction\"", "\"lockstep_settling_time\"", "\"updates\": 3600"})
    EXPECT_NE(r.metrics_json.find(key), std::string::npos) << key << " in\n" << r.metrics_json;
}

// The clock writing its own state, per sender: the other real-time paths, every step recorded.
TEST_F(DistributedRun, RealTimeModeWithTheClockWritingPerSenderRecordsEveryStep) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "400", "--dt", "0.003", "--mode", "realtime",
                              "--rt-write", "clock", "--topics", "per-sender"});
  ExpectCleanRun(r, false);
  EXPECT_EQ(DataRows(r.csv), 401u);
  EXPECT_NE(r.metrics_json.find("\"updates\": 3600"), std::string::npos) << r.metrics_json;
}

// Real time with --dim 2: each clock tick steps both components with the newest sample held (a
// sample's components arrive together). As for D = 1: every step of every component recorded,
// the lateness reported, and the swarm metrics beside the lockstep run's.
TEST_F(DistributedRun, PlanarTurnInRealTimeRecordsEveryStepOfEveryComponent) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--dim", "2", "--profile", "turn", "--ramp-time", "0.1",
                              "--steps", "400", "--dt", "0.003", "--mode", "realtime"});
  ExpectCleanRun(r, false);
  EXPECT_EQ(DataRows(r.csv), 401u);
  EXPECT_EQ(r.csv.substr(0, r.csv.find('\n')), r.reference_csv.substr(0, r.reference_csv.find('\n')));
  // The source's columns are its profile, in real time as in lockstep: equal to dsr-sim's.
  for (int c = 0; c < 2; ++c) {
    const std::string got = ComponentCsv(r.csv, 2, c), want = ComponentCsv(r.reference_csv, 2, c);
    std::istringstream got_rows(got), want_rows(want);
    size_t rows = 0;
    for (std::string a, b; std::getline(got_rows, a) && std::getline(want_rows, b); ++rows) {
      const auto zs = [](const std::string& row) {
        const size_t first = row.find(',');
        const size_t second = row.find(',', first + 1);
        return row.substr(0, row.find(',', second + 1));
      };
      ASSERT_EQ(zs(a), zs(b)) << "component " << c << ", row " << rows;
    }
    EXPECT_EQ(rows, 402u) << "component " << c;
  }
  for (const char* key : {"\"mode\": \"realtime\"", "\"dim\": 2", "\"late_fraction\"", "\"staleness_mean_steps\"",
                          "\"staleness_histogram_steps\": {\"<=-1\": ", "\"fresh_input_fraction\"",
                          "\"heading_lag_steps\"", "\"formation_distortion_max\"", "\"lockstep_settling_time\"",
                          "\"lockstep_heading_lag_steps\"", "\"updates\": 3600"})
    EXPECT_NE(r.metrics_json.find(key), std::string::npos) << key << " in\n" << r.metrics_json;
}

// The impaired transport's account in an agent's log: "... N state datagrams to a destination: D
// dropped (...". {N, D}, or {0, 0} if the line is missing.
std::pair<long, long> ImpairedAccount(const std::string& log) {
  const std::string mark = "--impair: ";
  const size_t at = log.find(mark);
  if (at == std::string::npos) return {0, 0};
  long sent = 0, dropped = 0;
  std::istringstream in(log.substr(at + mark.size()));
  std::string words;
  in >> sent;
  for (int i = 0; i < 5 && in >> words;) i += 1;  // "state datagrams to a destination:"
  in >> dropped;
  return {sent, dropped};
}

// 20% of every sender's state and source datagrams lost on the way (UDP, transport delivery):
// lockstep only slows down, recovering each loss from the next sample's z_prev or a republish, and
// the trajectory stays dsr-sim's to the bit.
TEST_F(DistributedRun, LossOnEverySenderLeavesLockstepBitIdentical) {
  const auto started = std::chrono::steady_clock::now();
  // An agent waiting for a lost input shows it is alive only by the republish its main thread sends
  // every 20 ms, and on a busy machine those wake-ups lag: 3 s of liveliness (0.8 s by default)
  // keeps that from reading as a lost peer. The run takes 15-20 s here.
  const RunResult r = Run(25, {"--graph", "grid:5x5", "--steps", "300", "--impair", "loss=0.2,seed=1",
                               "--liveliness", "3"});
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ExpectCleanRun(r);
  long sent = 0, dropped = 0;
  for (const Child& c : r.children) {
    if (c.name.rfind("agent", 0) != 0 && c.name != "source") continue;
    const std::string log = ReadFile(c.log);
    EXPECT_NE(log.find("--impair loss=0.2,delay=0,jitter=0,seed=1: UDPv4 only and transport delivery"),
              std::string::npos) << c.name << ":\n" << log;
    const auto [own_sent, own_dropped] = ImpairedAccount(log);
    EXPECT_GT(own_sent, 200) << c.name << " impaired nothing:\n" << log;
    sent += own_sent;
    dropped += own_dropped;
  }
  // Binomial over thousands of datagrams: well inside 15..25%.
  ASSERT_GT(sent, 0);
  EXPECT_NEAR(static_cast<double>(dropped) / static_cast<double>(sent), 0.2, 0.05) << dropped << " of " << sent;
  std::cout << "300 steps of grid:5x5 with 20% loss on every sender took " << took_s << " s\n";
}

// --impair needs the UDP path: shared memory, data sharing and encryption are refused by name, as
// is a bad spec; an XML profile only with UDPv4 transports alone.
TEST_F(DistributedRun, ImpairmentsOffTheUdpPathAreOneClearError) {
  ProcessGroup group;
  const std::string profile = DSR_PROFILES "/shm-only.xml";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"spec", {"--impair", "loss=2"}},
      {"key", {"--impair", "loss=0.1,drop=3"}},
      {"shm", {"--impair", "loss=0.1", "--transport", "shm"}},
      {"shm+udp", {"--impair", "delay=3", "--transport", "shm+udp"}},
      {"sharing", {"--impair", "delay=3", "--delivery", "data-sharing"}},
      {"profile", {"--impair", "delay=3", "--dds-profile", profile}},
  };
  for (const auto& [name, options] : cases) {
    std::vector<std::string> args{DSR_AGENT, "--id", "1"};
    args.insert(args.end(), options.begin(), options.end());
    for (const std::string& o : RunOptions()) args.push_back(o);
    group.Spawn(name, args, Path(name + ".log"));
  }
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30)));
  const std::vector<std::pair<std::string, std::string>> said{
      {"spec", "dsr-agent: --impair: loss=2: expected a probability in [0, 1]\n"},
      {"key", "dsr-agent: --impair: unknown key 'drop' (keys: loss, delay, jitter, seed)\n"},
      {"shm", "dsr-agent: --transport shm: not with --impair (shared memory bypasses the impaired UDP path); "
              "use --transport udp\n"},
      {"shm+udp", "dsr-agent: --transport shm+udp: not with --impair (shared memory bypasses the impaired UDP "
                  "path); use --transport udp\n"},
      {"sharing", "dsr-agent: --delivery data-sharing: not with --impair (data sharing bypasses the impaired UDP "
                  "path); use --delivery transport\n"},
      {"profile", "dsr-agent: --impair: not with --dds-profile " + profile +
                      ": its participant has a transport other than UDPv4 (shared memory?), which would bypass "
                      "the impaired UDP path\n"},
  };
  for (const auto& [name, line] : said) {
    EXPECT_EQ(group.at(name).status, 2) << name;
    EXPECT_EQ(ReadFile(Path(name + ".log")), line) << name;
  }
}

// No socket of any process of `r` is bound to, or connected to, anything but loopback, and no
// process joins a multicast group.
void ExpectLoopbackOnly(const RunResult& r) {
  ASSERT_GT(r.scans, 0) << "the run ended before its sockets could be inspected";
  ASSERT_EQ(r.sockets.size(), r.children.size());
  for (size_t i = 0; i < r.sockets.size(); ++i) {
    const SocketReport& s = r.sockets[i];
    const std::string& who = r.children[i].name;
    EXPECT_GT(s.sockets, 0) << who << " has no UDP socket: the default should use UDPv4 on 127.0.0.1";
    for (const std::string& a : s.local_addresses) EXPECT_EQ(a, "127.0.0.1") << who << " binds " << a;
    for (const std::string& a : s.remote_addresses)
      EXPECT_TRUE(a == "0.0.0.0" || a == "127.0.0.1") << who << " talks to " << a;
    EXPECT_TRUE(s.multicast_groups.empty()) << who << " joined " << s.multicast_groups.front();
  }
}

TEST_F(DistributedRun, EverySocketStaysOnLoopback) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "3000"}, true);
  ExpectCleanRun(r);
  ExpectLoopbackOnly(r);
}

// --interop (simple discovery, per-sender topics, transport delivery: docs/interop.md) keeps the
// bits, and its standard discovery still sends nothing beyond loopback, multicast included.
TEST_F(DistributedRun, InteropGivesTheSameBitsAndStaysOnLoopback) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "3000", "--interop"}, true);
  ExpectCleanRun(r);
  ExpectLoopbackOnly(r);
}

// --dds-profile replaces the default participant: this profile is shared memory only, so no
// process opens a single socket.
TEST_F(DistributedRun, AnXmlProfileReplacesTheDefaultTransports) {
  const RunResult r = Run(9, {"--graph", "grid:3x3", "--steps", "2000", "--dds-profile",
                              DSR_PROFILES "/shm-only.xml"}, true);
  ExpectCleanRun(r);
  ASSERT_GT(r.scans, 0);
  for (size_t i = 0; i < r.sockets.size(); ++i)
    EXPECT_EQ(r.sockets[i].sockets, 0) << r.children[i].name << " opened a socket";
}

TEST_F(DistributedRun, AMissingXmlProfileIsOneClearError) {
  ProcessGroup group;
  group.Spawn("agent", {DSR_AGENT, "--id", "1", "--dds-profile", "/nonexistent.xml"}, Path("agent.log"));
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30)));
  EXPECT_EQ(group.at("agent").status, 2);
  EXPECT_NE(ReadFile(Path("agent.log")).find("--dds-profile /nonexistent.xml: cannot load"), std::string::npos)
      << ReadFile(Path("agent.log"));
}

// --placement: a file that misses someone, a host this machine is not, or options that cannot
// reach several hosts are refused by name before anyone joins the network.
TEST_F(DistributedRun, APlacementThatCannotBeKeptIsOneClearError) {
  const std::string spans = Path("spans.txt"), partial = Path("partial.txt"), away = Path("away.txt");
  std::ofstream(spans) << "127.0.0.1 source monitor 1-4\n127.0.0.2 5-9\n";
  std::ofstream(partial) << "127.0.0.1 source monitor 1-8\n";
  std::ofstream(away) << "127.0.0.1 source monitor\n192.0.2.1 1-9  # TEST-NET-1: nobody's\n";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"partial", {"--placement", partial}},
      {"away", {"--placement", away}},
      {"simple", {"--placement", spans, "--discovery", "simple"}},
      {"shm", {"--placement", spans, "--transport", "shm+udp"}},
      {"sharing", {"--placement", spans, "--delivery", "data-sharing"}},
  };
  ProcessGroup group;
  for (const auto& [name, options] : cases) {
    std::vector<std::string> args{DSR_AGENT, "--id", "1", "--graph", "grid:3x3"};
    args.insert(args.end(), options.begin(), options.end());
    for (const std::string& o : RunOptions()) args.push_back(o);
    group.Spawn(name, args, Path(name + ".log"));
  }
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30)));
  const std::vector<std::pair<std::string, std::string>> said{
      {"partial", "dsr-agent: " + partial + ": agent 9 has no host (place every agent, the source and the monitor)\n"},
      {"away", "dsr-agent: --placement: agent 1 is placed on 192.0.2.1, which is not an address of this host (it has "},
      {"simple", "dsr-agent: --placement " + spans + ": with --discovery graph only (its fixed ports are what a "
                 "placement addresses)\n"},
      {"shm", "dsr-agent: --transport shm+udp: --placement " + spans + " spans hosts, which only UDP reaches; use "
              "--transport udp\n"},
      {"sharing", "dsr-agent: --delivery data-sharing: --placement " + spans + " spans hosts, which data sharing "
                  "does not reach; use --delivery transport\n"},
  };
  for (const auto& [name, line] : said) {
    EXPECT_EQ(group.at(name).status, 2) << name;
    EXPECT_EQ(ReadFile(Path(name + ".log")).substr(0, line.size()), line) << name;
  }
}

TEST_F(DistributedRun, BadPlacementOptionsAreOneClearError) {
  ProcessGroup group;
  group.Spawn("scheduling", {DSR_SOURCE, "--scheduling", "fifo"}, Path("scheduling.log"));
  group.Spawn("topics", {DSR_AGENT, "--id", "1", "--topics", "shared"}, Path("topics.log"));
  group.Spawn("rt-write", {DSR_MONITOR, "--rt-write", "later"}, Path("rt-write.log"));
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30)));
  EXPECT_EQ(group.at("scheduling").status, 2);
  EXPECT_EQ(ReadFile(Path("scheduling.log")), "dsr-source: --scheduling: expected batch or normal, got 'fifo'\n");
  EXPECT_EQ(group.at("topics").status, 2);
  EXPECT_EQ(ReadFile(Path("topics.log")), "dsr-agent: --topics: expected auto, per-receiver or per-sender, got 'shared'\n");
  EXPECT_EQ(group.at("rt-write").status, 2);
  EXPECT_EQ(ReadFile(Path("rt-write.log")), "dsr-monitor: --rt-write: expected thread or clock, got 'later'\n");
}

TEST_F(DistributedRun, BadAgentIdsAreOneClearErrorAndStartNoAgent) {
  ProcessGroup group;
  group.Spawn("range", {DSR_AGENT, "--ids", "0-3"}, Path("range.log"));
  group.Spawn("both", {DSR_AGENT, "--ids", "1-3", "--id", "2"}, Path("both.log"));
  group.Spawn("log-dir", {DSR_AGENT, "--id", "1", "--log-dir", Path("")}, Path("log-dir.log"));
  group.Spawn("no-dir", {DSR_AGENT, "--ids", "all", "--log-dir", "/nonexistent"}, Path("no-dir.log"));
  ASSERT_TRUE(group.WaitAll(std::chrono::seconds(30)));
  const std::vector<std::pair<std::string, std::string>> expected{
      {"range", "dsr-agent: --ids 0-3: agent 0 out of range 1..25\n"},
      {"both", "dsr-agent: --ids: not with --id\n"},
      {"log-dir", "dsr-agent: --log-dir: only with --ids\n"},
      {"no-dir", "dsr-agent: --log-dir /nonexistent: not a writable directory\n"}};
  for (const auto& [name, message] : expected) {
    EXPECT_EQ(group.at(name).status, 2) << name;
    EXPECT_EQ(ReadFile(Path(name + ".log")), message);
  }
}

// Run by ctest inside a fresh network namespace where only `lo` exists (see CMakeLists.txt).
TEST_F(DistributedRun, RunsInANetworkNamespaceWithOnlyLoopback) {
  if (!std::getenv("DSR_IN_NETNS")) GTEST_SKIP() << "run by ctest under unshare --net";
  std::vector<std::string> interfaces;  // /proc/net/dev is this namespace's; /sys may not be
  std::istringstream dev(ReadFile("/proc/net/dev"));
  std::string line;
  while (std::getline(dev, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const size_t start = line.find_first_not_of(' ');
    interfaces.push_back(line.substr(start, colon - start));
  }
  ASSERT_EQ(interfaces, std::vector<std::string>{"lo"});
  const RunResult r = Run(25, {"--graph", "grid:5x5", "--steps", "500"});
  ExpectCleanRun(r);
}

}  // namespace
}  // namespace dsr::test
