// The agent's protocol machine with a fake clock: no DDS, no threads, milliseconds a test.
#include "dsr/protocol/agent_machine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>

namespace dsr::protocol {
namespace {

using namespace std::chrono_literals;
using Phase = AgentMachine::Phase;

constexpr std::uint64_t kRun = 0x5eed;

Scenario Grid3x3(long long steps = 20) {
  ScenarioOptions o;
  o.graph = "grid:3x3";
  o.steps = steps;
  return Scenario::Build(o);
}

AgentConfig ConfigOf(const Scenario& s, int id) {
  AgentConfig c = AgentConfig::For(s, id);
  c.run = kRun;
  c.run_id = "test";
  return c;
}

// Every endpoint of `c` matched, per sender.
AgentMatches AllMatched(const AgentConfig& c) {
  AgentMatches m;
  m.control = true;
  m.state_readers = static_cast<int>(c.listeners.size()) + (c.pinned() ? 1 : 0);
  m.record_readers = c.expect_monitor ? 1 : -1;
  m.beat_writers = c.expect_monitor ? 1 : -1;
  m.neighbour_writers.assign(c.row.in.size(), 1);
  m.source_writers = c.pinned() ? 1 : -1;
  m.participants_known = 10;
  return m;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A D = 2 machine's published states: `count` of them, each component's z and v_prev those the
// scalar machines `x` and `y` published.
void ExpectStatesOfBothComponents(const AgentOutbox& planar, const AgentOutbox& x, const AgentOutbox& y,
                                  size_t count) {
  ASSERT_EQ(planar.states.size(), count);
  for (size_t m = 0; m < count; ++m) {
    EXPECT_EQ(planar.states[m].z_more.count, 1u);
    EXPECT_TRUE(SameBits(planar.states[m].z, x.states[m].z)) << "state " << m;
    EXPECT_TRUE(SameBits(planar.states[m].v_prev, x.states[m].v_prev)) << "state " << m;
    EXPECT_TRUE(SameBits(planar.states[m].z_more.values[0], y.states[m].z)) << "state " << m;
    EXPECT_TRUE(SameBits(planar.states[m].v_prev_more.values[0], y.states[m].v_prev)) << "state " << m;
  }
}

bool Said(const AgentOutbox& out, const std::string& text) {
  for (const LogLine& line : out.log)
    if (line.text.find(text) != std::string::npos) return true;
  return false;
}

// One agent machine, its fake clock and what it was told.
struct Agent {
  explicit Agent(const AgentConfig& c) : config(c), m(c, now) {}

  AgentTick Tick() const {
    AgentTick t;
    t.control = control;
    t.matches = matches;
    t.health.monitor_writers = 1;
    return t;
  }
  void Step(Duration d = 1ms) {
    now += d;
    m.OnTick(now, Tick());
  }
  // Matched, READY, GO: stepping, what it said so far cleared.
  void Start() {
    matches = AllMatched(config);
    Step();
    control.go = true;
    Step();
    ASSERT_EQ(m.phase(), Phase::kStepping);
    m.outbox().Clear();
  }
  StateMsg StateOf(int agent, std::int64_t step, double z, double z_prev = 0.0) const {
    return {kRun, static_cast<std::uint32_t>(agent), step, z, z_prev, 0.0, {}, {}, {}};
  }
  // Every in-neighbour's Z[k] and the source's Zs[k] (if pinned).
  void Feed(std::int64_t k, double z) {
    for (size_t lane = 0; lane < config.row.in.size(); ++lane)
      m.OnState(now, config.row.in[lane].from, lane, StateOf(config.row.in[lane].from, k, z, z));
    if (config.pinned()) m.OnSource(now, {kRun, k, 1.0, {}});
  }

  AgentConfig config;
  Time now{};
  ControlView control;
  AgentMatches matches;
  AgentMachine m;
};

TEST(AgentBarrier, SendsReadyOnceEveryEndpointHasMatched) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.matches = AllMatched(a.config);
  a.matches.neighbour_writers[2] = 0;
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kMatching);
  EXPECT_TRUE(a.m.outbox().controls.empty());
  a.matches.neighbour_writers[2] = 1;
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kAwaitingGo);
  ASSERT_EQ(a.m.outbox().controls.size(), 1u);
  EXPECT_EQ(a.m.outbox().controls[0].kind, ControlOut::Kind::kReady);
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: endpoints matched"));
}

TEST(AgentBarrier, MissedAfterTheReadyTimeoutNamesWhatIsMissing) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.matches = AllMatched(a.config);
  a.matches.state_readers = 3;
  a.matches.neighbour_writers[1] = 0;  // agent 4
  a.matches.beat_writers = 0;
  a.matches.participants_known = 3;
  a.Step();  // the wait counts from the first look
  a.Step(29s);
  EXPECT_FALSE(a.m.outbox().stop);
  a.Step(2s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 3);
  EXPECT_EQ(a.m.outbox().stop->line,
            "agent 5: start barrier not reached: missing 1 state reader(s); the monitor's heartbeat; agent 4; "
            "(knows 3 other participants)");
  EXPECT_FALSE(a.m.outbox().stop->abort);
  EXPECT_EQ(a.m.phase(), Phase::kStopped);
}

// Nothing new matched for start_stall: the peers this agent lacks are not coming, and the
// source's ABORT could not reach it. It fails then, long before its ready timeout.
TEST(AgentBarrier, NoNewMatchForTheStallLimitFailsEarly) {
  AgentConfig c = ConfigOf(Grid3x3(), 5);
  c.timing.ready_timeout = 600s;
  c.timing.start_stall = 30s;
  Agent a(c);
  a.matches = AllMatched(c);
  a.matches.neighbour_writers[1] = 0;  // agent 4
  a.matches.control = false;
  a.matches.participants_known = 3;
  a.Step();
  a.Step(20s);
  a.matches.control = true;  // a match: the clock starts again
  a.Step();
  a.Step(29s);
  EXPECT_FALSE(a.m.outbox().stop);
  a.Step(1s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line,
            "agent 5: start barrier not reached (nothing matched for 30 s): missing agent 4; (knows 3 other "
            "participants)");
  EXPECT_EQ(a.m.outbox().stop->code(), 3);
}

TEST(AgentBarrier, WithoutAStallLimitTheBarrierWaitsItsReadyTimeout) {
  AgentConfig c = ConfigOf(Grid3x3(), 5);
  c.timing.ready_timeout = 100s;
  c.timing.start_stall = Duration::zero();
  Agent a(c);
  a.matches = AllMatched(c);
  a.matches.neighbour_writers[1] = 0;
  a.Step();
  a.Step(99s);
  EXPECT_FALSE(a.m.outbox().stop);
  a.Step(2s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line.rfind("agent 5: start barrier not reached: missing agent 4;", 0), 0u)
      << a.m.outbox().stop->line;
}

// READY sent, then the source's control topics unmatch (it left, its ABORT lost): no GO can come,
// and the agent says so at once instead of waiting out its ready timeout.
TEST(AgentBarrier, TheSourceLeavingBeforeGoEndsTheWait) {
  AgentConfig c = ConfigOf(Grid3x3(), 5);
  c.timing.ready_timeout = 600s;
  Agent a(c);
  a.matches = AllMatched(c);
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kAwaitingGo);
  a.Step(10s);
  EXPECT_FALSE(a.m.outbox().stop);
  a.matches.control = false;
  a.Step(1s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line, "agent 5: the source left before GO (its control topics unmatched)");
  EXPECT_EQ(a.m.outbox().stop->code(), 3);
}

