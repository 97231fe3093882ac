#pragma once
// One agent of the network as its own process: it publishes its state, listens to exactly its
// in-neighbours (and the source when B_i != 0), and steps the core DSR law in lockstep.
#include <array>
#include <functional>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dsr/core/custody.hpp"
#include "dsr/core/dsr_law.hpp"
#include "dsr/core/inbox.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/common.hpp"
#include "dsr/node/monitor_watch.hpp"
#include "dsr/node/writer_thread.hpp"

namespace dsr {

class AgentNode {
 public:
  /// `created` is when the process started, for the start-up timings in its log. `resume`:
  /// take the place of this agent, lost in a run paused for it (--on-fault wait).
  AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
            node::Clock::time_point created, bool resume = false);
  ~AgentNode();
  /// Barrier, lockstep to the last step, then waits for the coordinator's shutdown.
  /// Returns the process exit status.
  int Run();

 private:
  int Barrier();                 // 0 once GO came, else the exit status
  int ReportBarrierMissed();
  /// READY, then waits for `started` (GO, or RESUME for --resume), a refusal, an abort or a stop
  /// signal; 0 once started, else the exit status (`not_started`: the line when none came).
  int ReadyAndAwait(const std::function<bool()>& started, const std::string& not_started);
  void StartSteppingLocked();  // from now on the receive threads step the law
  /// dsr-agent --resume, after the endpoints matched: the state the listeners hold, READY, and
  /// the RESUME that names this process. 0, or the exit status.
  int ResumeBarrier();
  bool CustodyCompleteLocked(std::uint32_t pause) const;
  /// The newest state the listeners agree on, adopted; "" or why not.
  std::string AdoptCustodyLocked(std::uint32_t pause);
  void PublishResumedLocked();  // the adopted state, and the record the monitor lost with it
  void OnCustody(const dsr_msgs::Custody& c);
  /// --on-fault wait: follows the pauses the source announces (messages, custody, timers).
  void FollowPauses();
  void PublishCustody(const dds::RunControl::Pause& pause);
  /// A lost in-neighbour: stops the run, or (--on-fault wait) asks the source to pause it.
  void LostAgentLocked(int agent, const std::string& how);
  int RunClock();                // real-time mode: one update every dt on this agent's clock
  int Supervise();               // until SHUTDOWN: finish, republish, detect stalls
  // On the receive threads: hand the sample over, then deliver the mail if the node is free.
  // `lane` is the sender's place in the row (what this agent holds of it, --on-fault wait).
  void OnNeighbourState(int topic_agent, size_t lane, const dsr_msgs::AgentState& s);
  void OnInbox(const dsr_msgs::AgentState& s);  // per receiver: the sender is the sample's agent
  void CreateNeighbourReaders(const AgentRow& row);
  void OnSource(const dsr_msgs::SourceValue& s);
  void DeliverMail();
  void NeighbourStateLocked(int topic_agent, size_t lane, const dsr_msgs::AgentState& s);
  void SourceLocked(const dsr_msgs::SourceValue& s);
  /// Counts what the inbox refused; true if the sample was good (stored, or a harmless repeat).
  /// Counts a refused offer from `sender_id` (0: the source); true if the sample was good.
  bool NoteOffer(StepInbox::Offer offer, int sender_id, std::int64_t step);
  void NoteDropLocked(int reason, const std::string& sender, std::int64_t step);
  std::string DropSummaryLocked() const;  // "" if nothing was dropped
  void AdvanceLocked();
  void PublishStateLocked();
  void RecordStateLocked();  // state_sample_ from the law, and the record batch
  void CountStalenessLocked(std::int64_t k);
  void FlushRecordLocked();
  bool BarrierMatched() const;
  std::string StallMessageLocked() const;
  int Fail(const std::string& message, int status = 3);
  void OnLeft(const std::string& who);  // a peer's writer went away before the end
  /// Records the first lost peer (not after this agent finished): the run stops with it.
  void LostLocked(const std::string& who, const std::string& how);
  bool HasFault();
  /// A DDS write or callback that threw (dds::Participant::failure) is this node's fault: it
  /// can no longer reach some peer, and the run cannot go on with it.
  void NoteDdsFailureLocked();
  void NoteHeardLocked(int sender);  // 0: the source
  /// The first in-neighbour (row order; in.size() is the source) silent too long and not already
  /// lost in a pause, if any.
  std::optional<size_t> SilentPeerLocked(node::Clock::time_point now) const;
  // A silent peer, the monitor gone, a DDS failure: each becomes fault_ (or a pause request).
  void WatchPeersLocked(node::Clock::time_point now);
  void WatchMonitorLocked();  // says when the monitor goes or comes; a fault if required

