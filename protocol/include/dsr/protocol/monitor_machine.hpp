#pragma once
// The monitor's side of the run protocol, free of DDS, threads and clocks: the start barrier
// (READY, or joining a run under way), recording every step of every agent and the source,
// watching for a silent or broken record, following pauses, the live readout, and the end:
// FINISHED and the files, or the incomplete files and ABORT. The adapter (monitor/monitor_node)
// feeds it events with the time, applies what it leaves in its outbox, and writes the files
// the outbox carries outside its lock.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/swarm_metrics.hpp"
#include "dsr/core/vector_scenario.hpp"
#include "dsr/core/trajectory.hpp"
#include "dsr/protocol/control.hpp"
#include "dsr/protocol/effects.hpp"
#include "dsr/protocol/messages.hpp"
#include "dsr/protocol/monitor_record.hpp"
#include "dsr/protocol/timing.hpp"

namespace dsr::protocol {

/// The live readout's period, and the shortest window its rate is measured over (a rate over a
/// shorter one is noise).
constexpr Duration kReadoutEvery = milliseconds(250);
constexpr Duration kReadoutRateWindow = milliseconds(100);

/// What the monitor knows of its run before it starts.
struct MonitorConfig : RunMode {
  Scenario scenario;  ///< a vector run: component x (vector->components[0])
  /// A vector run (--dim 2|3): every component, for the record's columns and the swarm metrics;
  /// none for a scalar run.
  std::optional<VectorScenario> vector;
  bool join = false;             ///< --join: a run under way, no READY
  bool quiet = false;            ///< no live readout
  bool json = false;             ///< --json: stdout is the JSON's, the human lines go to stderr
  double launch_wall_s = 0.0;    ///< wall-clock seconds of the launch, for ready_s

  int agents() const { return scenario.graph.size(); }
  int dim() const { return vector ? vector->dim() : 1; }
  /// Record writers, and heartbeat readers, of a complete barrier: every agent and the source.
  int writers() const { return agents() + 1; }
};

/// How far the monitor's endpoints have matched (the start barrier). -1: no such endpoint.
struct MonitorMatches {
  bool control = false;
  int record_writers = 0;
  int beat_readers = 0;
  int report_writers = -1;  ///< real time only
};

/// What a tick of the main thread brings.
struct MonitorTick {
  int stop_signal = 0;  ///< SIGINT or SIGTERM received (0: none)
  std::optional<std::string> dds_failure;  ///< a DDS write or callback that threw
  ControlView control;
  MonitorMatches matches;  ///< read only before GO
  double wall_s = 0.0;     ///< the wall clock, for ready_s
};

/// One heartbeat: agents and the source judge the monitor by this stream.
struct BeatOut {
  std::int64_t complete_through = -1;
  bool leaving = false;
};

/// The live readout's line, for stdout as it is (it starts with '\r'; a final one ends the line).
struct ReadoutOut {
  std::string text;
  /// The final readout closes the bar before the end's lines: it is printed before the tick's
  /// log lines; a progress readout after them.
  bool final_line = false;
};

/// What the monitor writes at its end, once every row from..through of its record has gone out
/// through MonitorOutbox::rows: the facts its metrics JSON and summary lines are made of
/// (Summarize). The adapter writes them outside its lock.
struct MonitorFiles {
  enum class Kind {
    kComplete,    ///< every step of every column (and every real-time report)
    kJoined,      ///< complete from step `from` > 0 on: joined mid-run, no metrics
    kIncomplete,  ///< a failed run: every step every column completed, marked incomplete
  };
  Kind kind = Kind::kIncomplete;
  int agents = 0;             ///< the CSV's columns z1..zn
  std::int64_t from = 0;      ///< the first row's step
  std::int64_t through = -1;  ///< the last row's step (< from: no row)
  /// The rows' metrics, computed as they went out (from = 0 and a row at least: else empty).
  TransitionMetrics metrics;
  /// A vector run's: the swarm metrics of the rows, as dsr-sim's (from = 0 and a row at least).
  std::optional<SwarmMetrics> swarm;
  long long duplicates = 0;
  double ready_s = 0.0;  ///< kComplete: GO, in seconds after the launch
  double run_s = 0.0;    ///< kComplete: GO to the last record
  std::string fault;     ///< kIncomplete: why the run failed
  std::vector<ReportMsg> reports;  ///< kComplete in real time: every agent's, by agent
  /// --beta adaptive: the source's schedule as last announced, the rows taking effect by the
  /// last step (the JSON's "beta_schedule", beta-schedule.csv beside it).
  BetaSchedule beta_schedule;
};

/// The files' account, made from MonitorFiles alone.
struct MonitorSummary {
  std::vector<LogLine> before;  ///< printed before the files are written
  std::string json;             ///< the metrics JSON (file, and stdout under --json)
  std::vector<LogLine> after;   ///< printed after
};

/// The metrics JSON and the summary lines: pure, but in real time it simulates the lockstep run
/// beside, which takes a while for a long one, so the adapter calls it outside its lock.
MonitorSummary Summarize(const MonitorConfig& config, const MonitorFiles& files);

struct MonitorOutbox : CommonOutbox {
  std::vector<BeatOut> beats;         ///< to send, in order
  std::optional<ReadoutOut> readout;  ///< the newest readout line
  /// Steps every column completed since the last tick, in order: the CSV's next rows (dsr-sim's
  /// contract), appended by the adapter as the run goes.
  std::optional<RecordRows> rows;
  std::optional<MonitorFiles> files;  ///< to write, after `rows`, `log` and stop->line
  /// With stop->abort: the ABORT's step (the record is complete through it). The monitor sends
  /// ABORT after its files, and flushes its control writer for stop->flush_ms when it sent ABORT
  /// or (a successful stop) FINISHED.
  std::int64_t abort_step = 0;
  bool wake = false;  ///< the main thread should look now (a problem, a process leaving)

