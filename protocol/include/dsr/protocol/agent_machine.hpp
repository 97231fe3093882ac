#pragma once
// One agent's side of the run protocol, free of DDS, threads and clocks: the start barrier, GO,
// lockstep stepping (or the real-time clock's updates), silence and "leaving" detection, the
// monitor's presence, pauses and custody (--on-fault wait), the resume handshake
// (dsr-agent --resume) and the end. The adapter (agent/agent_node) feeds it events with the
// time, and applies what it leaves in its outbox.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dsr/core/custody.hpp"
#include "dsr/core/delivery.hpp"
#include "dsr/core/dsr_law.hpp"
#include "dsr/core/inbox.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/protocol/beta_control.hpp"
#include "dsr/protocol/control.hpp"
#include "dsr/protocol/drop_ledger.hpp"
#include "dsr/protocol/effects.hpp"
#include "dsr/protocol/messages.hpp"
#include "dsr/protocol/record_batcher.hpp"
#include "dsr/protocol/timing.hpp"
#include "dsr/protocol/watches.hpp"

namespace dsr::protocol {

/// What an agent knows of its run before it starts.
struct AgentConfig : RunMode {
  int id = 0;
  int agents = 0;  ///< n
  std::int64_t steps = 0;
  double dt = 0.0;  ///< the real-time clock's period [s]
  AgentRow row;
  DsrGains gains;
  double z0 = 0.0;
  /// A vector run (--dim 2|3): the components after x, each its Z[0] (x's is z0); empty for a
  /// scalar run. The law is per component: the agent runs one DsrAgentLaw for each.
  std::vector<double> z0_more;
  std::vector<int> listeners;  ///< the agents that listen to this one
  std::int64_t window = 0;     ///< of the neighbour inbox (LockstepWindow)
  DeliveryModel delivery;      ///< how late the inputs are used (immediate: as they come)
  std::string run_id;          ///< the run's name, for messages
  bool resume = false;  ///< take the place of this agent, lost in a paused run
  /// --beta adaptive: a staleness summary per window up, and the source's schedule followed.
  std::optional<AdaptiveBetaSettings> adaptive_beta;

  /// The graph's part: id, row, listeners, window, steps, gains and Z[0]; the rest as default.
  /// `more`: a vector run's components after x (`scenario`), for their Z[0].
  static AgentConfig For(const Scenario& scenario, int id, const std::vector<Scenario>& more = {});
  bool pinned() const { return row.source_weight != 0.0; }
  /// D, the components of each state.
  int dim() const { return 1 + static_cast<int>(z0_more.size()); }
};

/// How far the agent's endpoints have matched (the start barrier). -1: no such endpoint.
struct AgentMatches {
  bool control = false;
  int state_readers = 0;  ///< readers our state writer(s) matched, over all topics
  int record_readers = -1;
  int beat_writers = -1;
  int report_readers = -1;
  /// Writers matched by each neighbour reader: per sender one reader per in-neighbour (row
  /// order), per receiver one (the inbox).
  std::vector<int> neighbour_writers;
  int source_writers = -1;
  int participants_known = 0;
};

/// What else a tick of the main thread brings.
struct Health {
  int monitor_writers = 0;  ///< heartbeat writers matched now
  std::optional<std::string> dds_failure;  ///< a DDS write or callback that threw
};

struct AgentTick {
  int stop_signal = 0;  ///< SIGINT or SIGTERM received (0: none)
  double wall_s = 0.0;  ///< the wall clock, for the log lines other hosts compare
  ControlView control;
  AgentMatches matches;  ///< read only before GO
  Health health;
};

struct AgentOutbox : CommonOutbox {
  std::vector<StateMsg> states;    ///< to publish, in order
  std::vector<RecordMsg> records;  ///< to the monitor, in order
  std::vector<CustodyMsg> custody;
  std::optional<ReportMsg> report;  ///< real time: the clock's account, after the last state
  StateMsg farewell_state;          ///< with stop->leave: the leaving samples to send first
  RecordMsg farewell_record;
  bool wake = false;  ///< the main thread should look now (a fault or a pause request came)

  /// Empties it, keeping the vectors' capacity: the hot path allocates nothing.
  void Clear();
};

class AgentMachine {
 public:
  enum class Phase {
    kMatching,         ///< waiting for every endpoint to match
    kAwaitingGo,       ///< READY sent
    kAwaitingCustody,  ///< --resume: waiting for the pause and every listener's custody
    kAwaitingResume,   ///< --resume: READY sent, waiting for the RESUME naming this process
    kStepping,
    kFinished,  ///< FINISHED sent, waiting for SHUTDOWN
    kStopped,
  };

  /// `created`: when the process started, for the start-up timings in its log.
  AgentMachine(AgentConfig config, Time created);

