// The source machine, event by event, on a fake clock: the start barrier, Zs ahead of the pinned
// agents, republishing, faults, --on-fault wait, the monitor and the end of the run.
#include "source_fixture.hpp"

namespace dsr::protocol::test {
namespace {

using Phase = SourceMachine::Phase;

TEST_F(SourceTest, EveryoneReadyGoesWithTheStartTimeAndPublishesTheLookahead) {
  Make(SmallRun());
  Tick(Everyone());
  EXPECT_EQ(machine().phase(), Phase::kStepping);
  ASSERT_EQ(out().controls.size(), 1u);
  EXPECT_EQ(out().controls[0].kind, ControlOut::Kind::kGo);
  EXPECT_EQ(out().controls[0].time_ns, kWallNs + 300'000'000);  // kRealTimeStartDelay after now
  EXPECT_EQ(Log(),
            "source: own endpoints matched, wall clock 1800000000\n"
            "source: everyone ready, GO 0.5 s after start, wall clock 1800000000\n");
  EXPECT_EQ(Steps(), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_DOUBLE_EQ(out().sources[0].zs, 0.0);
  EXPECT_DOUBLE_EQ(out().sources[1].zs, 0.02);
  EXPECT_EQ(out().sources[1].run, 42u);
  EXPECT_TRUE(out().records.empty());  // a batch is 64 values
}

TEST_F(SourceTest, NoGoUntilTheOwnEndpointsHaveMatched) {
  Make(SmallRun());
  SourceTick tick = Everyone();
  tick.matches.control_readers = 3;  // the monitor's control reader not yet
  Tick(tick);
  EXPECT_EQ(machine().phase(), Phase::kMatching);
  EXPECT_TRUE(out().log.empty());
  Advance(milliseconds(10));
  Tick(Everyone());
  EXPECT_EQ(machine().phase(), Phase::kStepping);
}

TEST_F(SourceTest, APeerMissingAtTheBarrierIsNamedAndTheRunFails) {
  Make(SmallRun());
  SourceTick tick = Everyone();
  tick.peers.erase("agent 3");
  Tick(tick);
  EXPECT_EQ(machine().phase(), Phase::kAwaitingReady);
  Advance(milliseconds(1999));
  Tick(tick);
  EXPECT_FALSE(out().stop);
  Advance(milliseconds(1));
  Tick(tick);
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "start barrier not reached after 2 s: not ready: agent 3");
  EXPECT_EQ(out().stop->status, ExitStatus::kFailed);
  EXPECT_EQ(out().stop->code(), 3);
  EXPECT_TRUE(out().stop->abort);
  EXPECT_FALSE(out().stop->leave);
  EXPECT_EQ(machine().phase(), Phase::kStopped);
  EXPECT_EQ(machine().published(), -1);
}

TEST_F(SourceTest, OwnEndpointsUnmatchedAtTheBarrierAreSaidSo) {
  Make(SmallRun());
  SourceTick tick = Everyone();
  tick.matches.control_readers = 2;
  Tick(tick);
  Advance(seconds(2));
  Tick(tick);  // the first wait is over: "matched" or not, the second one starts
  EXPECT_EQ(machine().phase(), Phase::kAwaitingReady);
  Advance(seconds(2));
  Tick(tick);
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line,
            "start barrier not reached after 2 s: not ready: the source's own endpoints (its control "
            "writer matched 2 readers)");
}

// A start in which nothing moves for start_stall cannot succeed by waiting: it fails then, long
// before the ready timeout, naming who is not ready and whom the source never heard from.
SourceConfig StallingRun() {
  SourceConfig config = SmallRun();
  config.timing.ready_timeout = seconds(600);
  config.timing.start_stall = seconds(30);
  return config;
}

TEST_F(SourceTest, AStartThatStopsProgressingFailsAtTheStallNamingWhoWasNeverHeardFrom) {
  Make(StallingRun());
  SourceTick tick = Everyone();
  tick.peers.erase("agent 3");
  Tick(tick);
  TickAcross(tick, seconds(30));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line,
            "start barrier not reached (nobody matched or became ready for 30 s): not ready: agent 3 "
            "(never heard from: agent 3)");
  EXPECT_EQ(out().stop->status, ExitStatus::kFailed);
  EXPECT_TRUE(out().stop->abort);
}