TEST(AgentBarrier, PerReceiverCountsTheInboxWriters) {
  AgentConfig c = ConfigOf(Grid3x3(), 5);
  c.per_receiver = true;
  Agent a(c);
  a.matches = AllMatched(c);
  a.matches.neighbour_writers = {3};  // one inbox, four in-neighbours
  a.Step();
  a.Step(31s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_NE(a.m.outbox().stop->line.find("1 in-neighbour(s) on inbox in agent-5;"), std::string::npos);
}

TEST(AgentBarrier, ARefusalBeforeGoIsBadInputAndAnAbortAFailure) {
  Agent refused(ConfigOf(Grid3x3(), 5));
  refused.matches = AllMatched(refused.config);
  refused.Step();
  refused.control.refused = "agent 5 is already process 77";
  refused.Step();
  ASSERT_TRUE(refused.m.outbox().stop);
  EXPECT_EQ(refused.m.outbox().stop->code(), 2);
  EXPECT_EQ(refused.m.outbox().stop->line, "agent 5: refusing to run: agent 5 is already process 77");

  Agent aborted(ConfigOf(Grid3x3(), 5));
  aborted.matches = AllMatched(aborted.config);
  aborted.control.abort = "monitor runs a different scenario";
  aborted.Step();
  ASSERT_TRUE(aborted.m.outbox().stop);
  EXPECT_EQ(aborted.m.outbox().stop->code(), 3);
  EXPECT_EQ(aborted.m.outbox().stop->line, "agent 5: run aborted: monitor runs a different scenario");
}

// The source gives up on a start this agent had not matched: its own line adds what it was
// missing, which says who did not discover whom.
TEST(AgentBarrier, AnAbortBeforeThisAgentMatchedSaysWhatItWasMissing) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.matches = AllMatched(a.config);
  a.matches.state_readers -= 1;
  a.control.abort = "start barrier not reached (nobody matched or became ready for 30 s): not ready: agent 5";
  a.Step();
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 3);
  EXPECT_EQ(a.m.outbox().stop->line,
            "agent 5: run aborted: start barrier not reached (nobody matched or became ready for 30 s): not ready: "
            "agent 5; agent 5 was missing 1 state reader(s)");
}

TEST(AgentBarrier, NoGoWithinTheReadyTimeoutFails) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.matches = AllMatched(a.config);
  a.Step();
  a.Step(30s);
  EXPECT_FALSE(a.m.outbox().stop);
  a.Step(1s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line, "agent 5: no GO from the source after the start barrier");
}

// Waiting to start, the main thread has nothing of its own to do often: matches and GO wake it.
// Once stepping it must look every republish interval.
TEST(AgentBarrier, TheMainThreadLooksRarelyUntilStepsStart) {
  Agent a(ConfigOf(Grid3x3(), 5));
  EXPECT_EQ(a.m.LookAgainWithin(), kStartLookEvery);
  a.matches = AllMatched(a.config);
  a.Step();
  ASSERT_EQ(a.m.phase(), AgentMachine::Phase::kAwaitingGo);
  EXPECT_EQ(a.m.LookAgainWithin(), kStartLookEvery);
  a.control.go = true;
  a.Step();
  ASSERT_EQ(a.m.phase(), AgentMachine::Phase::kStepping);
  EXPECT_EQ(a.m.LookAgainWithin(), kRepublishAfter);
  EXPECT_GT(kStartLookEvery, kRepublishAfter);
}

TEST(AgentBarrier, AStopSignalEndsWith128PlusTheSignal) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.m.OnTick(a.now, [&] {
    AgentTick t = a.Tick();
    t.stop_signal = 15;
    return t;
  }());
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 143);
}

TEST(AgentStepping, GoPublishesZ0AndItsRecord) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.matches = AllMatched(a.config);
  a.Step();
  a.control.go = true;
  a.Step();
  ASSERT_EQ(a.m.outbox().states.size(), 1u);
  EXPECT_EQ(a.m.outbox().states[0].step, 0);
  EXPECT_TRUE(SameBits(a.m.outbox().states[0].z, Grid3x3().graph.initial()[4]));
  EXPECT_TRUE(a.m.outbox().records.empty());  // batched
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: GO "));
}

TEST(AgentStepping, StepsOnceEveryInputOfTheStepIsIn) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  const auto& in = a.config.row.in;
  for (size_t lane = 0; lane + 1 < in.size(); ++lane)
    a.m.OnState(a.now, in[lane].from, lane, a.StateOf(in[lane].from, 0, 1.0));
  EXPECT_TRUE(a.m.outbox().states.empty());
  a.m.OnState(a.now, in.back().from, in.size() - 1, a.StateOf(in.back().from, 0, 1.0));
  ASSERT_EQ(a.m.outbox().states.size(), 1u);
  EXPECT_EQ(a.m.outbox().states[0].step, 1);
  EXPECT_EQ(a.m.state().k, 1);
}

TEST(AgentStepping, ALostSampleIsRecoveredFromTheNextOne) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  const auto& in = a.config.row.in;
  for (size_t lane = 0; lane < in.size(); ++lane) {
    if (lane != 0) a.m.OnState(a.now, in[lane].from, lane, a.StateOf(in[lane].from, 0, 1.0));
    a.m.OnState(a.now, in[lane].from, lane, a.StateOf(in[lane].from, 1, 1.0, 1.0));  // carries step 0
  }
  EXPECT_EQ(a.m.state().k, 2);
}

TEST(AgentStepping, ASampleTooFarAheadIsDroppedReportedOnceAndSummarised) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  const int from = a.config.row.in[0].from;
  a.m.OnState(a.now, from, 0, a.StateOf(from, 10, 1.0));
  a.m.OnState(a.now, from, 0, a.StateOf(from, 11, 1.0));
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: dropped a step too far ahead from agent 2 for step 10"));
  EXPECT_EQ(a.m.outbox().log.size(), 1u);
  a.control.shutdown = true;
  a.Step();
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 0);
  EXPECT_NE(a.m.outbox().stop->epilogue.find("dropped 2 bad sample(s) (2 too far ahead"), std::string::npos);
}

TEST(AgentStepping, SamplesOfAnotherRunOrTopicAreDropped) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  StateMsg other = a.StateOf(2, 0, 1.0);
  other.run = kRun + 1;
  a.m.OnState(a.now, 2, 0, other);
  a.m.OnState(a.now, 4, 1, a.StateOf(2, 0, 1.0));  // agent 2's state on state/4
  a.m.OnInbox(a.now, a.StateOf(7, 0, 1.0));        // agent 7 is no in-neighbour of 5
  EXPECT_TRUE(Said(a.m.outbox(), "dropped a sample of another run from state/2"));
  a.control.shutdown = true;
  a.Step();
  const std::string& summary = a.m.outbox().stop->epilogue;
  EXPECT_NE(summary.find("1 unexpected sender, 1 of another run, 1 naming another agent than its topic"),
            std::string::npos)
      << summary;
  EXPECT_EQ(a.m.state().k, 0);
}

TEST(AgentStepping, RepublishesItsStateWhenNoProgressForAWhile) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  a.Step(10ms);
  EXPECT_TRUE(a.m.outbox().states.empty());
  a.Step(15ms);
  ASSERT_EQ(a.m.outbox().states.size(), 1u);
  EXPECT_EQ(a.m.outbox().states[0].step, 0);
}

