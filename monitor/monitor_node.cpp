#include "monitor_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>

#include "dsr/core/metrics.hpp"
#include "dsr/core/number_format.hpp"

namespace dsr {

MonitorNode::MonitorNode(const Scenario& scenario, const node::NodeOptions& options, MonitorOutputs outputs)
    : scenario_(scenario),
      options_(options),
      outputs_(std::move(outputs)),
      start_wall_(node::WallSeconds()),
      // A monitor joining beside a live one takes the next id: two participants never share ports.
      participant_(dds::WithParticipantId(options.dds, scenario.graph.size() + (outputs_.join ? 2 : 1)),
                   "dsr-monitor"),
      control_(participant_, dds::Role::kMonitor, 0, node::RunFingerprint(scenario, options), false) {
  if (outputs_.join) control_.JoinAsObserver();
  const auto rows = static_cast<size_t>(scenario.steps + 1);
  const auto n = static_cast<size_t>(scenario.graph.size());
  trajectory_.dt = scenario.dt;
  trajectory_.zs.assign(rows, 0.0);
  trajectory_.z.assign(rows, std::vector<double>(n, 0.0));
  next_step_.assign(n + 1, 0);
  first_step_.assign(n + 1, -1);
  reader_ = std::make_unique<dds::Reader<dsr_msgs::RecordPubSubType>>(
      participant_, "record", dds::RecordReaderQos(scenario.graph.size() + 1),
      [this](const dsr_msgs::Record& r) { OnRecord(r); },
      [this, writers = scenario.graph.size() + 1](int remaining) {
        if (remaining >= writers) return;  // a refused duplicate's writer went
        std::lock_guard<std::mutex> lock(mutex_);
        // A writer leaving before its record is complete: the process died or gave up. With
        // --on-fault wait the run may pause for it instead; if it stops, an ABORT says so.
        if (!options_.wait_on_fault && problem_.empty() && go_seen_ && CompleteThroughLocked() < scenario_.steps)
          problem_ = "monitor: a process left the run before the end (record complete through step " +
                     std::to_string(CompleteThroughLocked()) + ")";
        participant_.signal().Notify();
      });
  beat_writer_ = std::make_unique<dds::Writer<dsr_msgs::MonitorBeatPubSubType>>(
      participant_, "monitor", dds::BeatWriterQos());
  beat_.run_id(participant_.run_hash());
  if (options.realtime) {
    reports_.resize(n);
    report_reader_ = std::make_unique<dds::Reader<dsr_msgs::AgentReportPubSubType>>(
        participant_, "report", dds::ControlReaderQos(),
        [this](const dsr_msgs::AgentReport& r) { OnReport(r); });
  }
}

MonitorNode::~MonitorNode() {
  reader_.reset();
  report_reader_.reset();
}

void MonitorNode::Beat(bool leaving) {
  std::int64_t through;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    through = CompleteThroughLocked();
  }
  Beat(leaving, through);
}

void MonitorNode::Beat(bool leaving, std::int64_t complete_through) {
  beat_.complete_through(complete_through);
  beat_.leaving(leaving);
  beat_writer_->Write(beat_);
}