  void Clear() { *this = MonitorOutbox{}; }
};

class MonitorMachine {
 public:
  enum class Phase {
    kMatching,    ///< waiting for every endpoint to match
    kAwaitingGo,  ///< READY sent (or joining: not)
    kRecording,
    kStopped,
  };

  explicit MonitorMachine(MonitorConfig config);

  // Samples (receive threads).
  void OnRecord(Time now, const RecordMsg& r);
  void OnReport(Time now, const ReportMsg& r);
  /// A record writer went away; `remaining` are still matched.
  void OnRecordWritersGone(int remaining);

  /// The main thread, every few milliseconds and whenever woken.
  void OnTick(Time now, const MonitorTick& tick);

  Phase phase() const { return phase_; }
  const MonitorOutbox& outbox() const { return out_; }
  MonitorOutbox& outbox() { return out_; }
  const MonitorConfig& config() const { return config_; }
  const RecordBook& record() const { return book_; }
  /// The first problem of the record ("" if none): the run fails with it at the next tick.
  const std::string& problem() const { return problem_; }

 private:
  // Start.
  void Match(Time now, const MonitorTick& tick);
  bool BarrierMatched(const MonitorMatches& m) const;
  std::string BarrierMissing(const MonitorTick& tick) const;
  void AwaitGo(Time now, const MonitorTick& tick);
  void StartRecording(Time now, const MonitorTick& tick);
  // Recording.
  void Record(Time now, const MonitorTick& tick);
  void FollowPauses(Time now, const ControlView& control);
  void SayCompleteFrom();
  bool Complete() const;
  void NoteIfComplete(Time now);
  std::string Failure(Time now, const MonitorTick& tick, bool complete) const;
  void Problem(std::string problem);
  void Departure(std::string problem);
  // The end.
  void Fail(const std::string& failure);
  void Finish(Time now);
  void End(Stop stop);
  void WriteIncomplete(const std::string& fault);
  /// Hands the steps completed since the last call to the outbox and the metrics.
  void DrainRows();
  TransitionMetrics MetricsSoFar() const;
  std::optional<SwarmMetrics> SwarmSoFar() const;
  void Beat(bool leaving);
  void Readout(Time now, bool final_line);
  /// A human line: stdout, or stderr under --json.
  void Say(std::string text);
  /// "\n" where a readout line is to be ended first, else "".
  std::string AfterReadout() const;

  const MonitorConfig config_;
  Phase phase_ = Phase::kMatching;
  Time phase_since_;
  bool first_tick_ = true;
  bool joining_ = false;
  MonitorOutbox out_;

  RecordBook book_;
  MetricsAccumulator metrics_;  // fed the drained rows, from step 0 (not when joined mid-run)
  // A vector run's metrics instead, fed the same rows as dsr-sim feeds its own.
  std::optional<SwarmMetricsAccumulator> swarm_;
  std::int64_t metered_ = 0;    // rows fed to metrics_
  std::string problem_;  // the first gap or bad record: the run fails with it
  // A process leaving (its leaving record, or its writer gone) is what a fault does to its
  // neighbours: the fault itself, who was lost and who saw it, comes as ABORT from the source.
  // The run fails with the departure only if no ABORT came within a liveliness of the next tick.
  bool departure_ = false;
  std::optional<Time> departure_seen_;
  std::vector<std::optional<ReportMsg>> reports_;  // real time, by agent
  std::int64_t beta_decided_through_ = -1;        // --beta adaptive: the newest verdict's window
  std::vector<std::uint64_t> beta_words_;         // and its schedule
  BetaSchedule BetaScheduleRun() const;
  PauseFollower pauses_;
  bool said_from_ = false;  // "record complete from step K" said
  double ready_s_ = 0.0;
  Time go_time_, last_record_;
  std::optional<Time> complete_at_;  // the sample that completed the record (the run's end)
  std::optional<Time> last_beat_;
  // The readout.
  std::optional<Time> last_print_;
  Time last_readout_time_;
  std::int64_t last_readout_step_ = 0;
  double readout_rate_ = 0.0;
};

}  // namespace dsr::protocol
