#pragma once
// One agent of the network as its own process: the DDS shell around protocol::AgentMachine. It
// owns the endpoints (its state to its listeners, its in-neighbours' states, the source value,
// the record for the monitor), turns their callbacks into the machine's events under one lock,
// and applies what the machine asks: publish, record, send, stop.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "dsr/core/scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/common.hpp"
#include "dsr/node/writer_thread.hpp"
#include "dsr/protocol/agent_machine.hpp"

namespace dsr {

class AgentNode {
 public:
  /// `created` is when the process started, for the start-up timings in its log. `resume`:
  /// take the place of this agent, lost in a run paused for it (--on-fault wait).
  AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
            node::Clock::time_point created, bool resume = false);
  ~AgentNode();
  /// The whole run: barrier, lockstep or the real-time clock, to the end. The exit status.
  int Run();

 private:
  using StateWriter = dds::FanOutWriter<dsr_msgs::AgentStatePubSubType>;
  using RecordWriter = dds::Writer<dsr_msgs::RecordPubSubType>;
  using StateReader = dds::Reader<dsr_msgs::AgentStatePubSubType>;

  void CreateStreams(const Scenario& scenario);
  void CreateNeighbourReaders();
  void CreateWatchReaders();
  // Receive threads: the sample goes into the mail; whoever holds the lock delivers it.
  void Post(int from, size_t lane, const dsr_msgs::AgentState& state, const dsr_msgs::SourceValue& source);
  void DeliverMail();
  /// Runs `event` on the machine under the node lock and applies what it left (see Apply).
  template <typename Event>
  void Locked(Event event) {
    std::lock_guard<node::PiMutex> lock(mutex_);
    event(machine_);
    Apply(machine_.outbox());
  }
  // The main thread.
  protocol::AgentTick ReadTick();
  protocol::AgentMatches ReadMatches() const;
  void FeedBeats(node::Clock::time_point now);  // the monitor's beats since the last look, to the machine
  protocol::Health ReadHealth() const;
  /// One look of the main thread: the machine's tick, then what it set aside, sent. Fills
  /// `aside` with it (its stop, if any).
  protocol::AgentMachine::Phase Tick(protocol::AgentOutbox& aside, protocol::Duration& look);
  void RunClock();  // real-time mode: one update every dt on this agent's clock
  /// The update due at `due_ns` (wall clock), under the node lock; the new state into `sample`.
  /// False if the machine is stopping.
  bool ClockStep(std::int64_t due_ns, std::int64_t dt_ns, dsr_msgs::AgentState& sample);
  // Effects. Apply: under the lock, what must keep its order with the stepping (states, records)
  // and the log; what may wait (control messages, custody, the stop) is set aside for the main
  // thread, which sends it with the lock released (those writes wait for DDS threads).
  void Apply(protocol::AgentOutbox& out);
  void SendAside(const protocol::AgentOutbox& aside);
  int Finish(const protocol::AgentOutbox& aside);  // the exit status
  void Leave(const protocol::AgentOutbox& aside);

  const node::NodeOptions options_;
  const std::vector<int> in_ids_;  // the in-neighbours, row order

  dds::Participant participant_;
  dds::RunControl control_;
  std::unique_ptr<StateWriter> state_writer_;
  std::unique_ptr<RecordWriter> record_writer_;
  // Per sender: one reader per in-neighbour (row order); per receiver: one, on inbox/<id>.
  std::vector<std::unique_ptr<StateReader>> neighbour_readers_;
  std::unique_ptr<dds::Reader<dsr_msgs::SourceValuePubSubType>> source_reader_;
  std::unique_ptr<dds::Writer<dsr_msgs::AgentReportPubSubType>> report_writer_;
  std::unique_ptr<dds::Reader<dsr_msgs::MonitorBeatPubSubType>> beat_reader_;  // none with --no-monitor
  node::CustodyPublisher custody_out_{participant_};
  std::unique_ptr<dds::Reader<dsr_msgs::CustodyPubSubType>> custody_reader_;  // --resume

  // Samples handed over by receive threads that found the node lock taken (see DeliverMail).
  struct Mail {
    int from;     // 0: the source
    size_t lane;  // the sender's place in the row; in_ids_.size(): an inbox sample
    dsr_msgs::AgentState state;
    dsr_msgs::SourceValue source;
  };
  std::mutex mail_mutex_;
  std::vector<Mail> mail_;
  std::atomic<bool> delivering_{false};  // a receive thread holds mutex_ and will read the mail
  // The monitor's heartbeat, noted by its reader without the node lock (see FeedBeats).
  std::atomic<node::Clock::rep> last_beat_ns_{0};  // steady clock; 0: no beat since the last look
  std::atomic<bool> beat_leaving_{false};

  node::PiMutex mutex_{options_.realtime};  // the machine and everything below
  protocol::AgentMachine machine_;
  std::vector<Mail> mail_taken_;  // the mail being delivered
  dsr_msgs::AgentState state_out_;
  dsr_msgs::Record record_out_;
  protocol::AgentOutbox set_aside_;  // for the main thread
  // Real-time mode: the clock hands full record batches to this thread (see RunClock).
  node::WriterThread<dsr_msgs::Record>* record_thread_ = nullptr;
};

}  // namespace dsr
