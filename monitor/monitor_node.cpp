#include "monitor_node.hpp"

#include <iostream>
#include <utility>

#include "dsr/core/trajectory.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/protocol/participant_ids.hpp"

namespace dsr {

namespace {

// A monitor joining beside a live one takes the next id: two participants never share ports.
// Either talks to every participant.
dds::DdsOptions MonitorDds(const Graph& graph, const dds::DdsOptions& options, bool joining) {
  const int id = protocol::MonitorParticipant(graph, joining);
  return dds::WithPeers(dds::WithParticipantId(options, id), protocol::HubPeers(graph, id));
}

using std::chrono::milliseconds;

/// The main loop looks this often, and at once when woken: also the heartbeat's period.
constexpr milliseconds kTick{20};

protocol::MonitorConfig ConfigFor(const Scenario& scenario, const node::NodeOptions& options,
                                  const MonitorOutputs& outputs, std::uint64_t run, double start_wall) {
  protocol::MonitorConfig c;
  static_cast<protocol::RunMode&>(c) = node::RunModeOf(options, run);
  c.scenario = scenario;
  c.join = outputs.join;
  c.quiet = outputs.quiet;
  c.json = outputs.json;
  c.launch_wall_s = outputs.launch_time.value_or(start_wall);
  return c;
}

}  // namespace

MonitorNode::MonitorNode(const Scenario& scenario, const node::NodeOptions& options, MonitorOutputs outputs)
    : options_(options),
      outputs_(std::move(outputs)),
      start_wall_(node::WallSeconds()),
      participant_(MonitorDds(scenario.graph, options.dds, outputs_.join), "dsr-monitor"),
      control_(participant_, dds::Role::kMonitor, 0, node::RunFingerprint(scenario, options), false),
      machine_(ConfigFor(scenario, options, outputs_, participant_.run_hash(), start_wall_)) {
  if (!outputs_.csv.empty()) csv_ = std::make_unique<CsvFile>(outputs_.csv, scenario.graph.size());
  if (outputs_.join) control_.JoinAsObserver();
  const int writers = machine_.config().writers();
  reader_ = std::make_unique<dds::Reader<dsr_msgs::RecordPubSubType>>(
      participant_, "record", dds::RecordReaderQos(writers), [this](const dsr_msgs::Record& r) { OnRecord(r); },
      [this](int remaining) { OnRecordWritersGone(remaining); });
  beat_writer_ = std::make_unique<dds::Writer<dsr_msgs::MonitorBeatPubSubType>>(participant_, "monitor",
                                                                                dds::BeatWriterQos());
  beat_.run_id(participant_.run_hash());
  if (options.realtime)
    report_reader_ = std::make_unique<dds::Reader<dsr_msgs::AgentReportPubSubType>>(
        participant_, "report", dds::ControlReaderQos(), [this](const dsr_msgs::AgentReport& r) { OnReport(r); });
  participant_.Enable();
}

MonitorNode::~MonitorNode() {
  reader_.reset();  // after this no callback runs: the machine may go
  report_reader_.reset();
}

// ---- Receive threads ----

void MonitorNode::OnRecord(const dsr_msgs::Record& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  record_.run = r.run_id();
  record_.agent = r.agent();
  record_.first_step = r.first_step();
  record_.values.assign(r.values().begin(), r.values().end());  // the buffer is reused: no allocation
  machine_.OnRecord(node::Clock::now(), record_);
  WakeIfAskedLocked();
}

void MonitorNode::OnReport(const dsr_msgs::AgentReport& r) {
  const protocol::ReportMsg m = node::FromDds(r);
  std::lock_guard<std::mutex> lock(mutex_);
  machine_.OnReport(node::Clock::now(), m);
  WakeIfAskedLocked();
}

void MonitorNode::OnRecordWritersGone(int remaining) {
  std::lock_guard<std::mutex> lock(mutex_);
  machine_.OnRecordWritersGone(remaining);
  WakeIfAskedLocked();
}

void MonitorNode::WakeIfAskedLocked() {
  if (!machine_.outbox().wake) return;
  machine_.outbox().wake = false;
  participant_.signal().Notify();  // safe under any lock: the main loop's wait takes none of ours
}

// ---- The main thread ----

protocol::MonitorTick MonitorNode::Look() const {
  protocol::MonitorTick tick;
  tick.stop_signal = node::StopSignal();
  tick.dds_failure = participant_.failure();
  tick.control = node::ViewOf(control_, true);
  tick.matches.control = tick.control.matched;
  tick.matches.record_writers = reader_->matched();
  tick.matches.beat_readers = beat_writer_->matched();
  tick.matches.report_writers = report_reader_ ? report_reader_->matched() : -1;
  tick.wall_s = node::WallSeconds();
  return tick;
}

int MonitorNode::Run() {
  using Phase = protocol::MonitorMachine::Phase;
  const protocol::Timing& timing = machine_.config().timing;
  auto& signal = participant_.signal();
  while (true) {
    const std::uint64_t seen = signal.generation();
    const protocol::MonitorTick tick = Look();  // without our lock: RunControl takes its own
    protocol::MonitorOutbox out;
    Phase phase;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      machine_.OnTick(node::Clock::now(), tick);
      out = std::move(machine_.outbox());
      machine_.outbox().Clear();
      phase = machine_.phase();
    }
    if (const auto status = Apply(out)) return *status;
    // The start has two waits (the barrier, then GO), each up to --ready-timeout.
    node::KeepAlive(node::Millis(phase == Phase::kRecording ? timing.LoopWatch() : timing.CoordinatorBarrierWatch()));
    signal.WaitPast(seen, kTick);  // any notification (a match, control, a problem) ends the wait
  }
}

