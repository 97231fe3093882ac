// The monitor's protocol machine on its own: events in with a time advanced by hand, effects
// out. No DDS, no threads, no clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "dsr/protocol/monitor_machine.hpp"

namespace dsr::protocol {
namespace {

using std::chrono::hours;

constexpr std::uint64_t kRun = 77;
constexpr std::int64_t kSteps = 200;  // batches 0..63, 64..127, 128..191, 192..200

class MonitorMachineTest : public ::testing::Test {
 protected:
  MonitorMachineTest() : reference_(Simulate(BuildScenario())) {}

  static Scenario BuildScenario() {
    ScenarioOptions options;
    options.graph = "grid:2x2";  // 4 agents: 5 record columns with the source
    options.steps = kSteps;
    return Scenario::Build(options);
  }

  MonitorConfig Config() const {
    MonitorConfig c;
    c.scenario = BuildScenario();
    c.run = kRun;
    c.quiet = true;
    c.launch_wall_s = 1000.0;
    return c;
  }

  static MonitorTick Matched() {
    MonitorTick t;
    t.control.matched = true;
    t.matches = {true, 5, 5, -1};
    t.wall_s = 1001.5;
    return t;
  }
  static MonitorTick Go() {
    MonitorTick t = Matched();
    t.control.go = true;
    return t;
  }

  void Advance(Duration d) { now_ += d; }
  /// A tick, and the rows it handed out appended to what the adapter would have written.
  void Tick(MonitorMachine& m, const MonitorTick& t) {
    m.OnTick(now_, t);
    if (!m.outbox().rows) return;
    const RecordRows& rows = *m.outbox().rows;
    if (written_.empty()) written_.first = rows.first;
    EXPECT_EQ(rows.first, written_.last() + 1) << "rows go out in order, each once";
    written_.zs.insert(written_.zs.end(), rows.zs.begin(), rows.zs.end());
    written_.z.insert(written_.z.end(), rows.z.begin(), rows.z.end());
    m.outbox().rows.reset();
  }
  /// Through the barrier and GO, the outbox emptied.
  void StartRecording(MonitorMachine& m) {
    Tick(m, Matched());
    Tick(m, Go());
    ASSERT_EQ(m.phase(), MonitorMachine::Phase::kRecording);
    m.outbox().Clear();
  }

  /// Column `column`'s values for steps first..first+count-1, as dsr-sim computed them.
  RecordMsg Batch(std::uint32_t column, std::int64_t first, std::int64_t count) const {
    RecordMsg r;
    r.run = kRun;
    r.agent = column;
    r.first_step = first;
    for (std::int64_t k = first; k < first + count && k <= kSteps; ++k) {
      const auto row = static_cast<size_t>(k);
      r.values.push_back(column == 0 ? reference_.zs[row] : reference_.z[row][column - 1]);
    }
    return r;
  }
  /// Every column's batches of steps from..through.
  void Feed(MonitorMachine& m, std::int64_t from, std::int64_t through, std::uint32_t columns = 5) {
    for (std::uint32_t column = 0; column < columns; ++column)
      for (std::int64_t k = from; k <= through; k += kRecordBatch)
        m.OnRecord(now_, Batch(column, k, std::min<std::int64_t>(kRecordBatch, through - k + 1)));
  }

  /// The CSV of the rows handed out so far, as the adapter writes it.
  std::string Csv(const MonitorFiles& files) const {
    std::ostringstream out;
    out << CsvHeader(files.agents) << '\n';
    if (!written_.empty()) {
      EXPECT_EQ(written_.first, files.from);
      EXPECT_EQ(written_.last(), files.through);
    }
    for (size_t m = 0; m < written_.zs.size(); ++m)
      out << CsvRow(written_.first + static_cast<long long>(m), reference_.dt, written_.zs[m], written_.z[m].data(),
                    files.agents)
          << '\n';
    return out.str();
  }
  static bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
  static bool Logged(const MonitorOutbox& out, const std::string& text) {
    return std::any_of(out.log.begin(), out.log.end(), [&](const LogLine& l) { return l.text == text; });
  }