// A whole grid:3x3 network of machines, their samples handed from writer to readers in order,
// equals the reference simulator bit for bit.
TEST(AgentStepping, ANetworkOfMachinesEqualsTheSimulatorBitForBit) {
  const Scenario scenario = Grid3x3(60);
  const Trajectory reference = Simulate(scenario);
  std::vector<std::unique_ptr<Agent>> agents;
  for (int id = 1; id <= 9; ++id) agents.push_back(std::make_unique<Agent>(ConfigOf(scenario, id)));
  std::map<int, std::vector<double>> recorded;
  std::vector<StateMsg> wire;
  auto drain = [&](Agent& a) {
    for (const StateMsg& s : a.m.outbox().states) wire.push_back(s);
    for (const RecordMsg& r : a.m.outbox().records)
      recorded[static_cast<int>(r.agent)].insert(recorded[static_cast<int>(r.agent)].end(), r.values.begin(),
                                                 r.values.end());
    a.m.outbox().Clear();
  };
  for (auto& a : agents) {
    a->matches = AllMatched(a->config);
    a->Step();
    a->control.go = true;
    a->Step();
    drain(*a);
  }
  for (std::int64_t k = 0; k <= scenario.steps; ++k)
    agents[8]->m.OnSource(agents[8]->now, {kRun, k, scenario.profile.At(k, scenario.dt), {}});
  drain(*agents[8]);
  while (!wire.empty()) {
    const StateMsg s = wire.front();
    wire.erase(wire.begin());
    for (auto& a : agents)
      for (size_t lane = 0; lane < a->config.row.in.size(); ++lane)
        if (a->config.row.in[lane].from == static_cast<int>(s.agent)) {
          a->m.OnState(a->now, static_cast<int>(s.agent), lane, s);
          drain(*a);
        }
  }
  for (int id = 1; id <= 9; ++id) {
    ASSERT_EQ(recorded[id].size(), static_cast<size_t>(scenario.steps + 1)) << "agent " << id;
    for (std::int64_t k = 0; k <= scenario.steps; ++k)
      ASSERT_TRUE(SameBits(recorded[id][static_cast<size_t>(k)],
                           reference.z[static_cast<size_t>(k)][static_cast<size_t>(id - 1)]))
          << "agent " << id << " step " << k;
  }
}

TEST(AgentStepping, TheFirstRecordBatchIsStaggeredByTheAgentsShare) {
  const Scenario scenario = Grid3x3(200);
  Agent a(ConfigOf(scenario, 5));
  a.Start();
  a.m.outbox().Clear();
  std::vector<size_t> batches;
  for (std::int64_t k = 0; k < 200; ++k) {
    a.Feed(k, 0.5);
    for (const RecordMsg& r : a.m.outbox().records) batches.push_back(r.values.size());
    a.m.outbox().Clear();
  }
  ASSERT_GE(batches.size(), 3u);
  EXPECT_EQ(batches[0], StaggeredFirstBatch(5, 9));  // Z[0] to Z[35]
  EXPECT_LT(batches[0], kRecordBatch);
  EXPECT_EQ(batches[1], kRecordBatch);
}

TEST(AgentSupervision, ASilentNeighbourIsAFaultTheAgentLeavesWith) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  for (int i = 0; i < 4; ++i) {  // agent 2 keeps quiet, the others send their republished Z[0]
    a.now += 200ms;
    for (size_t lane = 1; lane < a.config.row.in.size(); ++lane)
      a.m.OnState(a.now, a.config.row.in[lane].from, lane, a.StateOf(a.config.row.in[lane].from, 0, 1.0));
    a.Step(0ms);
  }
  EXPECT_FALSE(a.m.outbox().stop);
  a.Step(10ms);
  ASSERT_TRUE(a.m.outbox().stop);
  const Stop& stop = *a.m.outbox().stop;
  EXPECT_EQ(stop.code(), 4);
  EXPECT_TRUE(stop.leave);
  EXPECT_TRUE(stop.abort);
  EXPECT_EQ(stop.line, "agent 5: agent 2 lost (silent for 0.8 s) at step 0");
  EXPECT_EQ(a.m.outbox().farewell_state.step, kLeavingStep);
  EXPECT_EQ(a.m.outbox().farewell_record.first_step, kLeavingStep);
}

TEST(AgentSupervision, ALeavingNeighbourOrSourceStopsTheAgentAtOnce) {
  Agent a(ConfigOf(Grid3x3(), 9));  // pinned
  a.Start();
  a.m.OnSource(a.now, {kRun, kLeavingStep, 0.0, {}});
  EXPECT_TRUE(a.m.outbox().wake);
  a.Step();
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line, "agent 9: the source left the run at step 0");

  Agent b(ConfigOf(Grid3x3(), 5));
  b.Start();
  b.m.OnNeighbourWritersGone(6);
  b.Step();
  ASSERT_TRUE(b.m.outbox().stop);
  EXPECT_EQ(b.m.outbox().stop->line, "agent 5: agent 6 left the run at step 0");
}

TEST(AgentSupervision, NoInputForTheTimeoutIsAStallEveryoneIsToldOf) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  a.Feed(0, 1.0);
  ASSERT_EQ(a.m.state().k, 1);
  for (int i = 0; i < 13 && !a.m.outbox().stop; ++i) {  // everyone alive; agent 8's Z[1] never comes
    a.now += 400ms;
    for (size_t lane = 0; lane < a.config.row.in.size(); ++lane) {
      const int from = a.config.row.in[lane].from;
      a.m.OnState(a.now, from, lane, a.StateOf(from, from == 8 ? 0 : 1, 1.0, 1.0));  // 8 repeats Z[0]
    }
    a.Step(0ms);
  }
  ASSERT_TRUE(a.m.outbox().stop);
  const Stop& stop = *a.m.outbox().stop;
  EXPECT_EQ(stop.code(), 3);
  EXPECT_TRUE(stop.abort);
  EXPECT_FALSE(stop.leave);
  EXPECT_EQ(stop.line, "agent 5: no state from agent 8 for step 1 after 5 s");
}

TEST(AgentSupervision, FinishedSaysSoOnceAndShutdownEndsTheProcessWell) {
  Agent a(ConfigOf(Grid3x3(3), 5));
  a.Start();
  for (std::int64_t k = 0; k < 3; ++k) a.Feed(k, 1.0);
  ASSERT_EQ(a.m.state().k, 3);
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kFinished);
  ASSERT_EQ(a.m.outbox().controls.size(), 1u);
  EXPECT_EQ(a.m.outbox().controls[0].kind, ControlOut::Kind::kFinished);
  EXPECT_EQ(a.m.outbox().controls[0].step, 3);
  a.m.outbox().Clear();
  a.Step();
  EXPECT_TRUE(a.m.outbox().controls.empty());
  a.control.shutdown = true;
  a.Step();
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 0);
  EXPECT_TRUE(a.m.outbox().stop->line.empty());
}

TEST(AgentSupervision, FinishedWithoutShutdownFailsAfterItsLimit) {
  Agent a(ConfigOf(Grid3x3(1), 5));
  a.Start();
  a.Feed(0, 1.0);
  const Duration limit = a.m.config().timing.ShutdownLimit();
  const Time finished = a.now;
  for (int i = 0; i < 60 && !a.m.outbox().stop; ++i) {
    a.Step(1s);
    a.m.OnMonitorBeat(a.now, false);
  }
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_GE(a.now - finished, limit);  // the source's own limits for the last FINISHED come first
  EXPECT_GT(limit, a.m.config().timing.SourceFinishLimit() + a.m.config().timing.MonitorFinishLimit());
  EXPECT_EQ(a.m.outbox().stop->line, "agent 5: finished step 1 but no SHUTDOWN from the source");
  EXPECT_EQ(a.m.outbox().stop->code(), 3);
}

TEST(AgentSupervision, TheMonitorGoneIsToldAndTheRunGoesOnUnlessRequired) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  a.m.OnMonitorWritersGone();
  a.m.OnTick(a.now, [&] {
    AgentTick t = a.Tick();
    t.health.monitor_writers = 0;
    return t;
  }());
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: the monitor left the run at step 0; the run goes on without it"));
  EXPECT_FALSE(a.m.outbox().stop);
  a.m.outbox().Clear();
  a.m.OnMonitorBeat(a.now, false);  // another monitor joins
  a.Step();
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: a monitor joined at step 0"));

  AgentConfig required = ConfigOf(Grid3x3(), 5);
  required.require_monitor = true;
  Agent b(required);
  b.Start();
  b.m.OnMonitorBeat(b.now, true);
  b.Step();
  ASSERT_TRUE(b.m.outbox().stop);
  EXPECT_EQ(b.m.outbox().stop->line, "agent 5: the monitor left the run at step 0");
  EXPECT_EQ(b.m.outbox().stop->code(), 4);
}

