#include "monitor_node.hpp"

#include <filesystem>

#include <iostream>
#include <utility>

#include "dsr/core/trajectory.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/protocol/participant_ids.hpp"
#include "dsr/dds/qos.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/node_options.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/node/watchdog.hpp"

namespace dsr {

namespace {

// A monitor joining beside a live one takes other ids: two participants never share ports.
protocol::Hub MonitorHub(bool joining) { return joining ? protocol::Hub::kJoiningMonitor : protocol::Hub::kMonitor; }

// The record writers of a block: its agents, and on the first the source.
int RecordWritersOf(const protocol::ParticipantLayout& layout, int block) {
  return layout.LastAgentOf(block) - layout.FirstAgentOf(block) + 1 + (block == 0 ? 1 : 0);
}

using std::chrono::milliseconds;

/// The main loop looks this often, and at once when woken: also the heartbeat's period.
constexpr milliseconds kTick{20};

protocol::MonitorConfig ConfigFor(const Scenario& scenario, const node::NodeOptions& options,
                                  const MonitorOutputs& outputs, std::uint64_t run, double start_wall,
                                  const std::optional<VectorScenario>& vector) {
  protocol::MonitorConfig c;
  static_cast<protocol::RunMode&>(c) = node::RunModeOf(options, run);
  c.scenario = scenario;
  c.vector = vector;
  c.join = outputs.join;
  c.quiet = outputs.quiet;
  c.json = outputs.json;
  c.launch_wall_s = outputs.launch_time.value_or(start_wall);
  return c;
}

}  // namespace

MonitorNode::MonitorNode(const Scenario& scenario, const node::NodeOptions& options, MonitorOutputs outputs,
                         const std::optional<VectorScenario>& vector)
    : options_(options),
      outputs_(std::move(outputs)),
      start_wall_(node::WallSeconds()),
      participants_(options.dds, dds::LayoutOf(options.dds, scenario.graph.size()), MonitorHub(outputs_.join),
                    "dsr-monitor"),
      participant_(participants_.home()),
      control_(participant_, dds::Role::kMonitor, 0, node::RunFingerprint(scenario, options, vector), false),
      config_(ConfigFor(scenario, options, outputs_, participant_.run_hash(), start_wall_, vector)),
      host_(Machine(config_), MonitorEffects{}, false, participant_.signal()) {
  if (!outputs_.csv.empty()) csv_ = std::make_unique<CsvFile>(outputs_.csv, scenario.graph.size(), config_.dim());
  if (outputs_.join) control_.JoinAsObserver();
  beat_.run_id(participant_.run_hash());
  const protocol::ParticipantLayout& layout = participants_.layout();
  for (int block = 0; block < participants_.blocks(); ++block) {
    dds::Participant& participant = participants_.OfBlock(block);
    const int writers = RecordWritersOf(layout, block);
    host_.Locked([writers](Machine&, MonitorEffects& e) { e.record_writers.push_back(writers); });
    readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::RecordPubSubType>>(
        participant, "record", dds::RecordReaderQos(writers), [this](const dsr_msgs::Record& r) { OnRecord(r); },
        [this, block](int remaining) { OnRecordWritersGone(block, remaining); }));
    beat_writers_.push_back(
        std::make_unique<dds::Writer<dsr_msgs::MonitorBeatPubSubType>>(participant, "monitor", dds::BeatWriterQos()));
    if (options.realtime)
      report_readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::AgentReportPubSubType>>(
          participant, "report", dds::ControlReaderQos(),
          [this](const dsr_msgs::AgentReport& r) { OnReport(r); }));
  }
  participants_.Enable();
}

MonitorNode::~MonitorNode() {
  readers_.clear();  // after this no callback runs: the machine may go
  report_readers_.clear();
}

// ---- Receive threads ----

void MonitorNode::OnRecord(const dsr_msgs::Record& r) {
  host_.Locked([&](Machine& m, MonitorEffects& e) {
    e.record.run = r.run_id();
    e.record.agent = r.agent();
    e.record.first_step = r.first_step();
    e.record.component = r.axis();
    e.record.values.assign(r.values().begin(), r.values().end());  // the buffer is reused: no allocation
    m.OnRecord(node::Clock::now(), e.record);
  });
}