  const Trajectory reference_;
  Time now_ = Time{} + hours(1);
  RecordRows written_;
};

TEST_F(MonitorMachineTest, SendsReadyOnceEveryEndpointMatched) {
  MonitorMachine m(Config());
  MonitorTick partial = Matched();
  partial.matches.record_writers = 4;
  Tick(m, partial);
  EXPECT_TRUE(m.outbox().controls.empty());
  EXPECT_EQ(m.phase(), MonitorMachine::Phase::kMatching);
  Tick(m, Matched());
  ASSERT_EQ(m.outbox().controls.size(), 1u);
  EXPECT_EQ(m.outbox().controls[0].kind, ControlOut::Kind::kReady);
  EXPECT_EQ(m.phase(), MonitorMachine::Phase::kAwaitingGo);
  m.outbox().Clear();
  Advance(milliseconds(20));
  Tick(m, Matched());
  EXPECT_TRUE(m.outbox().controls.empty()) << "READY is sent once";
  EXPECT_FALSE(m.outbox().stop);
}

TEST_F(MonitorMachineTest, BarrierNotReachedSaysWhatIsMissing) {
  MonitorMachine m(Config());
  MonitorTick partial;
  partial.matches = {false, 2, 5, -1};
  Tick(m, partial);
  Advance(seconds(30) - milliseconds(1));
  Tick(m, partial);
  EXPECT_FALSE(m.outbox().stop);
  Advance(milliseconds(1));
  Tick(m, partial);
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line,
            "monitor: start barrier not reached: 2 of 5 record writers matched, 5 of 5 heartbeat readers, no "
            "control topics");
  EXPECT_EQ(m.outbox().stop->code(), 3);
  EXPECT_FALSE(m.outbox().stop->abort);
  EXPECT_FALSE(m.outbox().files) << "nothing recorded, nothing written";
  EXPECT_TRUE(m.outbox().controls.empty());
}

TEST_F(MonitorMachineTest, GoSeenAlreadyJoinsWithoutReady) {
  MonitorMachine m(Config());
  Tick(m, Go());
  EXPECT_TRUE(m.outbox().controls.empty()) << "no READY into a run under way";
  EXPECT_TRUE(Logged(m.outbox(), "monitor: joining a run under way"));
  EXPECT_EQ(m.phase(), MonitorMachine::Phase::kRecording);
}

TEST_F(MonitorMachineTest, CompleteRecordSendsFinishedAndHandsOverTheFiles) {
  MonitorMachine m(Config());
  StartRecording(m);
  Advance(milliseconds(500));
  Feed(m, 0, kSteps);
  Advance(milliseconds(20));  // the main thread's look comes later: the run's time ends at the record
  Tick(m, Go());
  const MonitorOutbox& out = m.outbox();
  ASSERT_EQ(out.controls.size(), 1u);
  EXPECT_EQ(out.controls[0].kind, ControlOut::Kind::kFinished);
  EXPECT_EQ(out.controls[0].step, kSteps);
  ASSERT_TRUE(out.stop);
  EXPECT_EQ(out.stop->code(), 0);
  EXPECT_EQ(out.stop->flush_ms, 5000) << "FINISHED is flushed for --timeout";
  ASSERT_TRUE(out.files);
  EXPECT_EQ(out.files->kind, MonitorFiles::Kind::kComplete);
  std::ostringstream expected;
  WriteCsv(reference_, expected);
  EXPECT_EQ(Csv(*out.files), expected.str()) << "the record is dsr-sim's trajectory, byte for byte";
  const MonitorSummary s = Summarize(m.config(), *out.files);
  EXPECT_TRUE(Has(s.json, "\"complete\": true")) << s.json;
  EXPECT_TRUE(Has(s.json, "\"mode\": \"lockstep\"")) << s.json;
  EXPECT_TRUE(Has(s.json, "\"ready_s\": 1.5,")) << s.json;
  EXPECT_TRUE(Has(s.json, "\"run_s\": 0.5,")) << s.json;
  EXPECT_TRUE(s.before.empty());
  ASSERT_FALSE(s.after.empty());
  EXPECT_EQ(s.after[0].text, "monitor: 4 agents, 200 steps recorded in full; ready 1.5 s after launch, 400 steps/s");
}

TEST_F(MonitorMachineTest, TheRecordThatCompletesTheRunWakesTheMainThread) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 191);
  Feed(m, 192, kSteps, 4);
  EXPECT_FALSE(m.outbox().wake) << "one column short: the next look will do";
  m.OnRecord(now_, Batch(4, 192, kSteps - 191));
  EXPECT_TRUE(m.outbox().wake) << "the run is over: no need to wait for the next look";
}