std::optional<int> MonitorNode::Apply(const protocol::MonitorOutbox& out) {
  for (const auto& beat : out.beats) Beat(beat);
  if (out.rows) AppendRows(*out.rows);
  if (out.readout && out.readout->final_line) std::cout << out.readout->text << std::flush;
  for (const auto& line : out.log) node::Print(line);
  for (const auto& c : out.controls) control_.Send(c);
  if (out.readout && !out.readout->final_line) std::cout << out.readout->text << std::flush;
  if (!out.stop) return std::nullopt;
  const protocol::Stop& stop = *out.stop;
  if (!stop.line.empty()) std::cerr << stop.line << std::endl;
  if (out.files) WriteFiles(*out.files);
  if (stop.abort) control_.Send(dsr_msgs::ABORT, out.abort_step, stop.line);
  // A dead peer never acknowledges: every flush is bounded.
  if (stop.abort || stop.status == ExitStatus::kSuccess) control_.Flush(milliseconds(stop.flush_ms));
  return stop.code();
}

void MonitorNode::Beat(const protocol::BeatOut& beat) {
  beat_.complete_through(beat.complete_through);
  beat_.leaving(beat.leaving);
  beat_writer_->Write(beat_);
}

void MonitorNode::AppendRows(const protocol::RecordRows& rows) {
  if (!csv_) return;
  const double dt = machine_.config().scenario.dt;
  for (size_t m = 0; m < rows.zs.size(); ++m)
    csv_->Append(rows.first + static_cast<std::int64_t>(m), dt, rows.zs[m], rows.z[m]);
}

void MonitorNode::WriteFiles(const protocol::MonitorFiles& files) {
  node::KeepAlive(node::Millis(protocol::kWriteFilesLimit), "writing its files");  // a real-time run's lockstep beside
  const protocol::MonitorSummary summary = protocol::Summarize(machine_.config(), files);
  for (const auto& line : summary.before) node::Print(line);
  if (csv_) csv_->Commit();
  if (!outputs_.metrics_json.empty())
    WriteFileAtomically(outputs_.metrics_json, [&](std::ostream& o) { o << summary.json; });
  if (outputs_.json) std::cout << summary.json << std::flush;
  for (const auto& line : summary.after) node::Print(line);
}

}  // namespace dsr
