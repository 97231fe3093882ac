#pragma once
// The monitor process: records every step of every agent and the source, shows a live readout,
// and writes the same CSV and JSON metrics as dsr-sim.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/common.hpp"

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

class MonitorNode {
 public:
  MonitorNode(const Scenario& scenario, const node::NodeOptions& options, MonitorOutputs outputs);
  ~MonitorNode();
  int Run();

 private:
  void OnRecord(const dsr_msgs::Record& r);
  void OnReport(const dsr_msgs::AgentReport& r);
  std::vector<JsonExtra> RealtimeSummary(const TransitionMetrics& realtime);
  std::int64_t CompleteThroughLocked() const;  // every column recorded for k <= this
  /// --on-fault wait: says when the run pauses and resumes; a pause holds the record timeout.
  void FollowPausesLocked(const std::vector<dds::RunControl::Pause>& pauses);
  /// The first step recorded for every column (0 unless joined mid-run); -1 until each has one.
  std::int64_t CompleteFromLocked() const;
  void Beat(bool leaving);  // the heartbeat agents and the source watch
  void Beat(bool leaving, std::int64_t complete_through);
  /// The record of steps from..through (every column recorded) as CSV rows.
  void WriteRowsLocked(std::int64_t from, std::int64_t through) const;
  std::string LaggardLocked() const;
  void Readout(bool final_line);
  int Finish(double ready_s, double run_s);
  void WriteIncompleteLocked(const std::string& fault);
  bool HasProblem();
  std::ostream& Say() const;  // where the human-readable lines go
  void EmitJson(const std::string& json) const;

  const Scenario& scenario_;
  const node::NodeOptions options_;
  const MonitorOutputs outputs_;
  const double start_wall_;

  dds::Participant participant_;
  dds::RunControl control_;
  std::unique_ptr<dds::Reader<dsr_msgs::RecordPubSubType>> reader_;
  std::unique_ptr<dds::Reader<dsr_msgs::AgentReportPubSubType>> report_reader_;
  std::unique_ptr<dds::Writer<dsr_msgs::MonitorBeatPubSubType>> beat_writer_;
  dsr_msgs::MonitorBeat beat_;

  mutable std::mutex mutex_;
  Trajectory trajectory_;
  std::vector<std::int64_t> next_step_;  // per column (0 = source, i = agent i): next expected k
  std::vector<std::int64_t> first_step_; // per column: first k received, -1 before any
  std::string problem_;                  // first gap or bad record: the run fails with it
  long long duplicates_ = 0;
  bool go_seen_ = false;
  bool said_from_ = false;  // "record complete from step K" printed
  std::vector<std::optional<dsr_msgs::AgentReport>> reports_;  // real-time mode, by agent
  node::Clock::time_point go_time_, last_record_;
  std::int64_t last_readout_step_ = 0;
  double readout_rate_ = 0.0;
  node::PauseFollower pauses_;  // --on-fault wait: the pauses the source announced
  node::Clock::time_point last_readout_time_;
};

}  // namespace dsr