  const std::string name_;
  const int id_;
  const node::Clock::time_point created_;
  const std::int64_t steps_;
  const double dt_;
  const node::NodeOptions options_;
  const bool pinned_;
  const int listeners_;
  const bool resuming_;
  const std::int64_t window_;   // of the neighbour inbox
  const std::vector<int> in_ids_;  // the in-neighbours, row order: read by receive threads unlocked
  size_t record_batch_;            // values in the record batch being filled (guarded by mutex_)
  std::vector<int> holders_;    // --resume: who holds this agent's state (0: the source)

  dds::Participant participant_;
  dds::RunControl control_;
  std::unique_ptr<dds::FanOutWriter<dsr_msgs::AgentStatePubSubType>> state_writer_;
  std::unique_ptr<dds::Writer<dsr_msgs::RecordPubSubType>> record_writer_;
  // Per sender: one reader per in-neighbour (row order); per receiver: one, on inbox/<id>.
  std::vector<std::unique_ptr<dds::Reader<dsr_msgs::AgentStatePubSubType>>> neighbour_readers_;
  std::unique_ptr<dds::Reader<dsr_msgs::SourceValuePubSubType>> source_reader_;
  std::unique_ptr<dds::Writer<dsr_msgs::AgentReportPubSubType>> report_writer_;
  std::unique_ptr<node::MonitorWatch> monitor_;  // none with --no-monitor
  node::CustodyPublisher custody_out_{participant_};
  std::unique_ptr<dds::Reader<dsr_msgs::CustodyPubSubType>> custody_reader_;  // --resume

  // Samples handed over by receive threads that found the node lock taken (see DeliverMail).
  struct Mail {
    int from;     // 0: the source
    size_t lane;  // the sender's place in the row
    dsr_msgs::AgentState state;
    dsr_msgs::SourceValue source;
  };
  std::mutex mail_mutex_;
  std::vector<Mail> mail_;
  std::atomic<bool> delivering_{false};  // a receive thread holds mutex_ and will read the mail

  node::PiMutex mutex_{options_.realtime};  // everything below: the receive threads step the law
  bool started_ = false;
  DsrAgentLaw law_;
  StepInbox neighbours_;
  StepInbox source_;
  std::vector<double> gathered_;
  // Real-time mode: the latest input from each in-neighbour (row order) and from the source.
  std::vector<std::int64_t> latest_step_;
  double latest_zs_ = 0.0;
  std::int64_t latest_zs_step_ = -1;
  dsr_msgs::AgentReport report_;
  dsr_msgs::AgentState state_sample_;
  dsr_msgs::Record record_;
  // Real-time mode: the clock hands full record batches to this thread (see RunClock).
  node::WriterThread<dsr_msgs::Record>* record_out_ = nullptr;
  std::vector<Mail> mail_taken_;  // the mail being delivered
  std::string problem_;  // first bad-input report, kept for the log
  std::string fault_;    // first lost peer: the run stops with it
  std::array<long long, 6> dropped_{};  // by reason (see agent_node.cpp)
  long long ignored_ = 0;               // repeats and past steps: normal traffic
  node::Clock::time_point last_progress_;
  std::vector<node::Clock::time_point> last_heard_;  // in-neighbours (row order), then the source
  // --on-fault wait.
  std::vector<StateCustody> custody_;    // what this agent holds of each in-neighbour (row order)
  std::set<int> lost_agents_;            // in-neighbours lost, waited for
  std::set<int> heard_again_;            // lost ones heard again: to report, once per loss
  std::vector<std::pair<int, std::string>> pause_requests_;  // to send to the source
  node::PauseFollower pauses_;
  std::map<int, dsr_msgs::Custody> custody_received_;  // --resume: by holder, the latest pause's
  std::optional<ResumePoint> resume_point_;
};

}  // namespace dsr