TEST_F(MonitorMachineTest, GapIsTheLostRecordProblem) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecord(now_, Batch(3, 128, 64));
  EXPECT_EQ(m.problem(), "monitor: lost the record of agent 3 for steps 64..127");
  EXPECT_TRUE(m.outbox().wake);
  Tick(m, Go());
  const MonitorOutbox& out = m.outbox();
  ASSERT_TRUE(out.stop);
  EXPECT_EQ(out.stop->line, "monitor: lost the record of agent 3 for steps 64..127");
  EXPECT_TRUE(out.stop->abort);
  EXPECT_EQ(out.stop->flush_ms, 300);
  EXPECT_EQ(out.abort_step, 63);
  EXPECT_EQ(out.stop->code(), 3);
  ASSERT_TRUE(out.files);
  EXPECT_EQ(out.files->kind, MonitorFiles::Kind::kIncomplete);
}

TEST_F(MonitorMachineTest, AbortWritesRowsZeroToTheLastCompleteStep) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  Feed(m, 64, 127, 3);  // the source and agents 1, 2 are ahead
  MonitorTick abort = Go();
  abort.control.abort = "agent 3 \"lost\"";
  Tick(m, abort);
  const MonitorOutbox& out = m.outbox();
  ASSERT_TRUE(out.stop);
  EXPECT_EQ(out.stop->line, "monitor: run aborted: agent 3 \"lost\"");
  EXPECT_EQ(out.stop->code(), 3);
  EXPECT_FALSE(out.stop->abort) << "the ABORT came from the source: not sent back";
  ASSERT_FALSE(out.beats.empty());
  EXPECT_TRUE(out.beats.back().leaving);
  ASSERT_TRUE(out.files);
  EXPECT_EQ(out.files->from, 0);
  EXPECT_EQ(out.files->through, 63);
  const std::string csv = Csv(*out.files);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 65) << "header plus rows 0..63";
  EXPECT_TRUE(Has(csv, "\n63,")) << csv;
  EXPECT_FALSE(Has(csv, "\n64,")) << csv;
  const MonitorSummary s = Summarize(m.config(), *out.files);
  EXPECT_TRUE(Has(s.json, "\"complete\": false,\n  \"complete_through\": 63,\n  \"fault\": \"agent 3 \\\"lost\\\"\""))
      << s.json;
  ASSERT_EQ(s.after.size(), 1u);
  EXPECT_EQ(s.after[0].stream, LogLine::Stream::kErr);
  EXPECT_EQ(s.after[0].text, "monitor: run incomplete; steps 0..63 of every agent written, marked incomplete");
}

TEST_F(MonitorMachineTest, LeavingRecordFailsTheRun) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecord(now_, Leaving(Batch(2, 64, 64)));
  EXPECT_EQ(m.problem(), "monitor: agent 2 left the run (record complete through step 63)");
  EXPECT_TRUE(m.outbox().wake) << "the main thread looks at once";
  Tick(m, Go());
  EXPECT_FALSE(m.outbox().stop) << "the source's ABORT, naming the fault, may be on its way";
  Advance(m.config().timing.liveliness);
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_TRUE(m.outbox().stop->abort);
  EXPECT_EQ(m.outbox().stop->line, m.problem());
}

TEST_F(MonitorMachineTest, DuplicateRecordIsCountedAndIgnored) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecord(now_, Batch(4, 0, 64));
  EXPECT_EQ(m.record().duplicates(), 1);
  EXPECT_TRUE(m.problem().empty());
  Feed(m, 64, kSteps);
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().files);
  EXPECT_EQ(m.outbox().stop->code(), 0);
  EXPECT_TRUE(Has(Summarize(m.config(), *m.outbox().files).json, "\"duplicate_records\": 1"));
}

TEST_F(MonitorMachineTest, ResumedAgentResendingTheSameBitsIsAccepted) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecord(now_, Batch(2, 32, 64));  // steps 32..63 again, then 64..95 new
  EXPECT_TRUE(m.problem().empty()) << m.problem();
  EXPECT_EQ(m.record().duplicates(), 0);
  m.OnRecord(now_, Batch(2, 96, 105));
  Feed(m, 64, kSteps);  // agent 2's are duplicates now
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().files);
  EXPECT_EQ(m.outbox().files->kind, MonitorFiles::Kind::kComplete);
  std::ostringstream expected;
  WriteCsv(reference_, expected);
  EXPECT_EQ(Csv(*m.outbox().files), expected.str());
}

