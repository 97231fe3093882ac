#pragma once
// The source's side of the run protocol, free of DDS, threads and clocks: the start barrier and
// GO, Zs[k] published a few steps ahead of the slowest pinned agent (or on the real-time
// clock), republishing, the pinned agents' silence and leaving, the monitor's presence, the
// pauses of --on-fault wait and the end (SHUTDOWN, or ABORT). The adapter (source/source_node)
// feeds it events with the time and applies what it leaves in its outbox.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/custody.hpp"
#include "dsr/core/profile.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/protocol/beta_control.hpp"
#include "dsr/protocol/control.hpp"
#include "dsr/protocol/effects.hpp"
#include "dsr/protocol/messages.hpp"
#include "dsr/protocol/record_batcher.hpp"
#include "dsr/protocol/timing.hpp"
#include "dsr/protocol/watches.hpp"

namespace dsr::protocol {

/// How far Zs may run ahead of the slowest pinned agent: enough that a pinned agent never waits
/// for the source, small enough that a pinned agent's inbox stays tiny.
constexpr std::int64_t kLookahead = 8;

/// What the source knows of its run before it starts.
struct SourceConfig : RunMode {
  std::vector<int> agents;  ///< every agent's id, ascending: the peers of the start barrier
  std::vector<int> pinned;  ///< the agents with B_i != 0, ascending
  std::int64_t steps = 0;
  double dt = 0.0;
  SourceProfile profile;
  /// A vector run (--dim 2|3): the profiles of the components after x (`profile`); empty for a
  /// scalar run. Each sample carries Zs[k] of every component.
  std::vector<SourceProfile> profile_more;
  /// In lockstep a pinned agent's Z[k] needs Zs[k-1-input_delay] (DeliveryModel::MinDelay).
  std::int64_t input_delay = 0;
  std::int64_t input_max_delay = 0;  ///< the model's largest delay (the adaptive rule prepares to it)
  /// --beta adaptive: the rule the source runs on the agents' summaries (its start row: beta 0).
  std::optional<AdaptiveBetaRule> adaptive_rule;

  /// The graph's part: agents, pinned agents, steps, dt, the profile and the input delay; the
  /// rest as default.
  /// `more`: a vector run's components after x (`scenario`), for their profiles.
  static SourceConfig For(const Scenario& scenario, const std::vector<Scenario>& more = {});
  /// The agents and the monitor (if expected): the processes that send READY and FINISHED.
  int Peers() const { return static_cast<int>(agents.size()) + (expect_monitor ? 1 : 0); }
};

/// How far the source's endpoints have matched (the start barrier). -1: no such endpoint.
struct SourceMatches {
  int zs_readers = 0;       ///< readers the Zs writer matched
  int control_readers = 0;  ///< readers the control writer matched: GO reaches only these
  int record_readers = -1;
  int beat_writers = -1;    ///< monitor heartbeat writers
  /// Writers matched by each pinned-state reader: per sender one reader per pinned agent
  /// (state/I), per receiver one (inbox/source) for all of them.
  std::vector<int> pinned_writers;
};

/// What the main thread reads from DDS for a tick.
struct SourceTick {
  int stop_signal = 0;       ///< SIGINT or SIGTERM received (0: none)
  double wall_s = 0.0;       ///< the wall clock, for the log lines other hosts compare
  std::int64_t wall_ns = 0;  ///< the same, for GO's start time
  SourceMatches matches;
  std::map<std::string, PeerStatus> peers;  ///< the control topic's book, by PeerName
  std::optional<std::string> abort;          ///< an ABORT (or a mismatch) came up
  // --on-fault wait, since the last tick.
  std::vector<Pause> pause_requests;
  std::vector<Replacement> replacements;
  std::vector<Pause> heard_again;  ///< text: who heard the agent
  std::optional<std::string> dds_failure;  ///< a DDS write or callback that threw
  /// --beta adaptive: the agents' summaries that came up since the last tick.
  std::vector<SummaryMsg> summaries;
};

struct SourceOutbox : CommonOutbox {
  std::vector<SourceMsg> sources;  ///< Zs to publish, in order
  std::vector<RecordMsg> records;  ///< column 0 of the monitor's record, in order
  std::vector<CustodyMsg> custody;  ///< to publish outside the lock (creating the writer waits)
  SourceMsg farewell;               ///< with stop->leave: the leaving sample to send first
  bool wake = false;  ///< the main thread should look now (a pinned agent lost, the monitor left)