TEST(AgentSupervision, ADdsFailureIsAFault) {
  Agent a(ConfigOf(Grid3x3(), 5));
  a.Start();
  a.m.OnTick(a.now, [&] {
    AgentTick t = a.Tick();
    t.health.dds_failure = "writing inbox in agent-2 failed: Interprocess mutex timeout";
    return t;
  }());
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line, "agent 5: writing inbox in agent-2 failed: Interprocess mutex timeout");
  EXPECT_EQ(a.m.outbox().stop->code(), 4);
}

AgentConfig Waiting(int id) {
  AgentConfig c = ConfigOf(Grid3x3(), id);
  c.wait_on_fault = true;
  return c;
}

TEST(AgentPause, ALostNeighbourIsAPauseRequestNotAFault) {
  Agent a(Waiting(5));
  a.Start();
  a.m.OnNeighbourWritersGone(6);
  EXPECT_TRUE(a.m.outbox().wake);
  a.Step();
  EXPECT_FALSE(a.m.outbox().stop);
  ASSERT_EQ(a.m.outbox().controls.size(), 1u);
  const ControlOut& pause = a.m.outbox().controls[0];
  EXPECT_EQ(pause.kind, ControlOut::Kind::kPause);
  EXPECT_EQ(pause.agent, 6u);
  EXPECT_EQ(pause.text, "agent 5: agent 6 left the run at step 0");
  a.m.outbox().Clear();
  a.m.OnNeighbourWritersGone(6);  // once per loss
  a.Step();
  EXPECT_TRUE(a.m.outbox().controls.empty());
}

TEST(AgentPause, APauseAnnouncedPublishesWhatTheAgentHoldsAndHoldsItsTimeouts) {
  Agent a(Waiting(5));
  a.Start();
  a.m.OnState(a.now, 6, 2, a.StateOf(6, 0, 0.25));
  a.control.pauses = {{6, 1, "agent 5: agent 6 left the run at step 0"}};
  a.Step();
  ASSERT_EQ(a.m.outbox().custody.size(), 1u);
  const CustodyMsg& c = a.m.outbox().custody[0];
  EXPECT_EQ(c.pause, 1u);
  EXPECT_EQ(c.agent, 6u);
  EXPECT_EQ(c.held.holder, 5);
  EXPECT_TRUE(c.held.any);
  EXPECT_TRUE(SameBits(c.held.state.z, 0.25));
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: paused at step 0: agent 5: agent 6 left the run at step 0; waiting up to "
                                 "120 s for `dsr-agent --id 6 --resume`"));
  a.Step(100s);  // no stall while paused
  EXPECT_FALSE(a.m.outbox().stop);
  a.control.pauses.clear();
  a.Step();
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: agent 6 resumed; going on from step 0"));
  EXPECT_FALSE(a.m.outbox().stop);
}

TEST(AgentPause, APauseWithNeitherResumeNorAbortEnds) {
  Agent a(Waiting(5));
  a.Start();
  a.control.pauses = {{6, 1, "lost"}};
  a.Step();
  a.Step(129s);
  EXPECT_FALSE(a.m.outbox().stop);
  a.Step(2s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->line, "agent 5: paused for 131 s with neither RESUME nor ABORT from the source");
  EXPECT_TRUE(a.m.outbox().stop->abort);
}

TEST(AgentPause, ALostNeighbourHeardAgainIsReportedOnce) {
  Agent a(Waiting(5));
  a.Start();
  a.m.OnNeighbourWritersGone(2);
  a.Step();
  a.m.outbox().Clear();
  a.m.OnState(a.now, 2, 0, a.StateOf(2, 0, 1.0));
  a.Step();
  ASSERT_EQ(a.m.outbox().controls.size(), 1u);
  EXPECT_EQ(a.m.outbox().controls[0].kind, ControlOut::Kind::kResume);
  EXPECT_EQ(a.m.outbox().controls[0].agent, 2u);
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: agent 2 heard again: it was not lost"));
}

// The window summaries among what an agent sent.
std::vector<ControlOut> Summaries(const AgentOutbox& out) {
  std::vector<ControlOut> sent;
  for (const ControlOut& c : out.controls)
    if (c.kind == ControlOut::Kind::kSummary) sent.push_back(c);
  return sent;
}

AgentConfig Resuming(int id) {
  AgentConfig c = Waiting(id);
  c.resume = true;
  return c;
}

CustodyMsg HeldBy(int holder, int agent, std::uint32_t pause, std::int64_t k) {
  CustodyMsg c;
  c.run = kRun;
  c.pause = pause;
  c.agent = static_cast<std::uint32_t>(agent);
  c.held.holder = holder;
  c.held.any = true;
  c.held.state = DsrState{k, 0.5, 0.25, 0.125};
  c.held.first = 0;
  for (std::int64_t m = 0; m <= k; ++m) c.held.values.push_back(m == k ? 0.5 : m == k - 1 ? 0.25 : 0.1 * static_cast<double>(m));
  return c;
}

TEST(AgentResume, TakesTheStateItsListenersAgreeOnAndResendsTheRecord) {
  Agent a(Resuming(5));  // listeners of 5: agents 2, 4, 6, 8
  a.matches = AllMatched(a.config);
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kAwaitingCustody);
  a.control.pauses = {{5, 2, "lost"}};
  for (int holder : {2, 4, 6}) a.m.OnCustody(HeldBy(holder, 5, 2, 7));
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kAwaitingCustody);
  a.m.OnCustody(HeldBy(8, 5, 2, 7));
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kAwaitingResume);
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: resuming from step 7 as agent 2 holds it (Z[0..7] for the record)"));
  a.m.outbox().Clear();
  a.control.resumed = true;
  a.Step();
  EXPECT_EQ(a.m.phase(), Phase::kStepping);
  ASSERT_EQ(a.m.outbox().states.size(), 1u);
  EXPECT_EQ(a.m.outbox().states[0].step, 7);
  ASSERT_EQ(a.m.outbox().records.size(), 1u);
  EXPECT_EQ(a.m.outbox().records[0].first_step, 0);
  EXPECT_EQ(a.m.outbox().records[0].values.size(), 8u);
}

// --beta adaptive: the summaries of the windows that ended before the resume step died with the
// lost process if it had not sent them; lockstep waits for each. The resumed agent says it has
// none of the undecided ones (an empty summary); its own first window, short, comes as it ends.
TEST(AgentResume, AnAdaptiveAgentSendsAnEmptySummaryOfEachUndecidedWindowBeforeItsStep) {
  ScenarioOptions o;
  o.graph = "grid:3x3";
  o.steps = 40;
  o.adaptive_beta = true;
  AgentConfig c = ConfigOf(Scenario::Build(o), 5);
  c.wait_on_fault = true;
  c.resume = true;
  Agent a(c);
  a.matches = AllMatched(a.config);
  a.Step();
  a.control.pauses = {{5, 2, "lost"}};
  for (int holder : {2, 4, 6, 8}) a.m.OnCustody(HeldBy(holder, 5, 2, 17));  // windows 0..2 ended before
  a.Step();
  ASSERT_EQ(a.m.phase(), Phase::kAwaitingResume);
  a.m.outbox().Clear();
  a.control.resumed = true;
  a.control.beta_decided_through = 0;
  a.control.beta_schedule_words = PackSchedule(BetaSchedule{BetaSwitch{0, 0.0}});
  a.Step();
  ASSERT_EQ(a.m.phase(), Phase::kStepping);
  std::vector<std::int64_t> windows;
  for (const ControlOut& summary : Summaries(a.m.outbox())) {
    windows.push_back(summary.step);
    const std::optional<StalenessCounts> counts = UnpackSummary(summary.words);
    ASSERT_TRUE(counts);
    EXPECT_EQ(counts->Total(), 0);
  }
  EXPECT_EQ(windows, (std::vector<std::int64_t>{1, 2})) << "window 0 is decided, window 3 is its own";
}

