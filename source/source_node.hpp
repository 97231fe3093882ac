#pragma once
// The source process: publishes Zs[k] step by step with the network, and coordinates the run
// (start barrier, fingerprints, end, abort).
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "dsr/core/custody.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/common.hpp"
#include "dsr/node/monitor_watch.hpp"

namespace dsr {

class SourceNode {
 public:
  SourceNode(const Scenario& scenario, const node::NodeOptions& options);
  ~SourceNode();
  int Run();

 private:
  void OnPinnedState(int topic_agent, const dsr_msgs::AgentState& s);
  void PublishAheadLocked();
  void PublishLocked(std::int64_t k);
  void PublishRecordedLocked(std::int64_t k);  // publish Zs[k] and add it to the record
  bool BarrierMatched() const;
  /// Peers (agents, the monitor) that have not yet sent READY (or FINISHED).
  std::vector<std::string> PeersWithout(bool dds::RunControl::PeerStatus::*flag) const;
  int Abort(const std::string& message, int status = 3);
  bool HasFault();
  /// A lost pinned agent: the run stops, or (--on-fault wait) pauses for it.
  void PinnedLostLocked(int id, const std::string& how);
  /// --on-fault wait: pauses the run for lost agent `agent` (once per loss).
  void PauseLocked(std::uint32_t agent, const std::string& text);
  /// --on-fault wait: pause requests, resumed agents, the longest wait. Returns the pinned
  /// agents whose custody to publish.
  std::vector<std::uint32_t> FollowFaultsLocked(node::Clock::time_point now);
  void PublishCustody(std::uint32_t agent);
  struct Paused {
    std::uint32_t number = 0;
    node::Clock::time_point since;
    std::string text;
  };
  /// RESUME for a pause, agent `instance` the one to go on with; every wait starts afresh.
  void EndPauseLocked(std::map<std::uint32_t, Paused>::iterator pause, std::uint64_t instance,
                      node::Clock::time_point now);
  void WatchMonitorLocked();  // says when the monitor goes or comes; a fault if required
  /// Only the monitor has not FINISHED: whether to end without it (gone, or late unless required).
  bool EndWithoutMonitorLocked(node::Clock::time_point now);

  const node::Clock::time_point created_ = node::Clock::now();
  const Scenario& scenario_;
  const node::NodeOptions options_;
  std::vector<int> pinned_;  // agents with B_i != 0
  int expected_peers_;

  dds::Participant participant_;
  dds::RunControl control_;
  std::unique_ptr<dds::Writer<dsr_msgs::SourceValuePubSubType>> writer_;
  std::unique_ptr<dds::Writer<dsr_msgs::RecordPubSubType>> record_writer_;
  std::vector<std::unique_ptr<dds::Reader<dsr_msgs::AgentStatePubSubType>>> pinned_readers_;
  std::unique_ptr<node::MonitorWatch> monitor_;  // none with --no-monitor
  node::CustodyPublisher custody_out_{participant_};

  node::PiMutex mutex_{options_.realtime};  // shared with the real-time clock thread
  bool started_ = false;
  std::vector<std::int64_t> pinned_progress_;  // latest step seen from each pinned agent
  std::vector<node::Clock::time_point> last_heard_;  // from each pinned agent
  std::int64_t published_ = -1;                // highest k whose Zs[k] went out
  std::string fault_;  // a pinned agent lost: the run stops with it
  dsr_msgs::SourceValue sample_;
  dsr_msgs::Record record_;
  node::Clock::time_point last_progress_;
  bool monitor_present_ = true;  // its heartbeat is on (or GO has not been sent)
  bool monitor_lost_ = false;    // a monitor went: its control reader may linger, never acknowledging
  std::optional<node::Clock::time_point> only_monitor_since_;  // every agent FINISHED, not the monitor
  // --on-fault wait.
  std::vector<StateCustody> custody_;         // what the source holds of each pinned agent
  std::map<std::uint32_t, Paused> paused_;    // lost agents the run waits for
  std::uint32_t pauses_ = 0;                  // pauses so far
  std::vector<std::uint32_t> custody_due_;    // paused pinned agents whose custody to publish
  std::vector<std::uint32_t> heard_again_;    // paused pinned agents the source heard again
  bool agent_replaced_ = false;  // the lost process's control reader may linger, never acknowledging
};

}  // namespace dsr