TEST_F(SourceTest, EveryMatchOrWordFromAPeerRestartsTheStallClock) {
  Make(StallingRun());
  SourceTick tick = Everyone();
  tick.peers.erase("agent 3");
  tick.matches.control_readers = 2;
  Tick(tick);
  Advance(seconds(20));
  tick.matches.control_readers = 3;  // a match: progress
  Tick(tick);
  Advance(seconds(20));
  tick.peers["agent 3"] = PeerStatus{};  // its first word, not READY yet: progress
  Tick(tick);
  TickAcross(tick, seconds(30));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "start barrier not reached (nobody matched or became ready for 30 s): not ready: agent 3");
}

TEST_F(SourceTest, WithoutAStallLimitOnlyTheReadyTimeoutEndsAStart) {
  SourceConfig config = SmallRun();
  config.timing.ready_timeout = seconds(100);
  config.timing.start_stall = Duration::zero();  // --ready-timeout given: processes started by hand
  Make(config);
  SourceTick tick = Everyone();
  tick.peers.erase("agent 3");
  Tick(tick);
  TickAcross(tick, seconds(100));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "start barrier not reached after 100 s: not ready: agent 3");
}

TEST_F(SourceTest, AnAbortBeforeGoWaitsForThePeersToMatchTheControlWriter) {
  Make(SmallRun());
  SourceTick tick = Everyone();
  tick.matches.control_readers = 2;
  tick.abort = "agent 2 runs a different scenario";
  Tick(tick);  // the first wait is for the source's own endpoints only
  EXPECT_EQ(machine().phase(), Phase::kMatching);
  Advance(seconds(2));
  Tick(tick);
  EXPECT_EQ(machine().phase(), Phase::kAbortingStart);  // the ABORT should reach everyone
  EXPECT_FALSE(out().stop);
  Advance(seconds(1));
  Tick(tick);
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "agent 2 runs a different scenario");
  EXPECT_EQ(out().stop->code(), 3);
  // Every peer is alive before the start: each is given the --timeout to acknowledge the ABORT.
  EXPECT_TRUE(out().stop->abort);
  EXPECT_EQ(out().stop->flush_ms, 1000);
}

TEST_F(SourceTest, AStopSignalBeforeGoEndsWithoutAnAbort) {
  Make(SmallRun());
  SourceTick tick = Everyone();
  tick.peers.clear();
  tick.stop_signal = 15;
  Tick(tick);
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->code(), 128 + 15);
  EXPECT_FALSE(out().stop->abort);
  EXPECT_EQ(out().stop->flush_ms, 0);
  EXPECT_NE(Log().find("source: own endpoints matched"), std::string::npos);
}

TEST_F(SourceTest, ZsRunsALookaheadOfEightStepsAheadOfTheSlowestPinnedAgent) {
  SourceConfig config = SmallRun();
  config.agents = {1, 2, 3};
  config.pinned = {1, 3};
  Make(config);
  Start();
  State(1, 5);
  EXPECT_TRUE(out().sources.empty());  // agent 3 is at step -1 (nothing yet): Zs[0..8] is out
  State(3, 1);
  EXPECT_EQ(Steps(), (std::vector<std::int64_t>{9}));
  out().ClearSamples();
  State(3, 11);  // too far ahead for lockstep: Z[11] needs Zs[10], not out yet
  EXPECT_TRUE(out().sources.empty());
  State(3, 10);
  EXPECT_EQ(Steps(), (std::vector<std::int64_t>{10, 11, 12, 13}));  // agent 1 (step 5) is the slowest
  EXPECT_EQ(machine().published(), 13);
}

