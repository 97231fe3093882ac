#pragma once
// The monitor process: the DDS shell of protocol::MonitorMachine. It owns the endpoints, turns
// their callbacks into the machine's events under one lock, ticks the machine from its main
// loop, and applies what the machine leaves in its outbox (heartbeats, readout, lines, control
// messages, the files) with that lock released.
#include <memory>
#include <optional>
#include <string>

#include <optional>

#include "dsr/core/scenario.hpp"
#include "dsr/core/vector_scenario.hpp"
#include "dsr/core/trajectory.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/hub_participants.hpp"
#include "dsr/node/machine_host.hpp"
#include "dsr/protocol/monitor_machine.hpp"
#include "dsr/node/node_options.hpp"

namespace dsr {

struct MonitorOutputs {
  std::string csv;
  std::string metrics_json;
  bool quiet = false;
  /// The metrics JSON on stdout at the end (complete or not), the human lines on stderr: for scripts.
  bool json = false;
  std::optional<double> launch_time;  ///< wall-clock seconds of the launch, for ready_s
  /// --join: the run is under way (a monitor restarted, or one beside the first): no READY, and
  /// a participant id of its own. A monitor that finds GO already sent joins without it too.
  bool join = false;
};

/// What the monitor's effects mean (node::MachineHost's Effects): all of them applied by the main
/// thread with the lock released (heartbeats, readout, lines, control messages, the files); its
/// events write nothing. It keeps the receive threads' buffers and counts.
struct MonitorEffects {
  protocol::RecordMsg record;      // OnRecord's buffer, reused: no allocation
  std::vector<int> record_writers;  // each block's, as its last change said

  void Apply(protocol::MonitorOutbox&) {}
  void SetAside(protocol::MonitorOutbox& out, protocol::MonitorOutbox& aside) {
    aside = std::move(out);
    out.Clear();
  }
};

class MonitorNode {
 public:
  /// `vector`: a vector run (--dim 2|3), whose component x is `scenario`; none for a scalar run.
  MonitorNode(const Scenario& scenario, const node::NodeOptions& options, MonitorOutputs outputs,
              const std::optional<VectorScenario>& vector = std::nullopt);
  ~MonitorNode();
  int Run();

 private:
  // Receive threads: each takes the lock and hands the machine one event.
  void OnRecord(const dsr_msgs::Record& r);
  void OnReport(const dsr_msgs::AgentReport& r);
  void OnRecordWritersGone(int block, int remaining);
  using Machine = protocol::MonitorMachine;
  using Host = node::MachineHost<Machine, MonitorEffects>;

  // The main thread.
  protocol::MonitorTick ReadTick() const;
  node::NextLook Look();
  /// The machine's effects, applied without the lock; the exit status once it stopped.
  std::optional<int> Apply(const protocol::MonitorOutbox& out);
  void Beat(const protocol::BeatOut& beat);
  /// The CSV's next rows, written as the run goes (renamed into place with the files).
  void AppendRows(const protocol::RecordRows& rows);
  void WriteFiles(const protocol::MonitorFiles& files);

  const node::NodeOptions options_;
  const MonitorOutputs outputs_;
  const double start_wall_;

  node::HubParticipants participants_;  // one per block of agents (protocol::ParticipantLayout)
  dds::Participant& participant_;       // the first: control with the source, the news
  dds::RunControl control_;
  // One of each per block: the block's agents (and on the first, the source) write and read them.
  std::vector<std::unique_ptr<dds::Reader<dsr_msgs::RecordPubSubType>>> readers_;
  std::vector<std::unique_ptr<dds::Reader<dsr_msgs::AgentReportPubSubType>>> report_readers_;
  std::vector<std::unique_ptr<dds::Writer<dsr_msgs::MonitorBeatPubSubType>>> beat_writers_;
  dsr_msgs::MonitorBeat beat_;
  std::unique_ptr<CsvFile> csv_;  // main thread only
  const protocol::MonitorConfig config_;  // the machine's, constant
  Host host_;
};

}  // namespace dsr
