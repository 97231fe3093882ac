#pragma once
// The source process: the DDS shell of protocol::SourceMachine, which publishes Zs[k] step by
// step with the network and coordinates the run (start barrier, fingerprints, end, abort).
// This class owns the endpoints, turns their callbacks into the machine's events under one
// lock, ticks it from the main thread and applies what it asks for.
#include <memory>
#include <optional>
#include <vector>

#include <optional>

#include "dsr/core/scenario.hpp"
#include "dsr/core/vector_scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/custody_publisher.hpp"
#include "dsr/node/hub_participants.hpp"
#include "dsr/node/machine_host.hpp"
#include "dsr/protocol/source_machine.hpp"
#include "dsr/node/node_options.hpp"

namespace dsr {

using SourceZsWriter = dds::Writer<dsr_msgs::SourceValuePubSubType>;
using SourceRecordWriter = dds::Writer<dsr_msgs::RecordPubSubType>;

/// A pinned agent's state, from a receive thread (node::MachineHost::Post).
struct SourceMail {
  int topic_agent;
  protocol::StateMsg state;
};

/// What the source's effects mean (node::MachineHost's Effects): the Zs and records written
/// right after each event, under the host's lock (the hot path: a pinned agent's state in, Zs
/// out, no wake-up); the log, the custody and the stop set aside for the main thread.
struct SourceEffects {
  std::vector<SourceZsWriter*> writers;  // one per block with pinned agents; none once it left
  SourceRecordWriter* record = nullptr;  // none without a monitor, or once it left
  dsr_msgs::SourceValue sample;          // reused: the hot path allocates nothing
  dsr_msgs::Record record_out;

  void Apply(protocol::SourceOutbox& out);
  void SetAside(protocol::SourceOutbox& out, protocol::SourceOutbox& aside);
  void Feed(protocol::SourceMachine& machine, node::Clock::time_point now, const SourceMail& mail);
};

class SourceNode {
 public:
  /// `vector`: a vector run (--dim 2|3), whose component x is `scenario`; none for a scalar run.
  SourceNode(const Scenario& scenario, const node::NodeOptions& options,
             const std::optional<VectorScenario>& vector = std::nullopt);
  ~SourceNode();
  /// The whole run; returns the exit code.
  int Run();

 private:
  using Machine = protocol::SourceMachine;
  using Host = node::MachineHost<Machine, SourceEffects, SourceMail>;

  /// By block: whether it has pinned agents (the Zs and their states travel on its participant).
  std::vector<bool> BlocksWithPinnedAgents() const;
  void CreateWriters();
  void CreateReaders();
  // The main thread.
  protocol::SourceTick ReadTick() const;
  /// One look: the machine's tick, its effects applied, the clock run when due.
  node::NextLook Look();
  /// What a look reads of the machine once its outbox is set aside.
  struct AfterLook {
    bool started;    // stepping or past: the loop's watch, not the barrier's
    bool clock_due;  // real time and stepping: the clock runs on this thread
    bool pending;    // something left for the main thread: look again at once
  };
  /// Real time: Zs[k+1] at slot k, on this thread raised to the clock's priority.
  void RunClock();
  /// --beta adaptive, the clock thread after each slot: the summaries that came to the machine,
  /// and its verdicts and log lines sent and printed with the lock released (the buffers keep
  /// their capacity).
  void FollowSummaries(std::vector<protocol::SummaryMsg>& summaries, std::vector<protocol::ControlOut>& controls,
                       std::vector<protocol::LogLine>& log);
  /// Ends the run as `stop` says; returns the exit code.
  int Finish(const protocol::Stop& stop);
  /// The farewell sample, then the stream writers deleted: the pinned agents stop at once.
  void Leave();

  const node::Clock::time_point created_ = node::Clock::now();
  const node::NodeOptions options_;
  node::HubParticipants participants_;  // one per block of agents (protocol::ParticipantLayout)
  dds::Participant& participant_;       // the first: the monitor's, the record's, the news
  const protocol::SourceConfig config_;  // the machine's, constant
  dds::RunControl control_;             // on every participant
  std::vector<std::unique_ptr<SourceZsWriter>> writers_;  // one per block with pinned agents
  std::unique_ptr<SourceRecordWriter> record_writer_;
  std::vector<std::unique_ptr<node::CustodyPublisher>> custody_out_;  // one per block
  Host host_;
  bool started_ = false;  // the main thread's own: what its last look saw
  // Last: their callbacks use everything above (and the destructor deletes them first).
  std::vector<std::unique_ptr<dds::Reader<dsr_msgs::AgentStatePubSubType>>> pinned_readers_;
  std::unique_ptr<dds::Reader<dsr_msgs::MonitorBeatPubSubType>> beat_reader_;  // none with --no-monitor
};

}  // namespace dsr