TEST_F(MonitorMachineTest, ResumedAgentResendingDifferentBitsIsAProblem) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  RecordMsg again = Batch(2, 32, 64);
  again.values[8] = std::nextafter(again.values[8], 1.0);  // step 40, one ulp off
  m.OnRecord(now_, again);
  EXPECT_EQ(m.problem(), "monitor: agent 2 sent a different value for step 40 than before");
  EXPECT_EQ(m.record().CompleteThrough(), 63) << "nothing of the batch is kept";
}

TEST_F(MonitorMachineTest, JoinRecordsFromTheFirstStepEveryColumnHas) {
  MonitorConfig c = Config();
  c.join = true;
  MonitorMachine m(c);
  Tick(m, Matched());
  EXPECT_TRUE(m.outbox().controls.empty()) << "--join sends no READY";
  Tick(m, Go());
  EXPECT_TRUE(Logged(m.outbox(), "monitor: joining a run under way"));
  m.outbox().Clear();
  for (std::uint32_t column = 0; column < 5; ++column) {  // each from the first batch after its match
    const std::int64_t first = column < 3 ? 64 : 128;
    for (std::int64_t k = first; k <= kSteps; k += kRecordBatch) m.OnRecord(now_, Batch(column, k, kRecordBatch));
  }
  Tick(m, Go());
  const MonitorOutbox& out = m.outbox();
  EXPECT_TRUE(Logged(out, "monitor: record complete from step 128 (joined mid-run)"));
  ASSERT_TRUE(out.files);
  EXPECT_EQ(out.files->kind, MonitorFiles::Kind::kJoined);
  EXPECT_EQ(out.files->from, 128);
  EXPECT_EQ(out.stop->code(), 0);
  const std::string csv = Csv(*out.files);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 73) << "header plus rows 128..200";
  EXPECT_EQ(csv.substr(csv.find('\n') + 1, 4), "128,");
  const MonitorSummary s = Summarize(m.config(), *out.files);
  EXPECT_TRUE(Has(s.json, "\"complete\": false,\n  \"complete_from\": 128,\n  \"complete_through\": 200,")) << s.json;
  ASSERT_EQ(s.after.size(), 1u);
  EXPECT_EQ(s.after[0].text,
            "monitor: 4 agents, steps 128..200 recorded (joined mid-run: steps 0..127 missing, marked incomplete; "
            "no metrics)");
}

TEST_F(MonitorMachineTest, NoRecordForTheSilenceLimitFailsNamingTheLaggard) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  Feed(m, 64, 127, 3);  // agents 3 and 4 stay at step 63
  Advance(m.config().timing.RecordSilenceLimit());
  Tick(m, Go());
  EXPECT_FALSE(m.outbox().stop) << "not past the limit yet";
  Advance(milliseconds(1));
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: no record from agent 3 after step 63 for 5 s");
  EXPECT_TRUE(m.outbox().stop->abort);
  EXPECT_EQ(m.outbox().abort_step, 63);
  ASSERT_TRUE(m.outbox().files);
  EXPECT_EQ(m.outbox().files->through, 63);
}

TEST_F(MonitorMachineTest, PauseHoldsTheRecordTimeout) {
  MonitorConfig c = Config();
  c.wait_on_fault = true;
  MonitorMachine m(c);
  StartRecording(m);
  Feed(m, 0, 63);
  MonitorTick paused = Go();
  paused.control.pauses = {{3, 1, "agent 3 lost (silent for 0.8 s)"}};
  Tick(m, paused);
  EXPECT_TRUE(Logged(m.outbox(), "monitor: run paused at step 63 (record complete through it): agent 3 lost "
                                 "(silent for 0.8 s)"));
  m.outbox().Clear();
  Advance(seconds(60));
  Tick(m, paused);
  EXPECT_FALSE(m.outbox().stop) << "a pause is no silence";
  Tick(m, Go());  // resumed
  EXPECT_TRUE(Logged(m.outbox(), "monitor: agent 3 resumed after 60 s; recording on"));
  Advance(seconds(5));
  Tick(m, Go());
  EXPECT_FALSE(m.outbox().stop) << "the wait for records starts afresh at the resume";
  Advance(milliseconds(1));
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: no record from the source after step 63 for 5 s");
}