TEST_F(SourceTest, PinnedAgentsUsingZsDStepsLateMayRunDStepsFurther) {
  SourceConfig config = SmallRun();
  config.input_delay = 2;  // --delay-steps 2: Z[k] needs Zs[k-3]
  Make(config);
  Start();  // Zs[0..8] out
  State(1, 12);  // beyond 8 + 1 + 2
  EXPECT_TRUE(out().sources.empty());
  State(1, 11);
  EXPECT_EQ(Steps(), (std::vector<std::int64_t>{9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19}));
  EXPECT_EQ(SourceConfig::For([] {
              ScenarioOptions o;
              o.beta = 0.0;
              o.delay_steps = 3;
              return Scenario::Build(o);
            }()).input_delay,
            3);
}

TEST_F(SourceTest, TheRecordGoesToTheMonitorInBatchesOf64AndTheLastStepClosesOne) {
  Make(SmallRun());
  Start();
  for (std::int64_t k = 1; k <= 57; ++k) State(1, k);  // Zs up to 65
  ASSERT_EQ(out().records.size(), 1u);
  EXPECT_EQ(out().records[0].agent, 0u);
  EXPECT_EQ(out().records[0].first_step, 0);
  EXPECT_EQ(out().records[0].values.size(), 64u);
  out().ClearSamples();
  for (std::int64_t k = 58; k <= 92; ++k) State(1, k);  // Zs up to 100, the last step
  ASSERT_EQ(out().records.size(), 1u);
  EXPECT_EQ(out().records[0].first_step, 64);
  EXPECT_EQ(out().records[0].values.size(), 37u);
  EXPECT_EQ(machine().phase(), Phase::kFinishing);
}

TEST_F(SourceTest, TheWindowIsPublishedAgainAfterTwentyMillisecondsWithoutProgress) {
  Make(SmallRun());
  Start();
  State(1, 2);
  out().ClearSamples();  // Zs[0..10] out, agent 1 at step 2
  Advance(kRepublishAfter);
  Tick(Everyone());
  EXPECT_TRUE(out().sources.empty()) << "not after exactly 20 ms";
  Advance(milliseconds(1));
  Tick(Everyone());
  EXPECT_EQ(Steps(), (std::vector<std::int64_t>{2, 3, 4, 5, 6, 7, 8, 9, 10}));
  out().ClearSamples();
  Advance(milliseconds(15));
  Tick(Everyone());
  EXPECT_TRUE(out().sources.empty()) << "the last republish was 15 ms ago";
  Advance(milliseconds(6));
  Tick(Everyone());
  EXPECT_EQ(Steps().size(), 9u);
  EXPECT_TRUE(out().records.empty()) << "a republish is not recorded twice";
}

TEST_F(SourceTest, APinnedAgentSilentIsAFaultTheSourceLeavesTheRunWith) {
  Make(SmallRun());
  Start();
  Advance(milliseconds(801));
  Tick(Everyone());
  EXPECT_FALSE(out().stop);
  EXPECT_TRUE(machine().Pending()) << "the main thread acts on the fault at once";
  Tick(Everyone());
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "agent 1 lost (silent for 0.8 s) after Zs[8]");
  EXPECT_EQ(out().stop->code(), 4);
  EXPECT_TRUE(out().stop->leave);
  EXPECT_TRUE(out().stop->abort);
  EXPECT_EQ(out().stop->flush_ms, 300);
  EXPECT_EQ(out().farewell.step, kLeavingStep);
  EXPECT_EQ(out().farewell.run, 42u);
  out().ClearSamples();
  State(1, 1);  // stopped: nothing moves any more
  EXPECT_TRUE(out().sources.empty());
}

TEST_F(SourceTest, APinnedAgentsLeavingSampleOrItsWritersGoneStopTheRun) {
  Make(SmallRun());
  Start();
  State(1, kLeavingStep);
  EXPECT_TRUE(out().wake);
  Tick(Everyone());
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "agent 1 left the run after Zs[8]");
  EXPECT_EQ(out().stop->code(), 4);

  Make(SmallRun());
  Start();
  machine().OnPinnedWritersGone(now_, 1);
  Tick(Everyone());
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "agent 1 left the run after Zs[8]");
}