  /// Forgets the samples once written; keeps their capacity (the hot path allocates nothing).
  void ClearSamples() {
    sources.clear();
    records.clear();
  }
};

/// How the adapter applies the outbox: `sources` and `records` right after each event, under
/// its lock (the hot path: a pinned agent's state in, Zs out, no wake-up); the rest on the main
/// thread after each tick: the controls (GO before the Zs it starts), the log lines, the custody
/// outside the lock, and the stop: "source: " + line to stderr; with leave, the farewell sample
/// and the stream writers deleted; with abort, ABORT(published(), line); then the control topic
/// flushed for flush_ms. A callback whose event leaves `wake` set notifies the main thread.
class SourceMachine {
 public:
  enum class Phase {
    kMatching,       ///< waiting for its own endpoints to match
    kAwaitingReady,  ///< waiting for every peer's READY
    kAbortingStart,  ///< an ABORT before GO: a moment for the peers to match the control writer
    kStepping,       ///< GO sent: Zs goes out with the pinned agents (or the clock)
    kFinishing,      ///< the last Zs is out: waiting for every FINISHED
    kStopped,
  };

  /// `created`: when the process started, for the start-up timings in its log.
  SourceMachine(SourceConfig config, Time created);

  // Samples (receive threads, under the adapter's lock).
  /// A state on topic `topic_agent`'s reader (per receiver: the sample's own agent).
  void OnPinnedState(Time now, int topic_agent, const StateMsg& s);
  /// Per sender: no writer left on state/<agent>.
  void OnPinnedWritersGone(Time now, int agent);
  void OnMonitorBeat(Time now, std::uint64_t run, bool leaving);
  /// Every heartbeat writer went away.
  void OnMonitorWritersGone() {
    presence_.OnWritersGone();
    out_.wake = true;
  }

  /// The main thread, every few milliseconds and whenever woken.
  void OnTick(Time now, const SourceTick& tick);

  // Real time: the clock publishes Zs[k+1] at slot k, from GO's start time on.
  /// When the clock's next slot is due (ns since the epoch), or nothing once the last Zs is out.
  std::optional<std::int64_t> NextSlotNs() const;
  bool ClockDue() const { return config_.realtime && phase_ == Phase::kStepping; }
  void OnClockTick(Time now);
  /// Real time, --beta adaptive: the clock thread's look at the summaries after each slot (the
  /// main thread does not tick while the clock runs): each window is decided once every agent's
  /// summary of it is in, or, at the latest, BetaDeadlineSteps() after its end with what came (a
  /// silent agent: the beta kept, counted); a switch takes effect no earlier than
  /// BetaMarginSteps() after the step the source is at, for the announcement to reach every
  /// agent first.
  void OnClockSummaries(Time now, const std::vector<SummaryMsg>& summaries);
  /// Real time: the steps from a window's end to its deadline: the lead, and at least
  /// kBetaSummaryDeadline of the clock.
  std::int64_t BetaDeadlineSteps() const;
  /// Real time: the steps from a verdict to the earliest step its switch may take effect at, from
  /// the summaries' lateness measured so far (kBetaMarginFactor), `window_lateness` that of the
  /// window being decided (-1: none of its summaries came).
  std::int64_t BetaMarginSteps(std::int64_t window_lateness) const;

  Phase phase() const { return phase_; }
  /// --beta adaptive: the rule as it stands (its schedule, dropped and missing counts).
  const std::optional<AdaptiveBetaRule>& adaptive_rule() const { return rule_; }
  const SourceOutbox& outbox() const { return out_; }
  SourceOutbox& outbox() { return out_; }
  const SourceConfig& config() const { return config_; }
  /// The highest k whose Zs[k] went out (-1 before GO): the step of an ABORT.
  std::int64_t published() const { return published_; }
  /// Something for the main thread to act on now: a fault, or effects left by a callback.
  bool Pending() const;
  /// Peers (agents, the monitor) without READY (or FINISHED) in `peers`, in order.
  std::vector<std::string> PeersWithout(const std::map<std::string, PeerStatus>& peers,
                                        bool PeerStatus::*flag) const;

 private:
  struct Paused {
    std::uint32_t number = 0;
    Time since;
    std::string text;
  };