TEST_F(MonitorMachineTest, PauseWithoutResumeOrAbortFailsAfterItsLimit) {
  MonitorConfig c = Config();
  c.wait_on_fault = true;
  MonitorMachine m(c);
  StartRecording(m);
  MonitorTick paused = Go();
  paused.control.pauses = {{3, 1, "agent 3 lost"}};
  Tick(m, paused);
  Advance(c.timing.FollowedPauseLimit());
  Tick(m, paused);
  EXPECT_FALSE(m.outbox().stop);
  Advance(milliseconds(1));
  Tick(m, paused);
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: paused with neither RESUME nor ABORT from the source");
}

TEST_F(MonitorMachineTest, RealTimeSummaryOnceEveryReportCame) {
  MonitorConfig c = Config();
  c.realtime = true;
  MonitorMachine m(c);
  MonitorTick matched = Matched();
  Tick(m, matched);
  EXPECT_TRUE(m.outbox().controls.empty()) << "the report readers are part of the barrier";
  matched.matches.report_writers = 4;
  Tick(m, matched);
  Tick(m, Go());
  m.outbox().Clear();
  Feed(m, 0, kSteps);
  for (std::uint32_t agent = 1; agent <= 4; ++agent) {
    Tick(m, Go());
    EXPECT_FALSE(m.outbox().stop) << "waiting for the report of agent " << agent;
    ReportMsg r{kRun, agent, 200, agent == 2 ? 2 : 0, 300, 3, 600, 450, {}};
    // The 600 inputs per staleness, as the 300 summed: 450 fresh, 50 each one, two, three old.
    r.stale_counts[StalenessHistogram::BucketOf(0)] = 450;
    for (std::int64_t stale : {1, 2, 3}) r.stale_counts[StalenessHistogram::BucketOf(stale)] = 50;
    m.OnReport(now_, r);
  }
  m.OnReport(now_, ReportMsg{kRun + 1, 1, 0, 0, 0, 0, 0, 0, {}});  // another run's: ignored
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().files);
  EXPECT_EQ(m.outbox().stop->code(), 0);
  const MonitorSummary s = Summarize(m.config(), *m.outbox().files);
  ASSERT_EQ(s.before.size(), 5u);
  // Merged, 2400 inputs: 1800 fresh, then 200 each one, two, three old. Nearest rank: the 1200th
  // is fresh, the 2160th two old, the 2376th three old.
  EXPECT_EQ(s.before[0].text,
            "monitor: real time: 2 of 800 updates late (0.25%), input staleness mean 0.5 p50 0 p90 2 p99 3 max 3 steps "
            "(75% as fresh as lockstep)");
  EXPECT_EQ(s.before[1].text, "monitor: inputs per staleness [steps]: 0: 1800, 1: 200, 2: 200, 3: 200");
  EXPECT_EQ(s.before[2].text, "monitor:            settling time   Delta*");
  EXPECT_EQ(s.before[3].text.rfind("monitor: real time  ", 0), 0u);
  EXPECT_EQ(s.before[4].text.rfind("monitor: lockstep   ", 0), 0u);
  EXPECT_TRUE(Has(s.json, "\"mode\": \"realtime\",\n  \"updates\": 800,\n  \"late_updates\": 2,")) << s.json;
  EXPECT_TRUE(Has(s.json, "\"staleness_max_steps\": 3,\n  \"staleness_p50_steps\": 0,\n  \"staleness_p90_steps\": 2,\n"
                          "  \"staleness_p99_steps\": 3,\n  \"staleness_histogram_steps\": {\"<=-1\": 0, \"0\": 1800, "
                          "\"1\": 200, \"2\": 200, \"3\": 200, \"4\": 0,"))
      << s.json;
  EXPECT_TRUE(Has(s.json, "\"31\": 0, \">=32\": 0},\n  \"fresh_input_fraction\": 0.75,")) << s.json;
}