TEST_F(SourceTest, LeavingOnceTheLastZsIsOutIsTheRunEnding) {
  SourceConfig config = SmallRun();
  config.steps = 5;
  Make(config);
  Start();  // Zs[0..5]: all of them
  State(1, kLeavingStep);
  Advance(seconds(1));
  Tick(Everyone());
  EXPECT_FALSE(out().stop);
}

TEST_F(SourceTest, NoProgressOfThePinnedAgentsFailsTheRun) {
  Make(SmallRun());
  Start();
  State(1, 0);
  KeepHearing(1, 0, milliseconds(1900));
  EXPECT_FALSE(out().stop);
  KeepHearing(1, 0, milliseconds(200));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "no progress of the pinned agents past step 0 for 2 s");
  EXPECT_EQ(out().stop->code(), 3);
}

TEST_F(SourceTest, EveryoneFinishedIsShutdown) {
  SourceConfig config = SmallRun();
  config.timing.timeout = seconds(4);
  Make(config);
  Start();
  SourceTick tick = Everyone();
  for (const auto& name : {"agent 1", "agent 2", "agent 3"}) Finish(tick, name);
  Tick(tick);
  EXPECT_FALSE(out().stop) << "the monitor has not finished";
  Finish(tick, "monitor");
  Tick(tick);
  EXPECT_TRUE(Sent(ControlOut::Kind::kShutdown));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->code(), 0);
  EXPECT_FALSE(out().stop->abort);
  EXPECT_EQ(out().stop->flush_ms, 4800);  // --timeout and a liveliness: every reader acknowledges
}

TEST_F(SourceTest, AProcessNotFinishedLongAfterTheLastStepFailsTheRun) {
  SourceConfig config = SmallRun();
  config.steps = 5;
  Make(config);
  Start();
  SourceTick tick = Everyone();
  Finish(tick, "agent 1");
  Finish(tick, "monitor");
  for (int i = 0; i < 41; ++i) {
    Advance(milliseconds(100));
    machine().OnMonitorBeat(now_, 42, false);
    State(1, 5);
    Tick(tick);
  }
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "not finished after the last step: agent 2, agent 3");
  EXPECT_EQ(out().stop->code(), 3);
}

TEST_F(SourceTest, TheMonitorLostTheRunGoesOnWithoutIt) {
  Make(SmallRun());
  Start();
  for (int i = 0; i < 9; ++i) {
    Advance(milliseconds(100));
    State(1, 0);
    Tick(Everyone());
  }
  EXPECT_EQ(Log(), "source: the monitor lost (silent for 0.8 s) after Zs[8]; the run goes on without it\n");
  EXPECT_FALSE(out().stop);
  Drain();
  machine().OnMonitorBeat(now_, 42, false);
  Tick(Everyone());
  EXPECT_EQ(Log(), "source: a monitor joined after Zs[8]\n");
}

TEST_F(SourceTest, TheRequiredMonitorLeavingIsAFault) {
  SourceConfig config = SmallRun();
  config.require_monitor = true;
  Make(config);
  Start();
  machine().OnMonitorBeat(now_, 7, true);  // another run's monitor
  Tick(Everyone());
  EXPECT_FALSE(machine().Pending());
  machine().OnMonitorBeat(now_, 42, true);
  EXPECT_TRUE(out().wake);
  Tick(Everyone());
  Tick(Everyone());
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line, "the monitor left the run after Zs[8]");
  EXPECT_EQ(out().stop->code(), 4);
}

TEST_F(SourceTest, AMonitorLateAtTheEndIsWaitedForAsLongAsTheTimeout) {
  SourceConfig config = SmallRun();
  config.steps = 5;  // every Zs is out
  Make(config);
  Start();
  SourceTick tick = Everyone();
  for (const auto& name : {"agent 1", "agent 2", "agent 3"}) Finish(tick, name);
  Tick(tick);
  for (int i = 0; i < 10; ++i) {
    Advance(milliseconds(100));
    machine().OnMonitorBeat(now_, 42, false);
    Tick(tick);
  }
  EXPECT_FALSE(out().stop) << "exactly --timeout";
  Advance(milliseconds(1));
  Tick(tick);
  EXPECT_EQ(Log(), "source: every agent finished; no FINISHED from the monitor after 1 s: ending without it\n");
  EXPECT_TRUE(Sent(ControlOut::Kind::kShutdown));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->code(), 0);
}