  // Samples (receive threads). `lane` is the sender's place in the row.
  void OnState(Time now, int topic_agent, size_t lane, const StateMsg& s);
  void OnInbox(Time now, const StateMsg& s);  ///< per receiver: the sender is the sample's agent
  void OnSource(Time now, const SourceMsg& s);
  void OnNeighbourWritersGone(int agent);  ///< per sender: no writer left on state/<agent>
  void OnSourceWritersGone();
  void OnCustody(const CustodyMsg& c);
  void OnMonitorBeat(Time now, bool leaving) { presence_.OnBeat(now, leaving); }
  void OnMonitorWritersGone() { presence_.OnWritersGone(); }

  /// The main thread, whenever woken and at least every LookAgainWithin().
  void OnTick(Time now, const AgentTick& tick);
  /// The longest the main thread may wait for a wake-up before its next OnTick, as of the last
  /// event: until the next republish is due once the agent steps (at most a liveliness),
  /// kStartLookEvery while it waits to start.
  Duration LookAgainWithin() const;

  // Real time: the clock thread's update of step k -> k+1 with the newest inputs held. After
  // every minute of the run's clock (UpdatesPerMinute updates) it says how many of that minute's
  // updates were late, for a long run's account minute by minute (bench/soak.sh).
  void OnClockTick(Time now, bool late);
  /// round(60 s / dt), at least 1.
  std::int64_t UpdatesPerMinute() const { return updates_per_minute_; }
  /// The clock watches its peers (silence, monitor, DDS failures) when this says so.
  bool WatchDue(Time now) const { return now - last_watch_ >= kClockWatchEvery; }
  void OnWatch(Time now, const Health& health);
  /// After the last update: the clock's account (for the monitor and the log).
  void OnClockDone();
  /// --beta adaptive: the source's newest verdict (its window) and the schedule it announced, as
  /// the control topic holds them; the clock thread's look at it before each update in real
  /// time, the main thread's tick in lockstep. An older or equal window changes nothing.
  void OnBetaVerdict(Time now, std::int64_t decided_through, const std::vector<std::uint64_t>& words);
  /// The newest window the source decided, as this agent knows it (-1: none).
  std::int64_t beta_decided_through() const { return beta_decided_through_; }
  /// Real time: the switches set on the law, each with the update it was set at; late ones
  /// (after their step: the announcement came after it) counted.
  struct AppliedBeta {
    std::int64_t from_step = 0;
    double beta = 0.0;
    std::int64_t at_update = 0;
  };
  const std::vector<AppliedBeta>& beta_applied() const { return beta_applied_; }
  std::int64_t beta_late() const { return beta_late_; }
  /// Real time: the late updates whose inputs the window summaries left out.
  std::int64_t late_uncounted() const { return late_uncounted_; }

  Phase phase() const { return phase_; }
  const AgentOutbox& outbox() const { return out_; }
  AgentOutbox& outbox() { return out_; }
  const DsrState& state() const { return law_.state(); }  ///< component x
  /// Component c's state (0: x, as state()).
  const DsrState& state(int component) const {
    return component == 0 ? law_.state() : laws_more_[static_cast<size_t>(component - 1)].state();
  }
  const std::string& name() const { return name_; }
  Time created() const { return created_; }
  const AgentConfig& config() const { return config_; }
  /// The process should stop its clock or loop: a stop is due, or a fault is pending.
  bool Stopping() const { return out_.stop.has_value() || !fault_.empty(); }

 private:
  // Start (agent_machine.cpp).
  void Match(Time now, const AgentTick& tick);
  bool StartProgressing(Time now, const AgentMatches& matches);
  void AwaitGo(Time now, const AgentTick& tick);
  void AwaitCustody(Time now, const AgentTick& tick);
  void AwaitResume(Time now, const AgentTick& tick);
  /// A stop signal, an ABORT or a refusal while waiting to start; true if the machine stopped.
  bool StartInterrupted(const AgentTick& tick, bool refusable);
  bool BarrierMatched(const AgentMatches& m) const;
  std::string BarrierMissing(const AgentMatches& m) const;
  void EnterReady(Time now, Phase next);
  void StartStepping(Time now);
  std::string AdoptCustody(Time now, std::uint32_t pause);
  void PublishResumed();
  void SendLostSummaries(std::int64_t decided_through);
  // Supervision (agent_supervision.cpp).
  void Supervise(Time now, const AgentTick& tick);
  void FollowPauses(Time now, const ControlView& control);
  void PublishCustody(const Pause& pause);
  void WatchPeers(Time now, const Health& health);
  void WatchMonitor(Time now, int writers);
  std::optional<std::string> Overdue(Time now) const;
  void FinishOrRepublish(Time now);
  /// When the next republish is due.
  Time RepublishDue();
  void Leave(const std::string& fault);
  void End(Stop stop);
  std::string StallMessage() const;
  // Samples and stepping (agent_stepping.cpp).
  void StoreRealTime(size_t lane, const StateMsg& s);
  void Advance(Time now);
  void AdvanceDelayed(Time now);
  void PublishState();
  void RecordState();
  void CountStaleness(std::int64_t k);
  // --beta adaptive (agent_stepping.cpp).
  /// Whether update k may run: every switch that could take effect by k has been decided.
  bool BetaKnownFor(std::int64_t k) const;
  /// The beta of the schedule at update k, set on the law; then update k's inputs counted.
  void SteerBeta(std::int64_t k);
  void CountWindow(std::int64_t k, std::int64_t used) {
    if (window_staleness_) window_staleness_->Count(k, used);
  }
  /// After update k: the window's summary up, when k + 1 ends it.
  void SummariseWindow(std::int64_t k);
  void SendSummary(std::int64_t window, const StalenessCounts& counts);
  void FollowBeta(Time now, const ControlView& control);
  /// One step of every component's law from the in-neighbours' states (row order, dim() values
  /// each, as the inbox gives them) and the source's dim() values.
  void StepComponents(const double* inputs, const double* zs);
  void Lost(const std::string& who, const std::string& how);
  void LostAgent(int agent, const std::string& how);
  void Heard(int sender, size_t lane, Time now);

