#pragma once
// One agent of the network as its own process: the DDS shell around protocol::AgentMachine. It
// owns the endpoints (its state to its listeners, its in-neighbours' states, the source value,
// the record for the monitor), turns their callbacks into the machine's events under one lock,
// and applies what the machine asks: publish, record, send, stop.
#include <memory>
#include <optional>
#include <vector>

#include <optional>

#include "dsr/core/scenario.hpp"
#include "dsr/core/vector_scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/custody_publisher.hpp"
#include "dsr/node/machine_host.hpp"
#include "dsr/node/writer_thread.hpp"
#include "dsr/protocol/agent_machine.hpp"
#include "dsr/node/node_options.hpp"

namespace dsr {

using AgentStateWriter = dds::Writer<dsr_msgs::AgentStatePubSubType>;
using AgentRecordWriter = dds::Writer<dsr_msgs::RecordPubSubType>;

/// A sample a receive thread hands to the machine (node::MachineHost::Post).
struct AgentMail {
  int from;     // 0: the source
  size_t lane;  // the sender's place in the row; kInbox: an inbox sample
  dsr_msgs::AgentState state;
  dsr_msgs::SourceValue source;

  static constexpr size_t kInbox = static_cast<size_t>(-1);
};

/// What the agent's effects mean (node::MachineHost's Effects): under the host's lock, the states
/// and records in the order of the stepping, and the log; the control messages, custody, report
/// and stop set aside for the main thread, which sends them with the lock released (those writes
/// wait for DDS threads).
struct AgentEffects {
  AgentStateWriter* state = nullptr;  // none once it left the run
  AgentRecordWriter* record = nullptr;
  node::WriterThread<dsr_msgs::Record>* record_thread = nullptr;  // real time: the clock's batches
  dsr_msgs::AgentState state_out;
  dsr_msgs::Record record_out;
  protocol::AgentOutbox aside;

  void Apply(protocol::AgentOutbox& out);
  void SetAside(protocol::AgentOutbox& out, protocol::AgentOutbox& taken);
  void Feed(protocol::AgentMachine& machine, node::Clock::time_point now, const AgentMail& mail);
};

class AgentNode {
 public:
  /// `created` is when the process started, for the start-up timings in its log. `resume`:
  /// take the place of this agent, lost in a run paused for it (--on-fault wait).
  /// `vector`: a vector run (--dim 2|3), whose component x is `scenario`; none for a scalar run.
  AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
            node::Clock::time_point created, bool resume = false,
            const std::optional<VectorScenario>& vector = std::nullopt);
  ~AgentNode();
  /// The whole run: barrier, lockstep or the real-time clock, to the end. The exit status.
  int Run();

 private:
  using Machine = protocol::AgentMachine;
  using Host = node::MachineHost<Machine, AgentEffects, AgentMail>;
  using StateReader = dds::Reader<dsr_msgs::AgentStatePubSubType>;

  void CreateStreams(const Scenario& scenario);
  void CreateNeighbourReaders();
  void CreateWatchReaders();
  // The main thread.
  protocol::AgentTick ReadTick();
  protocol::AgentMatches ReadMatches() const;
  void FeedBeats(Machine& machine, node::Clock::time_point now);  // the monitor's beats since the last look
  protocol::Health ReadHealth() const;
  /// One look of the main thread: the machine's tick, then what it set aside, sent.
  node::NextLook Look();
  void RunClock();  // real-time mode: one update every dt on this agent's clock
  /// --beta adaptive on the clock thread: the newest verdict read from the control topic (fresh:
  /// not yet given to the machine), and the summaries the update left to send.
  struct ClockBeta {
    std::int64_t seen = -1;
    std::vector<std::uint64_t> words;
    bool fresh = false;
    std::vector<protocol::ControlOut> summaries;
  };
  /// The update due at `due_ns` (wall clock), under the host's lock, a fresh verdict given to
  /// the machine first; the new state into `sample`, a window's summary into `beta`. False if
  /// the machine is stopping.
  bool ClockStep(std::int64_t due_ns, std::int64_t dt_ns, dsr_msgs::AgentState& sample, ClockBeta& beta);
  void SendAside(const protocol::AgentOutbox& aside);
  int Finish(const protocol::AgentOutbox& aside);  // the exit status
  void Leave(const protocol::AgentOutbox& aside);

  const node::NodeOptions options_;
  const std::vector<int> in_ids_;  // the in-neighbours, row order
  const node::Clock::time_point created_;

  dds::Participant participant_;
  const protocol::AgentConfig config_;  // the machine's, constant
  const std::string name_;              // for its log lines
  dds::RunControl control_;
  std::unique_ptr<AgentStateWriter> state_writer_;
  std::unique_ptr<AgentRecordWriter> record_writer_;
  std::unique_ptr<dds::Writer<dsr_msgs::AgentReportPubSubType>> report_writer_;
  node::CustodyPublisher custody_out_{participant_};
  Host host_;
  bool clock_ran_ = false;  // main thread only
  // The monitor's heartbeat, noted by its reader without the host's lock (see FeedBeats).
  node::Noted<node::Clock::time_point> last_beat_;
  node::Noted<bool> beat_leaving_;
  // Last: their callbacks use everything above (and the destructor deletes them first).
  // Per sender: one reader per in-neighbour (row order); per receiver: one, on inbox in agent-<id>.
  std::vector<std::unique_ptr<StateReader>> neighbour_readers_;
  std::unique_ptr<dds::Reader<dsr_msgs::SourceValuePubSubType>> source_reader_;
  std::unique_ptr<dds::Reader<dsr_msgs::MonitorBeatPubSubType>> beat_reader_;  // none with --no-monitor
  std::unique_ptr<dds::Reader<dsr_msgs::CustodyPubSubType>> custody_reader_;   // --resume
};

}  // namespace dsr