TEST_F(SourceTest, AMonitorThatFinishedAndLeftKeepsTheFullShutdownFlush) {
  SourceConfig config = SmallRun();
  config.timing.timeout = seconds(4);
  Make(config);
  Start();
  SourceTick tick = Everyone();
  machine().OnMonitorBeat(now_, 42, false);
  Tick(tick);  // the monitor is there
  Finish(tick, "monitor");
  Tick(tick);
  machine().OnMonitorWritersGone();  // its process ends once it has sent FINISHED
  tick.matches.beat_writers = 0;
  Tick(tick);
  for (const auto& name : {"agent 1", "agent 2", "agent 3"}) Finish(tick, name);
  Tick(tick);
  EXPECT_TRUE(Sent(ControlOut::Kind::kShutdown));
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->flush_ms, 4800);  // no lost reader: every live one acknowledges
}

TEST_F(SourceTest, AMonitorGoneAtTheEndIsNotWaitedFor) {
  SourceConfig config = SmallRun();
  config.steps = 5;
  config.timing.timeout = seconds(4);
  Make(config);
  Start();
  machine().OnMonitorWritersGone();
  SourceTick tick = Everyone();
  tick.matches.beat_writers = 0;
  Tick(tick);
  for (const auto& name : {"agent 1", "agent 2", "agent 3"}) Finish(tick, name);
  Drain();
  Tick(tick);
  EXPECT_EQ(Log(), "source: every agent finished; the monitor is gone: ending without it\n");
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->flush_ms, 1000);  // its control reader may linger, never acknowledging
}

TEST_F(SourceTest, RealTimePublishesZsOnTheClockFromTheStartTime) {
  SourceConfig config = SmallRun();
  config.realtime = true;
  config.steps = 3;
  Make(config);
  Start();
  EXPECT_TRUE(machine().ClockDue());
  EXPECT_EQ(machine().NextSlotNs(), kWallNs + 300'000'000);
  machine().OnClockTick(now_);
  EXPECT_EQ(machine().NextSlotNs(), kWallNs + 301'000'000);  // dt = 1 ms
  machine().OnClockTick(now_);
  machine().OnClockTick(now_);
  EXPECT_FALSE(machine().NextSlotNs());
  EXPECT_EQ(machine().phase(), Phase::kFinishing);
  EXPECT_EQ(Steps(), (std::vector<std::int64_t>{1, 2, 3}));
  State(1, 3);  // a pinned agent ahead of Zs moves nothing in real time
  EXPECT_EQ(Steps().size(), 3u);
}

// A vector run (--dim 2) in real time: each clock tick publishes every component of Zs[k] in
// one sample, and the record has a batch per component.
TEST_F(SourceTest, RealTimePublishesEveryComponentOfZsOnTheClock) {
  SourceConfig config = SmallRun();
  config.realtime = true;
  config.steps = 3;
  config.profile = SourceProfile::TurnComponent(0.02, 90.0, 0.002, 0);
  config.profile_more = {SourceProfile::TurnComponent(0.02, 90.0, 0.002, 1)};
  Make(config);
  Tick(Everyone());
  ASSERT_TRUE(Sent(ControlOut::Kind::kGo));
  for (int k = 0; k < 3; ++k) machine().OnClockTick(now_);
  const std::vector<SourceMsg>& sent = out().sources;
  ASSERT_EQ(sent.size(), 4u);  // Zs[0] at GO, then one a tick
  for (const SourceMsg& s : sent) {
    EXPECT_EQ(s.zs, config.profile.At(s.step, config.dt)) << "step " << s.step;
    ASSERT_EQ(s.zs_more.count, 1u);
    EXPECT_EQ(s.zs_more.values[0], config.profile_more[0].At(s.step, config.dt)) << "step " << s.step;
  }
  EXPECT_NE(sent[3].zs_more.values[0], sent[0].zs_more.values[0]) << "y did not turn";
  ASSERT_EQ(out().records.size(), 2u);  // the last step closes a batch of each component
  EXPECT_EQ(out().records[0].component, 0u);
  EXPECT_EQ(out().records[1].component, 1u);
  EXPECT_EQ(out().records[1].values.size(), 4u);
}