void MonitorNode::OnReport(const dsr_msgs::AgentReport& r) {
  if (r.run_id() != participant_.run_hash()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (r.agent() >= 1 && r.agent() <= reports_.size()) reports_[r.agent() - 1] = r;
  last_record_ = node::Clock::now();
}

std::vector<JsonExtra> MonitorNode::RealtimeSummary(const TransitionMetrics& realtime) {
  long long updates = 0, late = 0, stale_sum = 0, stale_max = 0, inputs = 0, fresh = 0;
  for (const auto& r : reports_) {
    updates += r->updates();
    late += r->late();
    stale_sum += r->stale_sum();
    stale_max = std::max<long long>(stale_max, r->stale_max());
    inputs += r->stale_inputs();
    fresh += r->fresh_inputs();
  }
  // What the same scenario reaches in lockstep, for comparison.
  const TransitionMetrics lockstep = ComputeMetrics(Simulate(scenario_), scenario_.zd());
  const double late_fraction = updates ? static_cast<double>(late) / static_cast<double>(updates) : 0.0;
  const double mean_stale = inputs ? static_cast<double>(stale_sum) / static_cast<double>(inputs) : 0.0;
  const double fresh_fraction = inputs ? static_cast<double>(fresh) / static_cast<double>(inputs) : 0.0;
  auto settled = [](const TransitionMetrics& m, double v) { return m.settled ? JsonNumber(v) : "null"; };
  Say() << "monitor: real time: " << late << " of " << updates << " updates late ("
        << FormatShort(100.0 * late_fraction) << "%), input staleness mean " << FormatShort(mean_stale)
        << " max " << stale_max << " steps (" << FormatShort(100.0 * fresh_fraction)
        << "% as fresh as lockstep)\n"
        << "monitor:            settling time   Delta*\n"
        << "monitor: real time  "
        << (realtime.settled ? FormatShort(realtime.settling_time) + " s" : "not settled") << "      "
        << FormatShort(realtime.delta_star) << "\n"
        << "monitor: lockstep   "
        << (lockstep.settled ? FormatShort(lockstep.settling_time) + " s" : "not settled") << "      "
        << FormatShort(lockstep.delta_star) << "\n";
  return {{"mode", "\"realtime\""},
          {"updates", std::to_string(updates)},
          {"late_updates", std::to_string(late)},
          {"late_fraction", JsonNumber(late_fraction)},
          {"staleness_mean_steps", JsonNumber(mean_stale)},
          {"staleness_max_steps", std::to_string(stale_max)},
          {"fresh_input_fraction", JsonNumber(fresh_fraction)},
          {"lockstep_settling_time", settled(lockstep, lockstep.settling_time)},
          {"lockstep_delta_star", settled(lockstep, lockstep.delta_star)},
          {"lockstep_delta", JsonNumber(lockstep.delta)}};
}

void MonitorNode::OnRecord(const dsr_msgs::Record& r) {
  if (r.run_id() != participant_.run_hash()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  last_record_ = node::Clock::now();
  const auto column = static_cast<size_t>(r.agent());
  const std::string who = column == 0 ? "the source" : "agent " + std::to_string(column);
  if (column >= next_step_.size()) {
    if (problem_.empty()) problem_ = "monitor: record from unknown agent " + std::to_string(column);
    return;
  }
  if (r.first_step() < 0) {  // a process leaving after a fault says so before it goes
    if (problem_.empty())
      problem_ = "monitor: " + who + " left the run (record complete through step " +
                 std::to_string(CompleteThroughLocked()) + ")";
    participant_.signal().Notify();
    return;
  }
  std::int64_t& next = next_step_[column];
  if (first_step_[column] < 0) {
    // A monitor joining mid-run gets each column from the first batch written after its reader
    // matched: the record is complete from the latest of these first steps on.
    first_step_[column] = r.first_step();
    next = r.first_step();
  }
  const std::int64_t last = r.first_step() + static_cast<std::int64_t>(r.values().size()) - 1;
  if (last < next) {
    ++duplicates_;
    return;
  }
  if (r.first_step() > next || last > scenario_.steps) {
    if (problem_.empty())
      problem_ = "monitor: lost the record of " + who + " for steps " + std::to_string(next) + ".." +
                 std::to_string(r.first_step() - 1);
    return;
  }
  auto value = [&](std::int64_t k) -> double& {
    return column == 0 ? trajectory_.zs[static_cast<size_t>(k)]
                       : trajectory_.z[static_cast<size_t>(k)][column - 1];
  };
  // A resumed agent sends again the steps before the ones that died with its predecessor: the
  // ones held already must be the same bits, or the resumed run is not the same run.
  for (std::int64_t k = r.first_step(); k < next; ++k) {
    const double again = r.values()[static_cast<size_t>(k - r.first_step())];
    if (std::memcmp(&again, &value(k), sizeof again) != 0) {
      if (problem_.empty())
        problem_ = "monitor: " + who + " sent a different value for step " + std::to_string(k) + " than before";
      return;
    }
  }
  for (std::int64_t k = next; k <= last; ++k) value(k) = r.values()[static_cast<size_t>(k - r.first_step())];
  next = last + 1;
}

void MonitorNode::FollowPausesLocked(const std::vector<dds::RunControl::Pause>& pauses) {
  const auto now = node::Clock::now();
  const auto changes = pauses_.Follow(pauses, now);
  for (const auto& pause : changes.ended) {
    Say() << (outputs_.quiet || outputs_.json ? "" : "\n") << "monitor: agent " << pause.agent
          << " resumed after " << FormatShort(std::chrono::duration<double>(now - changes.since).count())
          << " s; recording on" << std::endl;
    last_record_ = now;  // the wait for records starts afresh
  }
  for (const auto& pause : changes.begun) {
    Say() << (outputs_.quiet || outputs_.json ? "" : "\n") << "monitor: run paused at step "
          << CompleteThroughLocked() << " (record complete through it): " << pause.text << std::endl;
  }
}

std::int64_t MonitorNode::CompleteThroughLocked() const {
  return *std::min_element(next_step_.begin(), next_step_.end()) - 1;
}

std::int64_t MonitorNode::CompleteFromLocked() const {
  if (std::any_of(first_step_.begin(), first_step_.end(), [](std::int64_t k) { return k < 0; })) return -1;
  return *std::max_element(first_step_.begin(), first_step_.end());
}

void MonitorNode::WriteRowsLocked(std::int64_t from, std::int64_t through) const {
  if (outputs_.csv.empty()) return;
  const int n = scenario_.graph.size();
  WriteFileAtomically(outputs_.csv, [&](std::ostream& o) {
    o << CsvHeader(n) << '\n';
    for (std::int64_t k = std::max<std::int64_t>(from, 0); k <= through; ++k)
      o << CsvRow(k, trajectory_.dt, trajectory_.zs[static_cast<size_t>(k)],
                  trajectory_.z[static_cast<size_t>(k)].data(), n)
        << '\n';
  });
}

std::string MonitorNode::LaggardLocked() const {
  const auto slowest = std::min_element(next_step_.begin(), next_step_.end());
  const auto column = slowest - next_step_.begin();
  return (column == 0 ? std::string("the source") : "agent " + std::to_string(column)) + " after step " +
         std::to_string(*slowest - 1);
}

std::ostream& MonitorNode::Say() const { return outputs_.json ? std::cerr : std::cout; }

void MonitorNode::EmitJson(const std::string& json) const {
  if (outputs_.json) std::cout << json << std::flush;
}

void MonitorNode::Readout(bool final_line) {
  if (outputs_.quiet || outputs_.json) return;
  std::int64_t k;
  std::vector<double> z;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    k = std::max<std::int64_t>(CompleteThroughLocked(), 0);
    z = trajectory_.z[static_cast<size_t>(k)];
  }
  const auto now = node::Clock::now();
  const double window = std::chrono::duration<double>(now - last_readout_time_).count();
  if (window >= 0.1 || final_line) {  // a rate over a shorter window is noise
    readout_rate_ = window > 0 ? static_cast<double>(k - last_readout_step_) / window : 0.0;
    last_readout_step_ = k;
    last_readout_time_ = now;
  }
  const double rate = readout_rate_;
  double mean = 0.0, lo = z.front(), hi = z.front();
  for (double zi : z) {
    mean += zi;
    lo = std::min(lo, zi);
    hi = std::max(hi, zi);
  }
  mean /= static_cast<double>(z.size());
  const double zd = scenario_.zd();
  const bool inside = std::abs(lo - zd) <= 0.02 * std::abs(zd) && std::abs(hi - zd) <= 0.02 * std::abs(zd);
  const int width = 30;
  const int filled = static_cast<int>(width * static_cast<double>(k) / static_cast<double>(scenario_.steps));
  char line[256];
  std::snprintf(line, sizeof line,
                "\r[%-*s] step %lld of %lld  %7.0f steps/s  mean Z %.5g  spread %.3g  |mean-Zd| %.3g  %s",
                width, std::string(static_cast<size_t>(filled), '#').c_str(), static_cast<long long>(k),
                static_cast<long long>(scenario_.steps), rate, mean, hi - lo, std::abs(mean - zd),
                inside ? "within 2%   " : "outside 2%  ");
  std::cout << line << (final_line ? "\n" : "") << std::flush;
}

int MonitorNode::Finish(double ready_s, double run_s) {
  std::int64_t from;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    from = CompleteFromLocked();
    if (from > 0) {
      // Joined mid-run: steps 0..from-1 are missing, so no metrics (they need the whole transition).
      const std::vector<JsonExtra> extra{{"steps", std::to_string(scenario_.steps)},
                                         {"complete", "false"},
                                         {"complete_from", std::to_string(from)},
                                         {"complete_through", std::to_string(scenario_.steps)},
                                         {"duplicate_records", std::to_string(duplicates_)}};
      WriteRowsLocked(from, scenario_.steps);
      const std::string json = MetricsJson(scenario_.graph.size(), scenario_.gamma_bar, scenario_.gains.gamma,
                                           scenario_.gains.beta, TransitionMetrics{}, extra);
      if (!outputs_.metrics_json.empty())
        WriteFileAtomically(outputs_.metrics_json, [&](std::ostream& o) { o << json; });
      EmitJson(json);
      Say() << "monitor: " << scenario_.graph.size() << " agents, steps " << from << ".." << scenario_.steps
            << " recorded (joined mid-run: steps 0.." << from - 1 << " missing, marked incomplete; no metrics)\n";
      return 0;
    }
  }
  const TransitionMetrics m = ComputeMetrics(trajectory_, scenario_.zd());
  const double steps_per_s = run_s > 0 ? static_cast<double>(scenario_.steps) / run_s : 0.0;
  std::vector<JsonExtra> extra{{"steps", std::to_string(scenario_.steps)},
                               {"steps_per_s", FormatExact(steps_per_s)},
                               {"ready_s", FormatExact(ready_s)},
                               {"run_s", FormatExact(run_s)},
                               {"complete", "true"},
                               {"duplicate_records", std::to_string(duplicates_)}};
  if (options_.realtime) {
    const auto summary = RealtimeSummary(m);
    extra.insert(extra.end(), summary.begin(), summary.end());
  } else {
    extra.push_back({"mode", "\"lockstep\""});
  }
  if (!outputs_.csv.empty())
    WriteFileAtomically(outputs_.csv, [&](std::ostream& o) { WriteCsv(trajectory_, o); });
  const std::string json = MetricsJson(scenario_.graph.size(), scenario_.gamma_bar, scenario_.gains.gamma,
                                       scenario_.gains.beta, m, extra);
  if (!outputs_.metrics_json.empty())
    WriteFileAtomically(outputs_.metrics_json, [&](std::ostream& o) { o << json; });
  EmitJson(json);
  Say() << "monitor: " << scenario_.graph.size() << " agents, " << scenario_.steps
        << " steps recorded in full; ready " << FormatShort(ready_s) << " s after launch, "
        << FormatShort(steps_per_s) << " steps/s\n";
  if (m.settled)
    Say() << "monitor: settled at k = " << m.settling_steps << " (T_s = " << FormatShort(m.settling_time)
          << " s), Delta = " << FormatShort(m.delta) << " (Zd Delta = " << FormatShort(m.delta_zd)
          << "), Delta* = " << FormatShort(m.delta_star) << "\n";
  else
    Say() << "monitor: not settled within " << scenario_.steps << " steps\n";
  return 0;
}

