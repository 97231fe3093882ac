#include "dsr/protocol/monitor_machine.hpp"
#include "dsr/protocol/beta_control.hpp"

#include <algorithm>
#include <iterator>

#include "dsr/core/number_format.hpp"

namespace dsr::protocol {

namespace {
/// A stop that sends and flushes nothing (Fail and Finish add what they send).
Stop Quit(ExitStatus status, std::string line, int signal = 0) {
  Stop stop;
  stop.status = status;
  stop.signal = signal;
  stop.line = std::move(line);
  stop.flush_ms = 0;
  return stop;
}

ControlOut Control(ControlOut::Kind kind, std::int64_t step = 0) {
  ControlOut c;
  c.kind = kind;
  c.step = step;
  return c;
}

int Milliseconds(Duration d) { return static_cast<int>(std::chrono::duration_cast<milliseconds>(d).count()); }
}  // namespace

MonitorMachine::MonitorMachine(MonitorConfig config)
    : config_(std::move(config)),
      book_(config_.agents(), config_.scenario.steps, config_.dim()),
      metrics_(config_.scenario.dt, config_.scenario.zd()) {
  if (config_.vector) {
    const VectorScenario& v = *config_.vector;
    swarm_.emplace(v.shared().graph, v.dim(), v.shared().dt, v.Zd(), v.ProfileEndStep());
  }
  if (config_.realtime) reports_.resize(static_cast<size_t>(config_.agents()));
}

// ---- Samples ----

void MonitorMachine::OnRecord(Time now, const RecordMsg& r) {
  if (r.run != config_.run || phase_ == Phase::kStopped) return;
  last_record_ = now;
  RecordBook::Added added = book_.Add(r);
  if (added.kind == RecordBook::Added::Kind::kLeaving) return Departure(std::move(added.problem));
  if (!added.problem.empty()) Problem(std::move(added.problem));
  NoteIfComplete(now);
}

void MonitorMachine::OnReport(Time now, const ReportMsg& r) {
  if (r.run != config_.run || !config_.realtime || phase_ == Phase::kStopped) return;
  if (r.agent >= 1 && r.agent <= reports_.size()) reports_[r.agent - 1] = r;
  last_record_ = now;
  NoteIfComplete(now);
}

// The run's time ends with the sample that completes the record, not at the main thread's next
// look (up to a tick later: 20 ms on a 0.7 s run), which is woken for it.
void MonitorMachine::NoteIfComplete(Time now) {
  if (phase_ != Phase::kRecording || complete_at_ || !Complete()) return;
  complete_at_ = now;
  out_.wake = true;
}

void MonitorMachine::OnRecordWritersGone(int remaining) {
  if (remaining >= config_.writers()) return;  // a refused duplicate's writer went
  out_.wake = true;
  // A writer leaving before its record is complete: the process died or gave up. With
  // --on-fault wait the run may pause for it instead; if it stops, an ABORT says so.
  if (config_.wait_on_fault || phase_ != Phase::kRecording || book_.CompleteThrough() >= book_.steps()) return;
  Departure("monitor: a process left the run before the end (record complete through step " +
            std::to_string(book_.CompleteThrough()) + ")");
}

void MonitorMachine::Problem(std::string problem) {
  out_.wake = true;
  if (problem_.empty()) problem_ = std::move(problem);
}

void MonitorMachine::Departure(std::string problem) {
  if (problem_.empty()) departure_ = true;
  Problem(std::move(problem));
}

// ---- The start ----

void MonitorMachine::OnTick(Time now, const MonitorTick& tick) {
  if (tick.control.beta_decided_through > beta_decided_through_) {
    beta_decided_through_ = tick.control.beta_decided_through;
    beta_words_ = tick.control.beta_schedule_words;
  }
  switch (phase_) {
    case Phase::kMatching:
      Match(now, tick);
      break;
    case Phase::kAwaitingGo:
      AwaitGo(now, tick);
      break;
    case Phase::kRecording:
      Record(now, tick);
      break;
    case Phase::kStopped:
      break;
  }
}

bool MonitorMachine::BarrierMatched(const MonitorMatches& m) const {
  const int writers = config_.writers();
  return m.control && m.record_writers >= writers && m.beat_readers >= writers &&
         (!config_.realtime || m.report_writers >= writers - 1);
}

std::string MonitorMachine::BarrierMissing(const MonitorTick& tick) const {
  const std::string writers = std::to_string(config_.writers());
  return "monitor: start barrier not reached: " + std::to_string(tick.matches.record_writers) + " of " + writers +
         " record writers matched, " + std::to_string(tick.matches.beat_readers) + " of " + writers +
         " heartbeat readers" + (tick.control.matched ? "" : ", no control topics");
}

void MonitorMachine::Match(Time now, const MonitorTick& tick) {
  if (first_tick_) {
    first_tick_ = false;
    phase_since_ = now;
  }
  if (tick.stop_signal != 0) {
    End(Quit(ExitStatus::kSignal, "", tick.stop_signal));
    return;
  }
  if (!tick.control.abort && !BarrierMatched(tick.matches)) {
    if (now - phase_since_ >= config_.timing.ready_timeout)
      End(Quit(ExitStatus::kFailed, BarrierMissing(tick)));
    return;
  }
  // GO is kept for late readers (transient-local): seen already, the run is under way.
  joining_ = config_.join || tick.control.go;
  if (!joining_ && !tick.control.abort) out_.Send(Control(ControlOut::Kind::kReady));
  phase_ = Phase::kAwaitingGo;
  phase_since_ = now;
  AwaitGo(now, tick);
}

void MonitorMachine::AwaitGo(Time now, const MonitorTick& tick) {
  if (tick.control.refused) {  // nothing written: the run is the other's
    End(Quit(ExitStatus::kBadInput, "monitor: refusing to run: " + *tick.control.refused));
    return;
  }
  if (tick.control.go || tick.control.abort || tick.stop_signal != 0) {
    StartRecording(now, tick);
    return;
  }
  if (now - phase_since_ >= config_.timing.ready_timeout)
    End(Quit(ExitStatus::kFailed,
             std::string("monitor: no GO from the source ") + (joining_ ? "to join" : "after the start barrier")));
}

void MonitorMachine::StartRecording(Time now, const MonitorTick& tick) {
  if (joining_) Say("monitor: joining a run under way");
  ready_s_ = tick.wall_s - config_.launch_wall_s;
  go_time_ = last_record_ = last_readout_time_ = now;
  phase_ = Phase::kRecording;
  phase_since_ = now;
  Record(now, tick);
}

// ---- Recording ----

void MonitorMachine::Record(Time now, const MonitorTick& tick) {
  DrainRows();
  if (tick.stop_signal != 0) {
    Beat(true);
    Readout(now, true);
    // A stopped run keeps what it recorded, as a fault does: every step all agents completed.
    const std::string why = "stopped by signal " + std::to_string(tick.stop_signal);
    End(Quit(ExitStatus::kSignal, "monitor: " + why, tick.stop_signal));
    WriteIncomplete(why);
    return;
  }
  if (tick.control.abort) {
    Beat(true);
    Readout(now, true);
    End(Quit(ExitStatus::kFailed, "monitor: run aborted: " + *tick.control.abort));
    WriteIncomplete(*tick.control.abort);
    return;
  }
  // Every process judges the monitor alive by this stream: four beats per liveliness are enough.
  // All n + 1 of them read it; every 20 ms, it was 5000 samples/s from the monitor at n = 100.
  if (!last_beat_ || now - *last_beat_ >= config_.timing.liveliness / 4) {
    Beat(false);
    last_beat_ = now;
  }
  FollowPauses(now, tick.control);
  SayCompleteFrom();
  const bool complete = Complete();
  if (departure_ && !departure_seen_) departure_seen_ = now;
  const std::string failure = Failure(now, tick, complete);
  if (!failure.empty()) {
    Fail(failure);
    return;
  }
  if (complete) {
    Finish(now);
    return;
  }
  if (!last_print_ || now - *last_print_ > kReadoutEvery) {
    Readout(now, false);
    last_print_ = now;
  }
}

void MonitorMachine::FollowPauses(Time now, const ControlView& control) {
  const auto changes = pauses_.Follow(config_.wait_on_fault ? control.pauses : std::vector<Pause>{}, now);
  for (const auto& pause : changes.ended) {
    Say(AfterReadout() + "monitor: agent " + std::to_string(pause.agent) + " resumed after " +
        FormatShort(SecondsOf(now - changes.since)) + " s; recording on");
    last_record_ = now;  // the wait for records starts afresh
  }
  for (const auto& pause : changes.begun)
    Say(AfterReadout() + "monitor: run paused at step " + std::to_string(book_.CompleteThrough()) +
        " (record complete through it): " + pause.text);
}

void MonitorMachine::SayCompleteFrom() {
  if (said_from_ || book_.CompleteFrom() <= 0) return;
  said_from_ = true;
  Say(AfterReadout() + "monitor: record complete from step " + std::to_string(book_.CompleteFrom()) +
      " (joined mid-run)");
}

bool MonitorMachine::Complete() const {
  return book_.CompleteThrough() >= book_.steps() &&
         std::all_of(reports_.begin(), reports_.end(), [](const auto& r) { return r.has_value(); });
}

std::string MonitorMachine::Failure(Time now, const MonitorTick& tick, bool complete) const {
  const Timing& t = config_.timing;
  if (!problem_.empty() && !departure_) return problem_;
  // Waiting for the source's ABORT, which names the lost process and who saw it.
  if (!problem_.empty() && now - departure_seen_.value_or(now) >= t.liveliness) return problem_;
  if (tick.dds_failure) return "monitor: " + *tick.dds_failure;
  if (pauses_.PausedFor(now) > t.FollowedPauseLimit())
    return "monitor: paused with neither RESUME nor ABORT from the source";
  if (!complete && !pauses_.paused() && now - last_record_ > t.RecordSilenceLimit())
    return "monitor: no record from " + book_.Laggard() + " for " +
           std::to_string(std::chrono::duration_cast<seconds>(t.RecordSilenceLimit()).count()) + " s";
  if (!complete && tick.control.shutdown)
    return "monitor: the run ended before the record was complete (" + book_.Laggard() + ")";
  return "";
}

// ---- The end ----

void MonitorMachine::Fail(const std::string& failure) {
  out_.Warn("");  // ends the readout's line before the failure's
  WriteIncomplete(failure);
  // A monitor that joined mid-run was never part of the run: it goes alone, unless required.
  if (joining_ && !config_.require_monitor) {
    Beat(true);
    End(Quit(ExitStatus::kFailed, failure));
    return;
  }
  out_.abort_step = book_.CompleteThrough();
  Stop stop = Quit(ExitStatus::kFailed, failure);
  stop.abort = true;
  stop.flush_ms = Milliseconds(kAbortFlush);
  End(std::move(stop));
}

void MonitorMachine::DrainRows() {
  RecordRows rows = book_.Drain();
  if (rows.empty()) return;
  if (rows.first == 0 || metered_ > 0)  // a monitor that joined mid-run has no metrics
    for (size_t m = 0; m < rows.z.size(); ++m) {
      if (swarm_)
        swarm_->Add(rows.zs.data() + m * static_cast<size_t>(rows.dim), rows.z[m].data());
      else
        metrics_.Add(rows.z[m]);
      ++metered_;
    }
  if (!out_.rows) {
    out_.rows = std::move(rows);
    return;
  }
  RecordRows& pending = *out_.rows;
  pending.zs.insert(pending.zs.end(), rows.zs.begin(), rows.zs.end());
  pending.z.insert(pending.z.end(), std::make_move_iterator(rows.z.begin()), std::make_move_iterator(rows.z.end()));
}

TransitionMetrics MonitorMachine::MetricsSoFar() const {
  return metered_ > 0 && !swarm_ ? metrics_.Result() : TransitionMetrics{};
}

std::optional<SwarmMetrics> MonitorMachine::SwarmSoFar() const {
  if (metered_ == 0 || !swarm_) return std::nullopt;
  return swarm_->Result();
}

void MonitorMachine::Finish(Time now) {
  // FINISHED before the files: committing them (and, in real time, simulating the lockstep run
  // beside) takes a while, and the source need not wait for it (nor take the silent heartbeat
  // meanwhile for a lost monitor).
  out_.Send(Control(ControlOut::Kind::kFinished, book_.steps()));
  DrainRows();
  Readout(now, true);
  MonitorFiles files;
  files.agents = config_.agents();
  files.duplicates = book_.duplicates();
  files.through = book_.steps();
  const std::int64_t from = book_.CompleteFrom();
  if (from > 0) {
    // Joined mid-run: steps 0..from-1 are missing, so no metrics (they need the whole transition).
    files.kind = MonitorFiles::Kind::kJoined;
    files.from = from;
  } else {
    files.kind = MonitorFiles::Kind::kComplete;
    files.metrics = MetricsSoFar();
    files.swarm = SwarmSoFar();
    files.ready_s = ready_s_;
    files.run_s = SecondsOf(complete_at_.value_or(now) - go_time_);
    for (const auto& r : reports_) files.reports.push_back(*r);
  }
  files.beta_schedule = BetaScheduleRun();
  out_.files = std::move(files);
  Stop stop = Quit(ExitStatus::kSuccess, "");
  stop.flush_ms = Milliseconds(config_.timing.timeout);  // FINISHED must reach the source
  End(std::move(stop));
}

void MonitorMachine::WriteIncomplete(const std::string& fault) {
  // Every step that every agent and the source completed, marked incomplete: never a row with
  // a hole, never a silent truncation.
  DrainRows();
  MonitorFiles files;
  files.kind = MonitorFiles::Kind::kIncomplete;
  files.agents = config_.agents();
  files.through = book_.CompleteThrough();
  files.from = std::max<std::int64_t>(book_.CompleteFrom(), 0);  // > 0: joined mid-run
  if (files.from == 0) {
    files.metrics = MetricsSoFar();
    files.swarm = SwarmSoFar();
  }
  files.duplicates = book_.duplicates();
  files.fault = fault;
  files.beta_schedule = BetaScheduleRun();
  out_.files = std::move(files);
}

BetaSchedule MonitorMachine::BetaScheduleRun() const {
  if (!config_.scenario.adaptive_beta) return {};
  BetaSchedule run{BetaSwitch{0, config_.scenario.gains.beta}};  // before any verdict: the start
  if (const auto announced = UnpackSchedule(beta_words_)) run = *announced;
  // As dsr-sim writes it: the rows that take effect within the run.
  while (run.size() > 1 && run.back().from_step > config_.scenario.steps) run.pop_back();
  return run;
}

void MonitorMachine::End(Stop stop) {
  out_.End(std::move(stop));
  phase_ = Phase::kStopped;
}

void MonitorMachine::Beat(bool leaving) { out_.beats.push_back({book_.CompleteThrough(), leaving}); }

void MonitorMachine::Say(std::string text) {
  out_.log.push_back({config_.json ? LogLine::Stream::kErr : LogLine::Stream::kOut, std::move(text)});
}

std::string MonitorMachine::AfterReadout() const { return config_.quiet || config_.json ? "" : "\n"; }

}  // namespace dsr::protocol