// --beta adaptive: agent's summary of a window of W = 5 steps whose every input was `staleness`
// steps old.
SummaryMsg WindowSummary(const Scenario& scenario, int agent, std::int64_t window, int staleness) {
  StalenessCounts counts;
  counts.steps.assign(32, 0);
  counts.steps[static_cast<size_t>(staleness)] = 5 * InputsPerUpdate(scenario.graph.row(agent));
  return SummaryMsg{static_cast<std::uint32_t>(agent), window, PackSummary(counts)};
}

// A lockstep grid:3x3 of 100 steps with --beta adaptive.
Scenario AdaptiveLockstep() {
  ScenarioOptions o;
  o.graph = "grid:3x3";
  o.steps = 100;
  o.adaptive_beta = true;
  return Scenario::Build(o);
}

// The beta verdicts among what the source sent.
std::vector<ControlOut> BetaVerdicts(const SourceOutbox& out) {
  std::vector<ControlOut> sent;
  for (const ControlOut& c : out.controls)
    if (c.kind == ControlOut::Kind::kBeta) sent.push_back(c);
  return sent;
}

// --beta adaptive: the source decides window w once every agent's summary of it is in, in
// window order, and announces each verdict with the whole schedule; a bad summary is dropped and
// counted (the beta kept), a decided window's summary ignored.
TEST_F(SourceTest, AdaptiveBetaDecidesEachWindowOnceEverySummaryIsIn) {
  const Scenario scenario = AdaptiveLockstep();
  Make(SmallRunOf(scenario));
  Start();
  const auto summary = [&](int agent, std::int64_t window, int staleness) {
    return WindowSummary(scenario, agent, window, staleness);
  };
  const auto verdicts = [&] { return BetaVerdicts(out()); };
  SourceTick tick = Everyone();
  for (int agent = 1; agent <= 8; ++agent) tick.summaries.push_back(summary(agent, 0, 2));
  Tick(tick);
  EXPECT_TRUE(verdicts().empty()) << "decided without agent 9";
  tick.summaries.clear();
  for (int agent = 1; agent <= 9; ++agent) tick.summaries.push_back(summary(agent, 1, 2));
  tick.summaries.push_back(summary(9, 0, 2));
  Tick(tick);
  std::vector<ControlOut> sent = verdicts();
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].step, 0);
  EXPECT_EQ(sent[1].step, 1);
  const std::optional<BetaSchedule> schedule = UnpackSchedule(sent[0].words);
  ASSERT_TRUE(schedule);
  ASSERT_EQ(schedule->size(), 2u);
  EXPECT_EQ((*schedule)[1].from_step, 10);
  EXPECT_EQ((*schedule)[1].tuning_delay, 2);
  EXPECT_EQ(sent[1].words, sent[0].words);  // window 1 measured the same: no new row
  EXPECT_NE(Log().find("source: beta 0.53"), std::string::npos) << Log();
  Drain();
  tick.summaries.clear();
  for (int agent = 1; agent <= 9; ++agent) tick.summaries.push_back(summary(agent, 2, 0));
  tick.summaries[2].words.pop_back();  // agent 3's: 33 words
  tick.summaries.push_back(summary(4, 0, 0));  // window 0 again: decided already
  Tick(tick);
  sent = verdicts();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].step, 2);
  EXPECT_EQ(UnpackSchedule(sent[0].words)->size(), 2u) << "a bad summary changed the beta";
  EXPECT_NE(Log().find("agent 3's summary has 0 staleness buckets"), std::string::npos) << Log();
  EXPECT_EQ(machine().adaptive_rule()->dropped_summaries(), 1);
}