  // --beta adaptive (source_machine.cpp): each window decided once every agent's summary is in.
  void TakeSummaries(const std::vector<SummaryMsg>& summaries);
  /// --beta adaptive: decides the windows whose summaries are in (or, in real time, overdue).
  void DecideWindows();
  void RememberLateness(std::int64_t lateness);
  // Start (source_machine.cpp).
  void Match(Time now, const SourceTick& tick);
  void AwaitReady(Time now, const SourceTick& tick);
  // The start has moved (a match, a READY, a first word from a peer) within timing.start_stall.
  bool StartProgressing(Time now, const SourceTick& tick);
  std::string NotReady(const SourceTick& tick, bool unheard_too) const;
  void AbortStart(Time now, const SourceTick& tick);
  bool BarrierMatched(const SourceMatches& m) const;
  void Enter(Phase phase, Time now);
  bool Started() const { return phase_ == Phase::kStepping || phase_ == Phase::kFinishing; }
  void End(Stop stop);
  void Go(Time now, const SourceTick& tick);
  // Zs (source_machine.cpp).
  void PublishAhead(Time now);
  void Publish(std::int64_t k);
  void PublishRecorded(std::int64_t k);
  void Republish(Time now);
  // Supervision (source_supervision.cpp).
  void Supervise(Time now, const SourceTick& tick);
  void WatchMonitor(Time now, const SourceTick& tick);
  bool EndWithoutMonitor(Time now);
  void WatchPinned(Time now);
  std::optional<std::string> Overdue(Time now, const std::vector<std::string>& unfinished) const;
  void PinnedLost(Time now, int agent, const std::string& how);
  void Leave();  // the fault: leaving samples, ABORT, status 4
  void Shutdown();
  /// Stop::line is `message`; the adapter prints it after "source: " and sends it as ABORT, then
  /// waits up to `flush` for every matched reader to acknowledge it.
  void Abort(const std::string& message, ExitStatus status, bool leave = false, Duration flush = kAbortFlush);
  // --on-fault wait (source_supervision.cpp).
  void FollowFaults(Time now, const SourceTick& tick);
  void PublishCustody();
  void Pause(Time now, std::uint32_t agent, const std::string& text);
  void EndPause(std::map<std::uint32_t, Paused>::iterator pause, std::uint64_t instance, Time now);
  bool IsPaused(int agent) const { return paused_.count(static_cast<std::uint32_t>(agent)) != 0; }
  int PinnedIndex(std::int64_t agent) const;

  const SourceConfig config_;
  const Time created_;
  std::vector<std::string> peer_names_;  // "agent 1" ... "agent n", then "monitor" if expected
  std::vector<int> pinned_index_;  // by agent id: its place in config_.pinned, or -1
  Phase phase_ = Phase::kMatching;
  Time phase_since_;
  bool first_tick_ = true;
  std::string start_abort_;  // kAbortingStart: the reason
  StallWatch start_watch_;  // whether the start still moves (StartProgressing)
  SourceOutbox out_;

  std::int64_t published_ = -1;  // highest k whose Zs[k] went out
  std::int64_t slot_ns_ = 0;     // real time: slot 0 (GO's start time)
  std::int64_t dt_ns_;
  SourceMsg sample_;             // the last Zs written: the farewell's template
  RecordBatcher record_;
  std::vector<RecordBatcher> records_more_;  // a vector run's components y[, z]
  std::vector<std::int64_t> progress_;  // latest step seen from each pinned agent
  std::vector<Time> last_heard_;        // from each pinned agent, from GO on
  Time last_progress_;
  Time last_republish_;
  std::string fault_;  // a pinned agent lost: the run stops with it
  MonitorPresence presence_;
  bool monitor_present_ = true;  // its heartbeat is on (or GO has not been sent)
  bool monitor_lost_ = false;    // a monitor went: its control reader may linger, never acknowledging
  std::optional<Time> only_monitor_since_;  // every agent FINISHED, not the monitor
  // --on-fault wait.
  std::vector<StateCustody> custody_;      // what the source holds of each pinned agent
  std::map<std::uint32_t, Paused> paused_;  // lost agents the run waits for
  std::uint32_t pauses_ = 0;               // pauses so far
  std::vector<std::uint32_t> heard_again_;  // paused pinned agents the source heard again
  std::vector<std::uint32_t> custody_due_;  // paused pinned agents whose custody to publish
  bool agent_replaced_ = false;  // the lost process's control reader may linger, never acknowledging
  std::optional<AdaptiveBetaRule> rule_;
  // Summaries by window, one place per agent, until the window is decided.
  struct WindowInbox {
    std::vector<std::optional<StalenessSummary>> places;
    std::int64_t last_arrival = -1;  // the source's step when the latest of them came
  };
  std::map<long long, WindowInbox> summaries_;
  std::deque<std::int64_t> recent_lateness_;  // real time: of the windows decided last, newest last
  long long next_window_ = 0;
  long long beta_warnings_ = 0;  // real time: windows kept for a missing or bad summary, said
};

}  // namespace dsr::protocol