TEST(AgentResume, RefusedWhenTheRunIsNotPausedForIt) {
  Agent a(Resuming(5));
  a.matches = AllMatched(a.config);
  a.Step();
  a.Step(31s);
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 2);
  EXPECT_EQ(a.m.outbox().stop->line,
            "agent 5: cannot resume: run test is not paused for agent 5 after 30 s (its processes need "
            "--on-fault wait, and the loss must be detected first)");
}

TEST(AgentResume, ListenersThatDisagreeStopIt) {
  Agent a(Resuming(5));
  a.matches = AllMatched(a.config);
  a.Step();
  a.control.pauses = {{5, 1, "lost"}};
  for (int holder : {2, 4, 6}) a.m.OnCustody(HeldBy(holder, 5, 1, 7));
  CustodyMsg other = HeldBy(8, 5, 1, 7);
  other.held.values[3] = 9.0;
  a.m.OnCustody(other);
  a.Step();
  ASSERT_TRUE(a.m.outbox().stop);
  EXPECT_EQ(a.m.outbox().stop->code(), 3);
  EXPECT_NE(a.m.outbox().stop->line.find("agent 5: cannot resume: the listeners of agent 5 disagree"),
            std::string::npos);
}

TEST(AgentRealTime, TheClockStepsWithTheNewestInputsAndCountsTheirAge) {
  AgentConfig c = ConfigOf(Grid3x3(4), 5);
  c.realtime = true;
  Agent a(c);
  a.Start();
  a.m.OnState(a.now, 2, 0, a.StateOf(2, 0, 1.0));
  a.m.OnState(a.now, 2, 0, a.StateOf(2, 2, 2.0));
  a.m.OnState(a.now, 2, 0, a.StateOf(2, 1, 3.0));  // older than what is held: ignored
  EXPECT_TRUE(a.m.outbox().states.empty());  // no stepping on samples in real time
  a.m.OnClockTick(a.now, false);
  a.m.OnClockTick(a.now, true);
  ASSERT_EQ(a.m.outbox().states.size(), 2u);
  EXPECT_EQ(a.m.outbox().states[1].step, 2);
  a.m.OnClockDone();
  ASSERT_TRUE(a.m.outbox().report);
  const ReportMsg& r = *a.m.outbox().report;
  EXPECT_EQ(r.updates, 2);
  EXPECT_EQ(r.late, 1);
  EXPECT_EQ(r.stale_inputs, 8);
  // Agent 2 held step 2 at k = 0 and 1 (stale -2, -1); agents 4, 6, 8 nothing: k + 1 each.
  EXPECT_EQ(r.stale_sum, -2 - 1 + 3 * (1 + 2));
  EXPECT_EQ(r.fresh_inputs, 0);
  // Per staleness: the two of agent 2 newer than k, three 1 old (k = 0), three 2 old (k = 1).
  StalenessHistogram::Counts counts{};
  counts[StalenessHistogram::BucketOf(-1)] = 2;
  counts[StalenessHistogram::BucketOf(1)] = 3;
  counts[StalenessHistogram::BucketOf(2)] = 3;
  EXPECT_EQ(r.stale_counts, counts);
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: real time: 1 of 4 updates late (25%)"));
}

TEST(AgentRealTime, SaysTheLateUpdatesOfEveryMinuteOfItsClock) {
  AgentConfig c = ConfigOf(Grid3x3(400), 5);
  c.realtime = true;
  c.dt = 0.5;  // 120 updates a minute
  Agent a(c);
  a.Start();
  ASSERT_EQ(a.m.UpdatesPerMinute(), 120);
  auto minute_lines = [&] {
    int lines = 0;
    for (const LogLine& line : a.m.outbox().log) lines += line.text.find(": real time: minute ") != std::string::npos;
    return lines;
  };
  // Minute 1: updates 0, 10, ..., 110 late; minute 2: none; minute 3: the first 7 of the minute.
  for (int u = 0; u < 360; ++u) {
    a.m.OnClockTick(a.now, u < 120 ? u % 10 == 0 : u >= 240 && u < 247);
    if (u == 118) {
      EXPECT_EQ(minute_lines(), 0) << "a line before the minute was over";
    }
  }
  EXPECT_EQ(minute_lines(), 3);
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: real time: minute 1: 12 of 120 updates late"));
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: real time: minute 2: 0 of 120 updates late"));
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: real time: minute 3: 7 of 120 updates late"));
}

TEST(AgentRealTime, TheClockWatchesItsPeersEveryTenMilliseconds) {
  AgentConfig c = ConfigOf(Grid3x3(4), 5);
  c.realtime = true;
  Agent a(c);
  a.Start();
  EXPECT_FALSE(a.m.WatchDue(a.now + 9ms));
  EXPECT_TRUE(a.m.WatchDue(a.now + 10ms));
  a.m.OnWatch(a.now + 900ms, {});
  EXPECT_TRUE(a.m.Stopping());  // every neighbour silent past 0.8 s
}

// --- Delayed lockstep (--delay-steps, --delay-dist, --loss) ---

Scenario Delayed(const std::string& graph, long long steps, void (*edit)(ScenarioOptions&)) {
  ScenarioOptions o;
  o.graph = graph;
  o.steps = steps;
  o.beta = 0.3;  // stable at every delay below
  edit(o);
  return Scenario::Build(o);
}

// Every agent of `scenario` as a machine; each state sample handed to its listeners in a seeded
// random order (any order a network may deliver within the window), the source's Zs up front.
// Returns the trajectory their record batches make.
std::map<int, std::vector<double>> RunNetworkOfMachines(const Scenario& scenario, unsigned order_seed) {
  const int n = scenario.graph.size();
  std::vector<std::unique_ptr<Agent>> agents;
  for (int id = 1; id <= n; ++id) agents.push_back(std::make_unique<Agent>(ConfigOf(scenario, id)));
  std::map<int, std::vector<double>> recorded;
  std::vector<StateMsg> wire;
  auto drain = [&](Agent& a) {
    for (const StateMsg& s : a.m.outbox().states) wire.push_back(s);
    for (const RecordMsg& r : a.m.outbox().records)
      recorded[static_cast<int>(r.agent)].insert(recorded[static_cast<int>(r.agent)].end(), r.values.begin(),
                                                 r.values.end());
    EXPECT_FALSE(Said(a.m.outbox(), "dropped"));  // the window holds every sample
    a.m.outbox().Clear();
  };
  for (auto& a : agents) {
    a->matches = AllMatched(a->config);
    a->Step();
    a->control.go = true;
    a->Step();
    drain(*a);
  }
  for (auto& a : agents)
    if (a->config.pinned()) {
      for (std::int64_t k = 0; k <= scenario.steps; ++k) a->m.OnSource(a->now, {kRun, k, scenario.profile.At(k, scenario.dt), {}});
      drain(*a);
    }
  std::mt19937 order(order_seed);
  while (!wire.empty()) {
    const size_t pick = std::uniform_int_distribution<size_t>(0, wire.size() - 1)(order);
    const StateMsg s = wire[pick];
    wire.erase(wire.begin() + static_cast<std::ptrdiff_t>(pick));
    for (auto& a : agents)
      for (size_t lane = 0; lane < a->config.row.in.size(); ++lane)
        if (a->config.row.in[lane].from == static_cast<int>(s.agent)) {
          a->m.OnState(a->now, static_cast<int>(s.agent), lane, s);
          drain(*a);
        }
  }
  return recorded;
}

void ExpectSimulatorsBits(const Scenario& scenario, const std::map<int, std::vector<double>>& recorded) {
  const Trajectory reference = Simulate(scenario);
  for (int id = 1; id <= scenario.graph.size(); ++id) {
    const auto found = recorded.find(id);
    ASSERT_TRUE(found != recorded.end()) << "agent " << id << " recorded nothing";
    ASSERT_EQ(found->second.size(), static_cast<size_t>(scenario.steps + 1)) << "agent " << id;
    for (std::int64_t k = 0; k <= scenario.steps; ++k)
      ASSERT_TRUE(SameBits(found->second[static_cast<size_t>(k)],
                           reference.z[static_cast<size_t>(k)][static_cast<size_t>(id - 1)]))
          << "agent " << id << " step " << k;
  }
}