// A resumed agent sends an empty summary of each undecided window that ended before its resume
// step, which its lost process may or may not have sent: an agent's first summary of a window is
// the one decided with, an empty one alone drops the window's (the beta kept).
TEST_F(SourceTest, AdaptiveBetaDecidesWithTheFirstOfAnAgentsSummariesOfAWindow) {
  const Scenario scenario = AdaptiveLockstep();
  Make(SmallRunOf(scenario));
  Start();
  SummaryMsg empty = WindowSummary(scenario, 5, 0, 0);
  StalenessCounts none;
  none.steps.assign(32, 0);
  empty.words = PackSummary(none);
  SourceTick tick = Everyone();
  for (int agent = 1; agent <= 9; ++agent) tick.summaries.push_back(WindowSummary(scenario, agent, 0, 2));
  tick.summaries.push_back(empty);  // after its lost process's of window 0
  empty.window = 1;
  tick.summaries.push_back(empty);  // before any other of window 1
  for (int agent = 1; agent <= 9; ++agent) tick.summaries.push_back(WindowSummary(scenario, agent, 1, 2));
  Tick(tick);
  const std::vector<ControlOut> sent = BetaVerdicts(out());
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(UnpackSchedule(sent[0].words)->size(), 2u) << "window 0 decided with the lost process's summary";
  EXPECT_EQ(machine().adaptive_rule()->dropped_summaries(), 1) << "window 1's: the empty one";
  EXPECT_NE(Log().find("agent 5's summary counts 0 inputs"), std::string::npos) << Log();
}

// A real-time grid:3x3 run of `steps` at dt = 3 ms with --beta adaptive, started: its scenario.
class AdaptiveRealTimeSourceTest : public SourceTest {
 protected:
  Scenario StartAdaptiveInRealTime(std::int64_t steps) {
    ScenarioOptions o;
    o.graph = "grid:3x3";
    o.steps = steps;
    o.dt = 0.003;
    o.adaptive_beta = true;
    const Scenario scenario = Scenario::Build(o);
    SourceConfig config = SmallRunOf(scenario);
    config.realtime = true;
    Make(config);
    Start();
    return scenario;
  }
};

// --beta adaptive in real time: nobody waits for a verdict. The clock thread hands the summaries
// over after each slot; a window is decided once all are in, or at its deadline (50 ms, 17 steps
// at dt = 3 ms, after its end) with what came: a silent agent keeps the beta in force, counted. A
// switch takes effect no earlier than the margin after the source's step: twice the summaries'
// lateness (the most of the window and the three decided before it) and two steps. None is
// decided that would fall after the run's end.
TEST_F(AdaptiveRealTimeSourceTest, DecidesAtTheDeadlineAndAnnouncesAhead) {
  const Scenario scenario = StartAdaptiveInRealTime(60);
  ASSERT_EQ(machine().BetaDeadlineSteps(), 17);
  ASSERT_EQ(machine().BetaMarginSteps(-1), 2) << "nothing measured: the two steps alone";
  const auto summary = [&](int agent, std::int64_t window, int staleness) {
    return WindowSummary(scenario, agent, window, staleness);
  };
  const auto verdicts = [&] { return BetaVerdicts(out()); };
  const auto slot = [&](const std::vector<SummaryMsg>& summaries) {
    machine().OnClockTick(now_);
    machine().OnClockSummaries(now_, summaries);
  };
  const auto all_of_window = [&](std::int64_t window, int staleness) {
    std::vector<SummaryMsg> up;
    for (int agent = 1; agent <= 9; ++agent) up.push_back(summary(agent, window, staleness));
    return up;
  };
  // Window 0 (updates 0..4): agent 9 silent.
  std::vector<SummaryMsg> up = all_of_window(0, 2);
  up.pop_back();
  for (int k = 1; k <= 21; ++k) slot(k == 5 ? up : std::vector<SummaryMsg>{});
  EXPECT_TRUE(verdicts().empty()) << "decided before the deadline";
  slot({});  // Zs[22] out: 5 + 17. Decided, the beta kept: nothing to announce in real time.
  EXPECT_TRUE(verdicts().empty());
  EXPECT_EQ(machine().adaptive_rule()->schedule().size(), 1u) << "the beta changed without agent 9";
  EXPECT_EQ(machine().adaptive_rule()->missing_windows(), 1);
  EXPECT_NE(Log().find("source: no summary of window 0 from agent 9: beta kept"), std::string::npos) << Log();
  Drain();
  // Windows 1 to 3 silent altogether: each decided at its deadline, the beta kept. Window 4 (ends
  // at 25) is in at Zs[28], 3 steps after its end, and waits for window 3's deadline, Zs[37]:
  // decided then, its switch 2 * 3 + 2 steps ahead of the source.
  for (int k = 23; k <= 37; ++k) slot(k == 28 ? all_of_window(4, 2) : std::vector<SummaryMsg>{});
  EXPECT_EQ(machine().adaptive_rule()->missing_windows(), 4);
  const std::vector<ControlOut> sent = verdicts();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].step, 4);
  const std::optional<BetaSchedule> schedule = UnpackSchedule(sent[0].words);
  ASSERT_TRUE(schedule);
  ASSERT_EQ(schedule->size(), 2u);
  EXPECT_EQ((*schedule)[1].from_step, 37 + 8);
  EXPECT_EQ((*schedule)[1].tuning_delay, 2);
  EXPECT_NE(Log().find("its last summary in 3 steps after its end"), std::string::npos) << Log();
  Drain();
  // Window 5 (ends at 30), in at Zs[45], 15 steps late: its switch, 32 steps ahead, would come
  // after step 60: not decided, whatever comes.
  for (int k = 38; k <= 60; ++k) slot(k == 45 ? all_of_window(5, 0) : std::vector<SummaryMsg>{});
  EXPECT_TRUE(verdicts().empty());
  EXPECT_NE(Log().find("source: beta: 5 windows decided, 1 switches, 4 windows kept for a missing summary, 0 summaries dropped"),
            std::string::npos)
      << Log();
}