// A vector run (--dim 2) in real time: the record of every component, the swarm metrics of the
// rows recorded, and the real time against the lockstep run's swarm metrics. The rows fed here
// are lockstep's, so both sides agree.
TEST_F(MonitorMachineTest, RealTimeVectorRunComparesTheSwarmWithLockstep) {
  ScenarioOptions options;
  options.graph = "grid:2x2";
  options.steps = kSteps;
  options.dim = 2;
  options.profile = "turn";
  options.ramp_time = 0.05;
  MonitorConfig c = Config();
  c.vector = VectorScenario::Build(options);
  c.scenario = c.vector->shared();
  c.realtime = true;
  MonitorMachine m(c);
  MonitorTick matched = Matched();
  matched.matches.report_writers = 4;
  Tick(m, matched);
  Tick(m, Go());
  m.outbox().Clear();
  const VectorTrajectory t = Simulate(*c.vector);
  for (std::uint32_t column = 0; column < 5; ++column)
    for (std::uint32_t component = 0; component < 2; ++component)
      for (std::int64_t k = 0; k <= kSteps; k += kRecordBatch) {
        RecordMsg r;
        r.run = kRun;
        r.agent = column;
        r.component = component;
        r.first_step = k;
        const Trajectory& one = t.components[component];
        for (std::int64_t step = k; step < k + static_cast<std::int64_t>(kRecordBatch) && step <= kSteps; ++step)
          r.values.push_back(column == 0 ? one.zs[static_cast<size_t>(step)]
                                         : one.z[static_cast<size_t>(step)][column - 1]);
        m.OnRecord(now_, r);
      }
  for (std::uint32_t agent = 1; agent <= 4; ++agent)
    m.OnReport(now_, ReportMsg{kRun, agent, 200, 0, 0, 0, 600, 600, {}});
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().files);
  EXPECT_EQ(m.outbox().stop->code(), 0);
  ASSERT_TRUE(m.outbox().files->swarm);
  const MonitorSummary s = Summarize(m.config(), *m.outbox().files);
  ASSERT_EQ(s.before.size(), 5u);
  EXPECT_EQ(s.before[2].text, "monitor:            settling time   heading lag   formation distortion max");
  EXPECT_EQ(s.before[3].text.rfind("monitor: real time  ", 0), 0u);
  EXPECT_EQ(s.before[3].text.substr(20), s.before[4].text.substr(20)) << "lockstep's rows, lockstep's metrics";
  const SwarmMetrics lockstep = SimulateSwarmMetrics(*c.vector);
  EXPECT_TRUE(Has(s.json, "\"mode\": \"realtime\",\n  \"updates\": 800,")) << s.json;
  EXPECT_TRUE(Has(s.json, "\"heading_lag_steps\": ")) << s.json;
  EXPECT_TRUE(Has(s.json, "\"lockstep_heading_lag_steps\": " +
                              (lockstep.aligned ? std::to_string(lockstep.heading_lag_steps) : "null")))
      << s.json;
  EXPECT_TRUE(Has(s.json, "\"lockstep_formation_distortion_max\": ")) << s.json;
  EXPECT_FALSE(Has(s.json, "\"lockstep_delta_star\"")) << "the scalar comparison in a vector run:\n" << s.json;
}

TEST_F(MonitorMachineTest, StopSignalKeepsEveryCompleteStep) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  Feed(m, 64, 127, 2);  // the source and agent 1 are ahead
  MonitorTick stop = Go();
  stop.stop_signal = 2;
  Tick(m, stop);
  const MonitorOutbox& out = m.outbox();
  ASSERT_TRUE(out.stop);
  EXPECT_EQ(out.stop->code(), 128 + 2);
  EXPECT_EQ(out.stop->line, "monitor: stopped by signal 2");
  EXPECT_FALSE(out.stop->abort) << "a signal stops this process; the others have their own";
  ASSERT_EQ(out.beats.size(), 1u);
  EXPECT_TRUE(out.beats[0].leaving);
  ASSERT_TRUE(out.files);
  EXPECT_EQ(out.files->through, 63);
  const std::string csv = Csv(*out.files);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 65) << "header plus rows 0..63";
  const MonitorSummary s = Summarize(m.config(), *out.files);
  EXPECT_TRUE(Has(s.json, "\"complete\": false,\n  \"complete_through\": 63,\n  \"fault\": \"stopped by signal 2\""))
      << s.json;
}

TEST_F(MonitorMachineTest, StopSignalBeforeTheBarrierWritesNothing) {
  MonitorMachine m(Config());
  MonitorTick stop;  // still discovering
  stop.stop_signal = 15;
  Tick(m, stop);
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->code(), 128 + 15);
  EXPECT_FALSE(m.outbox().files) << "nothing recorded, nothing written";
}

TEST_F(MonitorMachineTest, RefusedIdentityIsBadInput) {
  MonitorMachine m(Config());
  Tick(m, Matched());
  MonitorTick refused = Matched();
  refused.control.refused = "another monitor holds this run";
  Tick(m, refused);
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->code(), 2);
  EXPECT_EQ(m.outbox().stop->line, "monitor: refusing to run: another monitor holds this run");
}