const std::string kDirected6 = DSR_TEST_DATA "/directed6.txt";

TEST(AgentDelayedLockstep, ANetworkOfMachinesEqualsTheDelayedSimulatorBitForBit) {
  const struct {
    std::string graph;
    void (*edit)(ScenarioOptions&);
  } cases[] = {
      {"grid:3x3", [](ScenarioOptions& o) { o.delay_steps = 2; }},
      {kDirected6, [](ScenarioOptions& o) { o.delay_steps = 2; }},
      {kDirected6, [](ScenarioOptions& o) { o.delay_steps = 4; }},
      {"grid:3x3", [](ScenarioOptions& o) { o.delay_steps = 1, o.loss = 0.2, o.seed = 5; }},
      {kDirected6, [](ScenarioOptions& o) { o.loss = 0.3; }},
  };
  for (const auto& c : cases) {
    const Scenario scenario = Delayed(c.graph, 80, c.edit);
    for (unsigned order : {1u, 2u}) {
      SCOPED_TRACE(c.graph + ", delay " + std::to_string(scenario.delivery.delay_steps) + ", loss " +
                   std::to_string(scenario.delivery.loss) + ", order " + std::to_string(order));
      ExpectSimulatorsBits(scenario, RunNetworkOfMachines(scenario, order));
    }
    EXPECT_NE(Simulate(scenario).z.back(), Simulate(Delayed(c.graph, 80, [](ScenarioOptions&) {})).z.back());
  }
}

TEST(AgentDelayedLockstep, ADelayDistributionToo) {
  const std::string file = ::testing::TempDir() + "/agent_delay_dist.txt";
  std::ofstream(file) << "0 0.3\n1 0.3\n3 0.4\n";
  ScenarioOptions o;
  o.graph = kDirected6;
  o.steps = 80;
  o.beta = 0.3;
  o.delay_dist = file;
  o.seed = 9;
  const Scenario scenario = Scenario::Build(o);
  ExpectSimulatorsBits(scenario, RunNetworkOfMachines(scenario, 3));
}

TEST(AgentDelayedLockstep, StepsKOnceItHoldsItsNeighboursStepKMinusD) {
  Agent a(ConfigOf(Delayed("grid:3x3", 20, [](ScenarioOptions& o) { o.delay_steps = 2; }), 5));
  a.Start();
  a.Feed(0, 1.0);  // steps 0, 1 and 2 use the neighbours' Z[0]
  EXPECT_EQ(a.m.state().k, 3);
  EXPECT_EQ(a.m.outbox().states.size(), 3u);
  a.Feed(1, 1.0);  // step 3
  EXPECT_EQ(a.m.state().k, 4);
  a.Feed(3, 1.0);  // Z[3] and, as its previous, Z[2]: steps 4 and 5
  EXPECT_EQ(a.m.state().k, 6);
}

TEST(AgentDelayedLockstep, TheWindowGrowsWithTheDelay) {
  // grid:3x3: every in-neighbour one link back, so (1 + 1) (D + 1) steps.
  const AgentConfig c = ConfigOf(Delayed("grid:3x3", 40, [](ScenarioOptions& o) { o.delay_steps = 2; }), 5);
  EXPECT_EQ(c.window, 6);
  Agent a(c);
  a.Start();
  const int from = c.row.in[0].from;
  a.m.OnState(a.now, from, 0, a.StateOf(from, 5, 1.0));
  EXPECT_TRUE(a.m.outbox().log.empty());
  a.m.OnState(a.now, from, 0, a.StateOf(from, 6, 1.0));
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: dropped a step too far ahead from agent " + std::to_string(from) + " for step 6"));
}

// ---- Vector states (--dim 2) ----

// A two-component agent: x in the scalar fields, y in the `*_more` ones.
StateMsg PlanarState(int agent, std::int64_t step, double x, double y, double x_prev, double y_prev) {
  StateMsg s{kRun, static_cast<std::uint32_t>(agent), step, x, x_prev, 0.0, {}, {}, {}};
  s.z_more.count = s.z_prev_more.count = s.v_prev_more.count = 1;
  s.z_more.values[0] = y;
  s.z_prev_more.values[0] = y_prev;
  return s;
}

SourceMsg PlanarSource(std::int64_t step, double x, double y) {
  SourceMsg s{kRun, step, x, {}};
  s.zs_more.count = 1;
  s.zs_more.values[0] = y;
  return s;
}

// The inputs of step k, lane by lane: component x and y differ, so a mix-up shows.
double InputX(std::int64_t k, size_t lane) { return 0.001 * static_cast<double>(k) + 0.01 * static_cast<double>(lane); }
double InputY(std::int64_t k, size_t lane) { return -0.002 * static_cast<double>(k) + 0.03 / (1.0 + static_cast<double>(lane)); }

// Step k's inputs to a D = 2 machine and to the two scalar machines fed its components x and y.
void FeedPlanarAndScalars(Agent& planar, Agent& x, Agent& y, std::int64_t k, double zs_x, double zs_y) {
  const auto& in = planar.config.row.in;
  for (size_t lane = 0; lane < in.size(); ++lane) {
    const int from = in[lane].from;
    const double x_prev = k > 0 ? InputX(k - 1, lane) : 0.0, y_prev = k > 0 ? InputY(k - 1, lane) : 0.0;
    planar.m.OnState(planar.now, from, lane, PlanarState(from, k, InputX(k, lane), InputY(k, lane), x_prev, y_prev));
    x.m.OnState(x.now, from, lane, x.StateOf(from, k, InputX(k, lane), x_prev));
    y.m.OnState(y.now, from, lane, y.StateOf(from, k, InputY(k, lane), y_prev));
  }
  planar.m.OnSource(planar.now, PlanarSource(k, zs_x, zs_y));
  x.m.OnSource(x.now, {kRun, k, zs_x, {}});
  y.m.OnSource(y.now, {kRun, k, zs_y, {}});
}

int PinnedAgent(const Scenario& s) {
  for (const AgentRow& row : s.graph.rows())
    if (row.source_weight != 0.0) return row.id;
  return 0;
}

TEST(AgentVector, EachComponentStepsAsTheScalarMachineFedThatComponent) {
  const Scenario s = Grid3x3(12);
  const int id = PinnedAgent(s);  // the source's value is stepped too
  AgentConfig planar_config = AgentConfig::For(s, id, {s});
  planar_config.run = kRun;
  planar_config.run_id = "test";
  ASSERT_EQ(planar_config.dim(), 2);
  Agent planar(planar_config), x(ConfigOf(s, id)), y(ConfigOf(s, id));
  planar.Start();
  x.Start();
  y.Start();
  for (std::int64_t k = 0; k < 12; ++k) FeedPlanarAndScalars(planar, x, y, k, 0.02, -0.004 * static_cast<double>(k));
  ASSERT_EQ(planar.m.state().k, 12);
  for (const auto& [component, scalar] : {std::pair<int, const Agent*>{0, &x}, {1, &y}}) {
    const DsrState& got = planar.m.state(component);
    const DsrState& want = scalar->m.state();
    EXPECT_TRUE(SameBits(got.z, want.z)) << "component " << component;
    EXPECT_TRUE(SameBits(got.z_prev, want.z_prev)) << "component " << component;
    EXPECT_TRUE(SameBits(got.v_prev, want.v_prev)) << "component " << component;
  }
  // Every published state carries both components; the record has a batch per component.
  const AgentOutbox& out = planar.m.outbox();
  ExpectStatesOfBothComponents(out, x.m.outbox(), y.m.outbox(), 12);
  // Each batch due: x's, then y's of the same steps, y's values those of the scalar machine's.
  const std::vector<RecordMsg>& scalar_y = y.m.outbox().records;
  ASSERT_EQ(out.records.size(), 2 * scalar_y.size());
  for (size_t b = 0; b < scalar_y.size(); ++b) {
    EXPECT_EQ(out.records[2 * b].component, 0u);
    EXPECT_EQ(out.records[2 * b + 1].component, 1u);
    EXPECT_EQ(out.records[2 * b + 1].first_step, scalar_y[b].first_step);
    EXPECT_EQ(out.records[2 * b + 1].values, scalar_y[b].values);
  }
}