// The margin follows the measured lateness: window 0's last summary 4 steps after its end puts
// its switch 2 * 4 + 2 steps ahead of the source, and the next three windows are decided with that
// margin still; then summaries 1 step late give 2 * 1 + 2. A stall's window runs the standard law,
// and the source says why.
TEST_F(AdaptiveRealTimeSourceTest, AnnouncesAsFarAheadAsTheSummariesCameLate) {
  const Scenario scenario = StartAdaptiveInRealTime(200);
  constexpr int kWindows = 9;
  std::vector<std::vector<SummaryMsg>> due(60);  // what the source reads at each slot
  std::vector<int> decided_at(kWindows);
  for (int w = 0; w < kWindows; ++w) {
    decided_at[w] = 5 * (w + 1) + (w == 0 ? 4 : 1);
    const int staleness = w == 8 ? 12 : 0;  // window 8: a stall, every input older than 8 steps
    for (int agent = 1; agent <= 9; ++agent)
      due[agent == 5 ? decided_at[w] : 5 * (w + 1) + 1].push_back(WindowSummary(scenario, agent, w, staleness));
  }
  std::vector<std::int64_t> margins;  // after each window's decision
  for (int k = 1; k < 60; ++k) {
    machine().OnClockTick(now_);
    machine().OnClockSummaries(now_, due[k]);
    if (std::find(decided_at.begin(), decided_at.end(), k) != decided_at.end())
      margins.push_back(machine().BetaMarginSteps(-1));
  }
  EXPECT_EQ(margins, (std::vector<std::int64_t>{10, 10, 10, 4, 4, 4, 4, 4, 4})) << Log();
  const BetaSchedule& schedule = machine().adaptive_rule()->schedule();
  ASSERT_EQ(schedule.size(), 3u) << "fresh windows: one switch, to the beta tuned for no delay; the stall: beta 0";
  EXPECT_EQ(schedule[1].from_step, 9 + 10);
  EXPECT_EQ(schedule[2].beta, 0.0);
  EXPECT_NE(Log().find("(window 8: mean staleness 2.52632 steps, over 10% of its inputs older than every delay "
                       "prepared: the standard law; its last summary in 1 steps after its end)"),
            std::string::npos)
      << Log();
}

}  // namespace
}  // namespace dsr::protocol::test