TEST_F(MonitorMachineTest, NoGoAfterTheBarrier) {
  MonitorMachine m(Config());
  Tick(m, Matched());
  Advance(seconds(30));
  Tick(m, Matched());
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: no GO from the source after the start barrier");
  EXPECT_EQ(m.outbox().stop->code(), 3);
}

// Agent 2 killed: agent 3 saw it first, and its leaving record may reach the monitor before the
// source's ABORT that names the lost agent. The monitor says what the ABORT says, every time.
TEST_F(MonitorMachineTest, ALeavingNeighbourWaitsForTheAbortThatNamesTheLostAgent) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecord(now_, Leaving(Batch(3, 64, 64)));
  Tick(m, Go());
  EXPECT_FALSE(m.outbox().stop);
  Advance(m.config().timing.liveliness / 2);
  MonitorTick abort = Go();
  abort.control.abort = "agent 3: agent 2 lost (silent for 0.8 s) at step 64";
  Tick(m, abort);
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: run aborted: agent 3: agent 2 lost (silent for 0.8 s) at step 64");
  EXPECT_FALSE(m.outbox().stop->abort) << "the source has told everyone already";
}

TEST_F(MonitorMachineTest, AWriterGoneWaitsForTheAbortTooAndThenFailsWithoutIt) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecordWritersGone(4);
  Tick(m, Go());
  EXPECT_FALSE(m.outbox().stop);
  Advance(m.config().timing.liveliness);
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: a process left the run before the end (record complete through step 63)");
  EXPECT_TRUE(m.outbox().stop->abort);
}

TEST_F(MonitorMachineTest, RecordWriterGoneBeforeTheEndIsAProblem) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  m.OnRecordWritersGone(5);  // a refused duplicate's writer: not one of the run's
  EXPECT_TRUE(m.problem().empty());
  m.OnRecordWritersGone(4);
  EXPECT_EQ(m.problem(), "monitor: a process left the run before the end (record complete through step 63)");
}

TEST_F(MonitorMachineTest, ShutdownBeforeTheRecordIsComplete) {
  MonitorMachine m(Config());
  StartRecording(m);
  Feed(m, 0, 63);
  Feed(m, 64, 127, 4);
  MonitorTick shutdown = Go();
  shutdown.control.shutdown = true;
  Tick(m, shutdown);
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_EQ(m.outbox().stop->line, "monitor: the run ended before the record was complete (agent 4 after step 63)");
}

TEST_F(MonitorMachineTest, JoinedMonitorFailsAloneWithALeavingBeat) {
  MonitorConfig c = Config();
  c.join = true;
  MonitorMachine m(c);
  StartRecording(m);
  Feed(m, 64, 127);
  Advance(seconds(6));
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().stop);
  EXPECT_FALSE(m.outbox().stop->abort) << "a joined monitor was never part of the run";
  EXPECT_EQ(m.outbox().stop->code(), 3);
  ASSERT_FALSE(m.outbox().beats.empty());
  EXPECT_TRUE(m.outbox().beats.back().leaving);
  ASSERT_TRUE(m.outbox().files);
  EXPECT_EQ(m.outbox().files->from, 64);
  EXPECT_EQ(m.outbox().files->through, 127);
  EXPECT_TRUE(Has(Summarize(m.config(), *m.outbox().files).json, "\"complete_from\": 64,"));
}

TEST(RecordBook, HoldsTheStepsInFlightAndTheKeptOnesWhateverTheHorizon) {
  RecordBook book(2, 10'000'000);
  RecordMsg r;
  r.values.assign(kRecordBatch, 0.5);
  std::int64_t drained = 0;
  const auto batch = static_cast<std::int64_t>(kRecordBatch);
  for (std::int64_t first = 0; first < 100 * batch; first += batch) {
    r.first_step = first;
    for (std::uint32_t column = 0; column <= 2; ++column) {
      r.agent = column;
      ASSERT_EQ(book.Add(r).kind, RecordBook::Added::Kind::kStored);
    }
    const RecordRows rows = book.Drain();
    EXPECT_EQ(rows.first, drained);
    drained += static_cast<std::int64_t>(rows.zs.size());
    EXPECT_LE(book.HeldSteps(), static_cast<size_t>(RecordBook::kKeptBehind)) << "after step " << first;
  }
  EXPECT_EQ(drained, 100 * batch);
  EXPECT_EQ(book.Latest(), std::vector<double>(2, 0.5));
  // A resumed agent re-sends steps before its next: those the book still keeps are checked bit
  // for bit, older ones it no longer holds are not.
  auto resent = [&](std::uint32_t column, std::int64_t back, std::int64_t same_back, double old_value) {
    RecordMsg again;
    again.agent = column;
    again.first_step = drained - back;
    for (std::int64_t k = again.first_step; k < drained + 10; ++k)
      again.values.push_back(k < drained - same_back ? old_value : 0.5);
    return book.Add(again).kind;
  };
  EXPECT_EQ(resent(1, 10, 0, 0.25), RecordBook::Added::Kind::kRefused);
  EXPECT_EQ(resent(1, 10, 10, 0.25), RecordBook::Added::Kind::kStored);
  EXPECT_EQ(resent(2, 2000, RecordBook::kKeptBehind, 0.25), RecordBook::Added::Kind::kStored);
}