  const AgentConfig config_;
  const std::string name_;
  const Time created_;
  const std::vector<int> in_ids_;  // the in-neighbours, row order
  Phase phase_ = Phase::kMatching;
  Time phase_since_;
  StallWatch start_watch_;  // whether the start still moves (StartProgressing)
  bool first_tick_ = true;
  AgentOutbox out_;

  DsrAgentLaw law_;                     // component x
  std::vector<DsrAgentLaw> laws_more_;  // a vector run's components y[, z]
  StepInbox neighbours_;
  StepInbox source_;
  std::vector<double> gathered_;
  std::vector<double> inputs_;  // a vector run: the inbox's in-neighbour values, dim() per lane
  std::vector<double> zs_;      // the source's dim() values of the step
  // A delivery model (--delay-steps, --delay-dist, --loss): what this agent has received of each
  // in-neighbour (row order) and of the source, fed from the inboxes in step order.
  // A vector run has dim() lines per sender (delayed_[lane * dim() + c]): each draws the same
  // deliveries (DeliveryModel::DelayOf does not depend on the value), so a sample's components
  // arrive or are lost together, as in dsr-sim.
  std::vector<DelayLine> delayed_;
  std::vector<DelayLine> delayed_source_;  // dim(), or none when the delivery is immediate
  std::vector<double> taken_;
  RecordBatcher record_;
  std::vector<RecordBatcher> records_more_;  // a vector run's components y[, z]
  StateMsg state_sample_;
  DropLedger drops_;
  SilenceWatch silence_;  // in-neighbours (row order), then the source
  MonitorPresence presence_;
  std::string fault_;  // the first lost peer: the run stops with it
  Time last_progress_;
  Time last_republish_;
  Duration republish_wait_;  // before the next republish: doubles with each since the last progress
  Time wait_since_progress_;  // last_progress_ when republish_wait_ was last reset
  Time last_event_;  // the time of the newest event or tick: LookAgainWithin's now
  Time last_watch_;
  // Real time: the newest input from each in-neighbour (row order) and from the source, every
  // component of it (latest_z_[lane * dim() + c], latest_zs_[c]).
  std::vector<std::int64_t> latest_step_;
  std::vector<double> latest_z_;
  std::vector<double> latest_zs_;
  std::int64_t latest_zs_step_ = -1;
  ReportMsg report_;
  std::int64_t updates_per_minute_ = 1;
  std::int64_t late_before_minute_ = 0;  // report_.late when the minute began
  // --on-fault wait.
  std::vector<StateCustody> custody_;  // what this agent holds of each in-neighbour
  std::set<int> lost_agents_;          // in-neighbours lost, waited for
  std::set<int> heard_again_;          // lost ones heard again: to report, once per loss
  std::vector<std::pair<int, std::string>> pause_requests_;
  PauseFollower pauses_;
  // --beta adaptive.
  std::optional<WindowStaleness> window_staleness_;
  BetaSchedule beta_schedule_;        // what the source announced, the start row first
  std::int64_t beta_decided_through_ = -1;  // the newest window the source decided
  size_t beta_next_ = 0;              // the schedule's first row not yet set on the law
  std::vector<AppliedBeta> beta_applied_;  // the switches set on the law, the start row excluded
  std::int64_t beta_late_ = 0;        // of those, set after their step
  std::int64_t late_uncounted_ = 0;   // real time: late updates left out of the summaries
  // --resume.
  std::vector<int> holders_;  // who holds this agent's state (0: the source)
  std::map<int, CustodyMsg> custody_received_;  // by holder, the latest pause's
  std::optional<Pause> resume_pause_;
  std::optional<ResumePoint> resume_point_;
};

}  // namespace dsr::protocol