TEST(AgentVector, ASampleWithoutEveryComponentIsRefusedWhole) {
  const Scenario s = Grid3x3(5);
  AgentConfig c = AgentConfig::For(s, PinnedAgent(s), {s});
  c.run = kRun;
  c.run_id = "test";
  Agent a(c);
  a.Start();
  const auto& in = c.row.in;
  for (size_t lane = 0; lane < in.size(); ++lane)  // scalar samples: no y
    a.m.OnState(a.now, in[lane].from, lane, a.StateOf(in[lane].from, 0, 0.5));
  a.m.OnSource(a.now, {kRun, 0, 0.02, {}});
  EXPECT_EQ(a.m.state().k, 0) << "stepped on samples missing a component";
  for (size_t lane = 0; lane < in.size(); ++lane)
    a.m.OnState(a.now, in[lane].from, lane, PlanarState(in[lane].from, 0, 0.5, 0.25, 0.0, 0.0));
  a.m.OnSource(a.now, PlanarSource(0, 0.02, 0.01));
  EXPECT_EQ(a.m.state().k, 1);
}

// Under a delivery model each component has its own delay lines, drawing the same deliveries:
// the planar machine equals the scalar ones fed each component.
TEST(AgentVector, DelayedComponentsStepAsTheScalarMachines) {
  ScenarioOptions o;
  o.graph = "grid:3x3";
  o.steps = 15;
  o.beta = 0.3;
  o.delay_steps = 1;
  o.loss = 0.3;
  o.seed = 7;
  const Scenario s = Scenario::Build(o);
  const int id = PinnedAgent(s);
  AgentConfig c = AgentConfig::For(s, id, {s});
  c.run = kRun;
  c.run_id = "test";
  Agent planar(c), x(ConfigOf(s, id)), y(ConfigOf(s, id));
  planar.Start();
  x.Start();
  y.Start();
  for (std::int64_t k = 0; k < 15; ++k) FeedPlanarAndScalars(planar, x, y, k, 0.02, 0.001 * static_cast<double>(k));
  ASSERT_EQ(planar.m.state().k, x.m.state().k);
  ASSERT_GT(planar.m.state().k, 10);
  EXPECT_TRUE(SameBits(planar.m.state(0).z, x.m.state().z));
  EXPECT_TRUE(SameBits(planar.m.state(1).z, y.m.state().z));
  EXPECT_TRUE(SameBits(planar.m.state(1).v_prev, y.m.state().v_prev));
}

// Real time, the pinned agent of a scenario three times over, started: a D = 2 machine and the
// scalar machines of its x and of its y.
struct RealTimePlanar {
  explicit RealTimePlanar(const Scenario& s)
      : config(PlanarConfig(s)), planar(config), x(ScalarConfig(s)), y(ScalarConfig(s)) {
    planar.Start();
    x.Start();
    y.Start();
  }
  static AgentConfig PlanarConfig(const Scenario& s) {
    AgentConfig c = AgentConfig::For(s, PinnedAgent(s), {s});
    c.run = kRun;
    c.run_id = "test";
    c.realtime = true;
    return c;
  }
  static AgentConfig ScalarConfig(const Scenario& s) {
    AgentConfig c = ConfigOf(s, PinnedAgent(s));
    c.realtime = true;
    return c;
  }
  AgentConfig config;
  Agent planar, x, y;
};

// Real time (--mode realtime): the clock's update steps every component with the newest sample
// held of each in-neighbour and of the source, a sample's components together; each component
// as the scalar clock fed that component. Some lanes fall silent, samples come late and out of
// order, so the inputs of a tick are of different steps.
TEST(AgentVector, TheRealTimeClockStepsEachComponentAsTheScalarClock) {
  RealTimePlanar agents(Grid3x3(30));
  Agent &planar = agents.planar, &x = agents.x, &y = agents.y;
  std::mt19937 draw(11);
  const auto& in = agents.config.row.in;
  for (std::int64_t k = 0; k < 30; ++k) {
    for (size_t lane = 0; lane < in.size(); ++lane) {
      const std::int64_t step = std::max<std::int64_t>(0, k - static_cast<std::int64_t>(draw() % 4));
      if (draw() % 3 == 0) continue;  // nothing from this lane at this tick
      const int from = in[lane].from;
      planar.m.OnState(planar.now, from, lane, PlanarState(from, step, InputX(step, lane), InputY(step, lane), 0.0, 0.0));
      x.m.OnState(x.now, from, lane, x.StateOf(from, step, InputX(step, lane)));
      y.m.OnState(y.now, from, lane, y.StateOf(from, step, InputY(step, lane)));
    }
    if (draw() % 2 == 0) {
      const std::int64_t step = std::max<std::int64_t>(0, k - static_cast<std::int64_t>(draw() % 3));
      const double zs_x = 0.02, zs_y = 0.001 * static_cast<double>(step);
      planar.m.OnSource(planar.now, PlanarSource(step, zs_x, zs_y));
      x.m.OnSource(x.now, {kRun, step, zs_x, {}});
      y.m.OnSource(y.now, {kRun, step, zs_y, {}});
    }
    planar.m.OnClockTick(planar.now, false);
    x.m.OnClockTick(x.now, false);
    y.m.OnClockTick(y.now, false);
    for (const auto& [component, one] : {std::pair<int, const Agent*>{0, &x}, {1, &y}}) {
      const DsrState& got = planar.m.state(component);
      const DsrState& want = one->m.state();
      ASSERT_EQ(got.k, want.k);
      EXPECT_TRUE(SameBits(got.z, want.z)) << "component " << component << " at k = " << k;
      EXPECT_TRUE(SameBits(got.z_prev, want.z_prev)) << "component " << component << " at k = " << k;
      EXPECT_TRUE(SameBits(got.v_prev, want.v_prev)) << "component " << component << " at k = " << k;
    }
  }
  // Every state published carries both components, as the scalar clocks published them.
  const AgentOutbox& out = planar.m.outbox();
  ExpectStatesOfBothComponents(out, x.m.outbox(), y.m.outbox(), 30);
  EXPECT_EQ(out.records.size(), 2 * y.m.outbox().records.size());
}

// In real time too a sample of another width (or a component not finite) is garbage: dropped
// whole, the newest held input unchanged.
TEST(AgentVector, TheRealTimeClockRefusesASampleWithoutEveryComponent) {
  RealTimePlanar agents(Grid3x3(5));
  Agent &planar = agents.planar, &x = agents.x, &y = agents.y;
  const auto& in = agents.config.row.in;
  for (size_t lane = 0; lane < in.size(); ++lane) {
    const int from = in[lane].from;
    planar.m.OnState(planar.now, from, lane, PlanarState(from, 0, 0.5, 0.25, 0.0, 0.0));
    planar.m.OnState(planar.now, from, lane, planar.StateOf(from, 1, 9.0));  // no y: refused
    StateMsg not_finite = PlanarState(from, 2, 9.0, std::nan(""), 0.0, 0.0);
    planar.m.OnState(planar.now, from, lane, not_finite);
    x.m.OnState(x.now, from, lane, x.StateOf(from, 0, 0.5));
    y.m.OnState(y.now, from, lane, y.StateOf(from, 0, 0.25));
  }
  planar.m.OnSource(planar.now, PlanarSource(0, 0.02, 0.01));
  planar.m.OnSource(planar.now, {kRun, 1, 9.0, {}});  // no y: refused
  x.m.OnSource(x.now, {kRun, 0, 0.02, {}});
  y.m.OnSource(y.now, {kRun, 0, 0.01, {}});
  planar.m.OnClockTick(planar.now, false);
  x.m.OnClockTick(x.now, false);
  y.m.OnClockTick(y.now, false);
  EXPECT_TRUE(SameBits(planar.m.state(0).z, x.m.state().z));
  EXPECT_TRUE(SameBits(planar.m.state(1).z, y.m.state().z));
  EXPECT_TRUE(Said(planar.m.outbox(), "dropped a non-finite value from agent")) << "the refusals not reported";
}

}  // namespace
}  // namespace dsr::protocol