void MonitorNode::WriteIncompleteLocked(const std::string& fault) {
  // Every step that every agent and the source completed, marked incomplete: never a row with
  // a hole, never a silent truncation.
  const std::int64_t through = CompleteThroughLocked();
  const std::int64_t from = std::max<std::int64_t>(CompleteFromLocked(), 0);  // > 0: joined mid-run
  Trajectory part;
  part.dt = trajectory_.dt;
  for (std::int64_t k = 0; k <= through; ++k) {
    part.zs.push_back(trajectory_.zs[static_cast<size_t>(k)]);
    part.z.push_back(trajectory_.z[static_cast<size_t>(k)]);
  }
  const TransitionMetrics m = through >= 1 && from == 0 ? ComputeMetrics(part, scenario_.zd()) : TransitionMetrics{};
  std::string quoted;
  for (char c : fault) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  std::vector<JsonExtra> extra{{"steps", std::to_string(scenario_.steps)}, {"complete", "false"}};
  if (from > 0) extra.push_back({"complete_from", std::to_string(from)});
  extra.push_back({"complete_through", std::to_string(through)});
  extra.push_back({"fault", "\"" + quoted + "\""});
  WriteRowsLocked(from, through);
  const std::string json = MetricsJson(scenario_.graph.size(), scenario_.gamma_bar, scenario_.gains.gamma,
                                       scenario_.gains.beta, m, extra);
  if (!outputs_.metrics_json.empty())
    WriteFileAtomically(outputs_.metrics_json, [&](std::ostream& o) { o << json; });
  EmitJson(json);
  if (through < from)
    std::cerr << "monitor: run incomplete before any complete step; only the CSV header written, marked "
                 "incomplete"
              << std::endl;
  else
    std::cerr << "monitor: run incomplete; steps " << from << ".." << through
              << " of every agent written, marked incomplete" << std::endl;
}

