#pragma once
// The source process: the DDS shell of protocol::SourceMachine, which publishes Zs[k] step by
// step with the network and coordinates the run (start barrier, fingerprints, end, abort).
// This class owns the endpoints, turns their callbacks into the machine's events under one
// lock, ticks it from the main thread and applies what it asks for.
#include <memory>
#include <optional>
#include <vector>

#include "dsr/core/scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/common.hpp"
#include "dsr/node/hub_participants.hpp"
#include "dsr/protocol/source_machine.hpp"

namespace dsr {

class SourceNode {
 public:
  SourceNode(const Scenario& scenario, const node::NodeOptions& options);
  ~SourceNode();
  /// The whole run; returns the exit code.
  int Run();

 private:
  using Machine = protocol::SourceMachine;

  /// By block: whether it has pinned agents (the Zs and their states travel on its participant).
  std::vector<bool> BlocksWithPinnedAgents() const;
  void CreateWriters();
  void CreateReaders();
  // Callbacks (DDS receive threads).
  void OnPinnedState(int topic_agent, const dsr_msgs::AgentState& s);
  void OnPinnedWritersGone(int agent, int remaining);
  void OnMonitorBeat(const dsr_msgs::MonitorBeat& beat);
  void OnMonitorWritersGone(int remaining);
  /// After an event: writes the Zs and records it asked for; wakes the main thread if it asks.
  void WriteSamplesLocked();
  // The main thread.
  protocol::SourceTick ReadTick() const;
  /// One tick of the machine, its effects applied; the stop, if the run is over.
  std::optional<protocol::Stop> Tick();
  void SendControlsLocked();
  /// Waits for the next tick: kTickEvery, or less if something happened.
  void WaitForNews();
  /// Real time: Zs[k+1] at slot k, on this thread raised to the clock's priority.
  void RunClock();
  /// Ends the run as `stop` says; returns the exit code.
  int Finish(const protocol::Stop& stop);
  /// The farewell sample, then the stream writers deleted: the pinned agents stop at once.
  void Leave();

  using ZsWriter = dds::Writer<dsr_msgs::SourceValuePubSubType>;

  const node::Clock::time_point created_ = node::Clock::now();
  const node::NodeOptions options_;
  node::HubParticipants participants_;  // one per block of agents (protocol::ParticipantLayout)
  dds::Participant& participant_;       // the first: the monitor's, the record's, the news
  dds::RunControl control_;             // on every participant
  std::vector<std::unique_ptr<ZsWriter>> writers_;  // one per block with pinned agents
  std::unique_ptr<dds::Writer<dsr_msgs::RecordPubSubType>> record_writer_;
  std::vector<std::unique_ptr<node::CustodyPublisher>> custody_out_;  // one per block

  node::PiMutex mutex_{options_.realtime};  // shared with the real-time clock thread
  Machine machine_;                         // guarded by mutex_
  dsr_msgs::SourceValue sample_;            // reused: the hot path allocates nothing
  dsr_msgs::Record record_;
  // Last: their callbacks use everything above (and the destructor deletes them first).
  std::vector<std::unique_ptr<dds::Reader<dsr_msgs::AgentStatePubSubType>>> pinned_readers_;
  std::unique_ptr<dds::Reader<dsr_msgs::MonitorBeatPubSubType>> beat_reader_;  // none with --no-monitor
};

}  // namespace dsr