namespace dsr::protocol {
namespace {

// --beta adaptive: a network of machines, their summaries decided by the rule the source runs
// and the verdicts handed back on their control view, equals dsr-sim --beta adaptive bit for bit;
// and no agent computes the step a verdict takes effect at before it has that verdict.
TEST(AgentAdaptiveBeta, ANetworkOfMachinesWithTheRuleEqualsTheAdaptiveSimulatorBitForBit) {
  for (int delay : {0, 2}) {
    SCOPED_TRACE("delay " + std::to_string(delay));
    ScenarioOptions o;
    o.graph = "grid:3x3";
    o.steps = 60;
    o.delay_steps = delay;
    o.adaptive_beta = true;
    const Scenario scenario = Scenario::Build(o);
    AdaptiveBetaRule rule = MakeAdaptiveBetaRule(scenario);
    std::vector<std::unique_ptr<Agent>> agents;
    for (int id = 1; id <= 9; ++id) agents.push_back(std::make_unique<Agent>(ConfigOf(scenario, id)));
    std::map<int, std::vector<double>> recorded;
    std::map<std::int64_t, std::vector<std::optional<StalenessSummary>>> summaries;
    std::vector<StateMsg> wire;
    auto drain = [&](Agent& a) {
      for (const StateMsg& s : a.m.outbox().states) wire.push_back(s);
      for (const RecordMsg& r : a.m.outbox().records)
        recorded[static_cast<int>(r.agent)].insert(recorded[static_cast<int>(r.agent)].end(), r.values.begin(),
                                                   r.values.end());
      for (const ControlOut& c : a.m.outbox().controls) {
        if (c.kind != ControlOut::Kind::kSummary) continue;
        auto& places = summaries[c.step];
        places.resize(9);
        places[static_cast<size_t>(a.config.id - 1)] =
            StalenessSummary{a.config.id, c.step, *UnpackSummary(c.words)};
      }
      a.m.outbox().Clear();
    };
    for (auto& a : agents) {
      a->matches = AllMatched(a->config);
      a->Step();
      a->control.go = true;
      a->Step();
      drain(*a);
    }
    for (auto& a : agents)
      if (a->config.pinned()) {
        for (std::int64_t k = 0; k <= scenario.steps; ++k)
          a->m.OnSource(a->now, {kRun, k, scenario.profile.At(k, scenario.dt), {}});
        drain(*a);
      }
    std::int64_t decided = -1;
    for (int round = 0; round < 1000; ++round) {
      while (!wire.empty()) {
        const StateMsg s = wire.front();
        wire.erase(wire.begin());
        for (auto& a : agents)
          for (size_t lane = 0; lane < a->config.row.in.size(); ++lane)
            if (a->config.row.in[lane].from == static_cast<int>(s.agent)) {
              a->m.OnState(a->now, static_cast<int>(s.agent), lane, s);
              drain(*a);
            }
      }
      // Every agent waits at (w + 1) W + lead for window w's verdict.
      for (auto& a : agents)
        EXPECT_LE(a->m.state().k, (decided + 2) * 5 + 5) << "agent " << a->config.id << " ran past its verdict";
      const auto next = summaries.find(decided + 1);
      if (next == summaries.end() || std::any_of(next->second.begin(), next->second.end(),
                                                 [](const auto& p) { return !p.has_value(); }))
        break;
      rule.Decide(decided + 1, next->second);
      ++decided;
      for (auto& a : agents) {
        a->control.beta_decided_through = decided;
        a->control.beta_schedule_words = PackSchedule(rule.schedule());
        a->Step();
        drain(*a);
      }
    }
    EXPECT_GE(rule.schedule().size(), 2u);
    ExpectSimulatorsBits(scenario, recorded);
  }
}

// --- --beta adaptive in real time ---

AgentConfig AdaptiveRealTime(int id) {
  ScenarioOptions o;
  o.graph = "grid:3x3";
  o.steps = 40;
  o.adaptive_beta = true;
  AgentConfig c = ConfigOf(Scenario::Build(o), id);
  c.realtime = true;
  c.dt = 0.003;
  return c;
}

// The clock's window summary goes out with the update that ends the window (the shell sends it
// from the clock thread at once), counting the on-time updates only: a late update is a stall of
// this machine, and its inputs are left out, counted.
TEST(AgentAdaptiveRealTime, SendsEachWindowsSummaryAsItEndsWithoutTheLateUpdates) {
  const AgentConfig c = AdaptiveRealTime(5);
  const long long inputs = static_cast<long long>(c.row.in.size()) + (c.pinned() ? 1 : 0);
  Agent a(c);
  a.Start();
  for (std::int64_t k = 0; k < 4; ++k) {
    a.Feed(k, 1.0);  // every input of update k: step k, 0 old
    a.m.OnClockTick(a.now, k == 2);  // update 2 late
    EXPECT_TRUE(Summaries(a.m.outbox()).empty()) << "a summary before the window ended, at update " << k;
  }
  a.Feed(4, 1.0);
  a.m.OnClockTick(a.now, false);
  const std::vector<ControlOut> sent = Summaries(a.m.outbox());
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].step, 0);
  const std::optional<StalenessCounts> counts = UnpackSummary(sent[0].words);
  ASSERT_TRUE(counts);
  EXPECT_EQ(counts->Total(), 4 * inputs);  // 4 of the 5 updates
  EXPECT_EQ(counts->steps[0], 4 * inputs);
  EXPECT_EQ(a.m.late_uncounted(), 1);
  EXPECT_TRUE(a.m.outbox().wake);
}

// A verdict that reaches the clock after the step it names is set at once, counted and said; one
// that comes ahead is set at its step. The account at the end lists what the law ran.
TEST(AgentAdaptiveRealTime, ALateAnnouncementIsSetAtOnceAndCounted) {
  Agent a(AdaptiveRealTime(5));
  a.Start();
  BetaSchedule schedule{BetaSwitch{0, 0.0}};
  schedule.push_back(BetaSwitch{3, 0.5, 0, 0});
  for (std::int64_t k = 0; k < 5; ++k) a.m.OnClockTick(a.now, false);
  a.m.OnBetaVerdict(a.now, 0, PackSchedule(schedule));  // for step 3, at step 5
  a.m.OnClockTick(a.now, false);
  schedule.push_back(BetaSwitch{9, 0.25, 5, 1});
  a.m.OnBetaVerdict(a.now, 1, PackSchedule(schedule));  // for step 9, at step 6: ahead
  a.m.OnBetaVerdict(a.now, 1, PackSchedule({BetaSwitch{0, 0.0}}));  // the same window again: nothing
  for (std::int64_t k = 6; k < 12; ++k) a.m.OnClockTick(a.now, false);
  ASSERT_EQ(a.m.beta_applied().size(), 2u);
  EXPECT_EQ(a.m.beta_applied()[0].from_step, 3);
  EXPECT_EQ(a.m.beta_applied()[0].at_update, 5);
  EXPECT_EQ(a.m.beta_applied()[1].from_step, 9);
  EXPECT_EQ(a.m.beta_applied()[1].at_update, 9);
  EXPECT_EQ(a.m.beta_applied()[1].beta, 0.25);
  EXPECT_EQ(a.m.beta_late(), 1);
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: beta 0.5 announced for step 3 reached it at step 5"));
  a.m.OnClockDone();
  EXPECT_TRUE(Said(a.m.outbox(), "agent 5: beta schedule applied: 3=0.5@5 9=0.25 (1 late; the inputs of 0 late updates not counted)"));
}

}  // namespace
}  // namespace dsr::protocol
