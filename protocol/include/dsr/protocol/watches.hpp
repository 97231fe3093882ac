#pragma once
// The liveness watches the agents and the source share: their peers' streams, and the monitor's
// heartbeat. Time comes with every call.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dsr/protocol/timing.hpp"

namespace dsr::protocol {

/// When each of a fixed set of peers was last heard. Silent past a limit is lost.
class SilenceWatch {
 public:
  explicit SilenceWatch(size_t peers) : last_heard_(peers) {}
  /// From now on every peer counts as heard now (at GO, after a pause).
  void Restart(Time now);
  bool started() const { return started_; }
  void Heard(size_t peer, Time now) {
    if (started_) last_heard_[peer] = now;
  }
  /// The first peer silent for longer than `limit` for which `watched(peer)` holds.
  template <typename Predicate>
  std::optional<size_t> FirstSilent(Time now, Duration limit, Predicate watched) const {
    if (!started_) return std::nullopt;
    for (size_t peer = 0; peer < last_heard_.size(); ++peer)
      if (now - last_heard_[peer] > limit && watched(peer)) return peer;
    return std::nullopt;
  }

 private:
  bool started_ = false;
  std::vector<Time> last_heard_;
};

/// Whether the monitor is there, judged as the processes judge each other: by its stream (the
/// `monitor` heartbeat, four per liveliness from GO). Used by the agents and the source, so the run can
/// go on without a monitor that went away, or stop with it under --require-monitor.
class MonitorPresence {
 public:
  explicit MonitorPresence(Duration liveliness) : liveliness_(liveliness) {}
  /// At GO: the monitor counts as present from now on.
  void Start(Time now);
  void OnBeat(Time now, bool leaving);
  /// Every heartbeat writer went away (unmatched).
  void OnWritersGone() { unmatched_ = true; }

  enum class Change { kNone, kGone, kBack };
  /// What changed since the last call, each change once; `writers` is how many heartbeat writers
  /// are matched now. kGone sets `how` ("left the run" or "lost (silent for 0.8 s)"); kBack is a
  /// monitor heard again (one joining mid-run).
  Change Poll(Time now, int writers, std::string& how);

 private:
  Duration liveliness_;
  bool started_ = false;
  bool present_ = false;    // as last reported by Poll
  bool heard_ = false;      // a beat since the last Poll
  std::string left_;        // a leaving beat since the last Poll
  bool unmatched_ = false;  // the heartbeat writers went away since the last Poll
  Time last_beat_;
};

/// When a waiting lockstep process sends its newest sample again: a neighbour may have lost it
/// (best-effort), and it judges us alive by our stream. Every kRepublishAfter without progress.
/// Measured against two alternatives (2026-12-17, grid:5x5, `--impair loss=0.2 --liveliness 3`,
/// 300 steps): waiting four of the network's recent steps fed back on itself, since losses
/// slow the steps (the run stalled: a peer silent for 3 s); doubling the wait after each
/// republish took the run from 9 s to 24 s.
class RepublishPace {
 public:
  /// Stepping starts (GO, a resume): nothing is due before the first wait has passed.
  void Start(Time now) { last_progress_ = last_republish_ = now; }
  /// A step done: the wait starts again.
  void Progress(Time now) { last_progress_ = now; }
  /// Whether a republish is due now; if so, the next one is a wait away.
  bool Due(Time now);
  /// How often the process needs to look.
  Duration wait() const { return kRepublishAfter; }

 private:
  Time last_progress_;
  Time last_republish_;
};

/// "lost (silent for 0.8 s)".
std::string SilentFor(Duration liveliness);

}  // namespace dsr::protocol