void MonitorNode::OnReport(const dsr_msgs::AgentReport& r) {
  const protocol::ReportMsg report = node::FromDds(r);
  host_.Locked([&](Machine& m, MonitorEffects&) { m.OnReport(node::Clock::now(), report); });
}

void MonitorNode::OnRecordWritersGone(int block, int remaining) {
  host_.Locked([&](Machine& m, MonitorEffects& e) {
    // The machine counts the writers of the whole run: the blocks no writer left keep theirs.
    e.record_writers[static_cast<std::size_t>(block)] = remaining;
    int total = 0;
    for (int writers : e.record_writers) total += writers;
    m.OnRecordWritersGone(total);
  });
}

// ---- The main thread ----

protocol::MonitorTick MonitorNode::ReadTick() const {
  protocol::MonitorTick tick;
  tick.stop_signal = node::StopSignal();
  tick.dds_failure = participants_.failure();
  tick.control = node::ViewOf(control_, true);
  tick.matches.control = tick.control.matched;
  for (const auto& reader : readers_) tick.matches.record_writers += reader->matched();
  for (const auto& writer : beat_writers_) tick.matches.beat_readers += writer->matched();
  if (!report_readers_.empty()) tick.matches.report_writers = 0;  // -1: none, not real time
  for (const auto& reader : report_readers_) tick.matches.report_writers += reader->matched();
  tick.wall_s = node::WallSeconds();
  return tick;
}

int MonitorNode::Run() { return host_.Loop([this] { return Look(); }); }

node::NextLook MonitorNode::Look() {
  const protocol::MonitorTick tick = ReadTick();  // without our lock: RunControl takes its own
  bool recording = false;
  const protocol::MonitorOutbox out = host_.Take([&](Machine& m, MonitorEffects&) {
    m.OnTick(node::Clock::now(), tick);
    recording = m.phase() == Machine::Phase::kRecording;
  });
  if (const auto status = Apply(out)) return node::NextLook::Done(*status);
  // The start has two waits (the barrier, then GO), each up to --ready-timeout.
  const protocol::Timing& timing = config_.timing;
  node::KeepAlive(node::Millis(recording ? timing.LoopWatch() : timing.CoordinatorBarrierWatch()));
  return node::NextLook::Within(kTick);  // any notification (a match, control, a problem) ends the wait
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
  for (const auto& writer : beat_writers_) writer->Write(beat_);
}

void MonitorNode::AppendRows(const protocol::RecordRows& rows) {
  if (!csv_) return;
  const double dt = config_.scenario.dt;
  const auto dim = static_cast<size_t>(rows.dim);
  for (size_t m = 0; m < rows.z.size(); ++m)
    if (dim == 1)
      csv_->Append(rows.first + static_cast<std::int64_t>(m), dt, rows.zs[m], rows.z[m]);
    else
      csv_->AppendVector(rows.first + static_cast<std::int64_t>(m), dt, rows.zs.data() + m * dim, rows.z[m].data());
}

void MonitorNode::WriteFiles(const protocol::MonitorFiles& files) {
  node::KeepAlive(node::Millis(protocol::kWriteFilesLimit), "writing its files");  // a real-time run's lockstep beside
  const protocol::MonitorSummary summary = protocol::Summarize(config_, files);
  for (const auto& line : summary.before) node::Print(line);
  if (csv_) csv_->Commit();
  if (!outputs_.metrics_json.empty())
    WriteFileAtomically(outputs_.metrics_json, [&](std::ostream& o) { o << summary.json; });
  // --beta adaptive: the schedule as dsr-sim --beta-schedule replays it, beside the JSON.
  if (!outputs_.metrics_json.empty() && !files.beta_schedule.empty()) {
    const std::filesystem::path beside = std::filesystem::path(outputs_.metrics_json).parent_path() / "beta-schedule.csv";
    WriteFileAtomically(beside.string(), [&](std::ostream& o) { WriteBetaScheduleCsv(files.beta_schedule, o); });
  }
  if (outputs_.json) std::cout << summary.json << std::flush;
  for (const auto& line : summary.after) node::Print(line);
}

}  // namespace dsr