bool MonitorNode::HasProblem() {
  std::lock_guard<std::mutex> lock(mutex_);
  return !problem_.empty();
}

int MonitorNode::Run() {
  using namespace std::chrono;
  auto& signal = participant_.signal();
  node::KeepAlive(2 * options_.ready_timeout + 2 * options_.timeout);  // the barrier's waits
  const int writers = scenario_.graph.size() + 1;
  const bool matched = signal.WaitUntil(
      [&] {
        return node::StopRequested() || control_.abort_reason() ||
               (control_.Matched() && reader_->matched() >= writers && beat_writer_->matched() >= writers &&
                                         (!report_reader_ || report_reader_->matched() >= writers - 1));
      },
      options_.ready_timeout);
  if (node::StopRequested()) return 128 + node::StopSignal();
  if (!matched && !control_.abort_reason()) {
    std::cerr << "monitor: start barrier not reached: " << reader_->matched() << " of " << writers
              << " record writers matched, " << beat_writer_->matched() << " of " << writers
              << " heartbeat readers" << (control_.Matched() ? "" : ", no control topics") << std::endl;
    return 3;
  }
  // GO is kept for late readers (transient-local): seen already, the run is under way.
  const bool joining = outputs_.join || control_.go();
  if (!joining && !control_.abort_reason()) control_.Send(dsr_msgs::READY);
  if (!signal.WaitUntil([&] {
        return control_.go() || control_.abort_reason() || control_.refused() || node::StopRequested();
      },
                        options_.ready_timeout)) {
    std::cerr << "monitor: no GO from the source " << (joining ? "to join" : "after the start barrier") << std::endl;
    return 3;
  }
  if (const auto refused = control_.refused()) {  // nothing written: the run is the other's
    std::cerr << "monitor: refusing to run: " << *refused << std::endl;
    return 2;
  }
  if (joining) Say() << "monitor: joining a run under way" << std::endl;
  const double launch = outputs_.launch_time.value_or(start_wall_);
  const double ready_s = node::WallSeconds() - launch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    go_time_ = last_record_ = last_readout_time_ = node::Clock::now();
    go_seen_ = true;
  }
  auto last_print = node::Clock::now() - seconds(1);
  while (true) {
    if (node::StopRequested()) {
      Beat(true);
      Readout(true);
      std::cerr << "monitor: stopped by signal; nothing written" << std::endl;
      return 128 + node::StopSignal();
    }
    if (const auto reason = control_.abort_reason()) {
      Beat(true);
      Readout(true);
      std::cerr << "monitor: run aborted: " << *reason << std::endl;
      node::KeepAlive(std::chrono::minutes(30));  // writing the files of a long run
      std::lock_guard<std::mutex> lock(mutex_);
      WriteIncompleteLocked(*reason);
      return 3;
    }
    node::KeepAlive(2 * options_.timeout + std::chrono::seconds(5));  // one pass of this loop
    Beat(false);
    const auto pauses = options_.wait_on_fault ? control_.pauses() : std::vector<dds::RunControl::Pause>{};
    bool complete;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      FollowPausesLocked(pauses);
      if (!said_from_ && CompleteFromLocked() > 0) {
        said_from_ = true;
        Say() << (outputs_.quiet || outputs_.json ? "" : "\n") << "monitor: record complete from step "
              << CompleteFromLocked() << " (joined mid-run)" << std::endl;
      }
      std::string failure;
      complete = CompleteThroughLocked() >= scenario_.steps &&
                 std::all_of(reports_.begin(), reports_.end(), [](const auto& r) { return r.has_value(); });
      if (!problem_.empty())
        failure = problem_;
      else if (const auto dds_failure = participant_.failure())
        failure = "monitor: " + *dds_failure;
      else if (pauses_.PausedFor(node::Clock::now()) > options_.wait_timeout + 2 * options_.timeout)
        failure = "monitor: paused with neither RESUME nor ABORT from the source";
      else if (!complete && !pauses_.paused() && node::Clock::now() - last_record_ > options_.timeout)
        failure = "monitor: no record from " + LaggardLocked() + " for " +
                  std::to_string(duration_cast<seconds>(options_.timeout).count()) + " s";
      else if (!complete && control_.shutdown())
        failure = "monitor: the run ended before the record was complete (" + LaggardLocked() + ")";
      if (!failure.empty()) {
        std::cerr << "\n" << failure << std::endl;
        node::KeepAlive(std::chrono::minutes(30));  // writing the files of a long run
        WriteIncompleteLocked(failure);
        // A monitor that joined mid-run was never part of the run: it goes alone, unless required.
        if (joining && !options_.require_monitor) {
          Beat(true, CompleteThroughLocked());
          return 3;
        }
        control_.Send(dsr_msgs::ABORT, CompleteThroughLocked(), failure);
        control_.Flush(milliseconds(300));
        return 3;
      }
    }
    if (complete) break;
    if (node::Clock::now() - last_print > milliseconds(250)) {
      Readout(false);
      last_print = node::Clock::now();
    }
    signal.WaitUntil([&] { return control_.abort_reason().has_value() || HasProblem(); }, milliseconds(20));
  }
  const double run_s = duration<double>(node::Clock::now() - go_time_).count();
  // FINISHED before the files: writing a long run's CSV takes a while, and the source need not
  // wait for it (nor take the silent heartbeat meanwhile for a lost monitor).
  control_.Send(dsr_msgs::FINISHED, scenario_.steps);
  node::KeepAlive(std::chrono::minutes(30));  // writing the files of a long run
  Readout(true);
  const int status = Finish(ready_s, run_s);
  control_.Flush(options_.timeout);
  return status;
}

}  // namespace dsr