TEST_F(MonitorMachineTest, ReadoutShowsTheLastCompleteStep) {
  MonitorConfig c = Config();
  c.quiet = false;
  MonitorMachine m(c);
  StartRecording(m);
  Feed(m, 0, 63);
  Advance(milliseconds(300));
  Tick(m, Go());
  ASSERT_TRUE(m.outbox().readout);
  const ReadoutOut& r = *m.outbox().readout;
  EXPECT_FALSE(r.final_line);
  EXPECT_EQ(r.text.rfind("\r[#########                     ] step 63 of 200   ", 0), 0u) << r.text;
  EXPECT_TRUE(Has(r.text, "    210 steps/s")) << r.text;
  m.outbox().Clear();
  Advance(milliseconds(100));
  Tick(m, Go());
  EXPECT_FALSE(m.outbox().readout) << "one readout every 250 ms";
}

// Every process reads the heartbeat: four per liveliness (0.8 s), not one per 20 ms tick.
TEST_F(MonitorMachineTest, BeatsFourTimesPerLiveliness) {
  MonitorMachine m(Config());
  StartRecording(m);
  int beats = 0;
  for (int tick = 0; tick < 40; ++tick) {  // 800 ms of 20 ms ticks
    Advance(std::chrono::milliseconds(20));
    Tick(m, Go());
    beats += static_cast<int>(m.outbox().beats.size());
    for (const BeatOut& b : m.outbox().beats) EXPECT_FALSE(b.leaving);
    m.outbox().Clear();
  }
  EXPECT_EQ(beats, 4);
}


// A vector run's record: a column per (agent, component), rows of Zs's D values then the agents'
// n x D agent-major, as the vector CSV and the swarm metrics take them.
TEST(RecordBookVector, RowsHoldEveryComponentAgentMajor) {
  RecordBook book(2, 1, 2);  // 2 agents, steps 0..1, D = 2
  auto record = [](std::uint32_t agent, std::uint32_t component, std::vector<double> values) {
    RecordMsg r;
    r.run = kRun;
    r.agent = agent;
    r.component = component;
    r.values = std::move(values);
    return r;
  };
  for (std::uint32_t agent = 0; agent <= 2; ++agent)
    for (std::uint32_t c = 0; c < 2; ++c) {
      EXPECT_EQ(book.CompleteThrough(), -1);
      const double base = 10.0 * agent + c;
      EXPECT_EQ(book.Add(record(agent, c, {base, base + 0.5})).kind, RecordBook::Added::Kind::kStored);
    }
  EXPECT_EQ(book.CompleteThrough(), 1);
  const RecordRows rows = book.Drain();
  ASSERT_EQ(rows.rows(), 2);
  EXPECT_EQ(rows.dim, 2);
  EXPECT_EQ(rows.zs, (std::vector<double>{0.0, 1.0, 0.5, 1.5}));
  EXPECT_EQ(rows.z[0], (std::vector<double>{10.0, 11.0, 20.0, 21.0}));
  EXPECT_EQ(rows.z[1], (std::vector<double>{10.5, 11.5, 20.5, 21.5}));
  const RecordBook::Added z_of_planar = book.Add(record(1, 2, {1.0}));
  EXPECT_EQ(z_of_planar.kind, RecordBook::Added::Kind::kRefused);
  EXPECT_EQ(z_of_planar.problem, "monitor: record of component 2 from agent 1 in a run of 2 components");
}

}  // namespace
}  // namespace dsr::protocol
