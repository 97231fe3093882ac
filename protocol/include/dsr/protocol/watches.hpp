#pragma once
// The liveness watches the agents and the source share: their peers' streams, the monitor's
// heartbeat, and whether a start still moves. Time comes with every call.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dsr/protocol/timing.hpp"

namespace dsr::protocol {

/// Whether a start still moves. Its measure of progress (a sum of matches and READYs) only grows
/// while it is healthy; the same measure for `stall` means the processes still missing are not
/// coming. A zero `stall` never calls a start stalled.
class StallWatch {
 public:
  bool Moving(Time now, std::int64_t progress, Duration stall) {
    if (progress != last_ || last_ < 0) {
      last_ = progress;
      since_ = now;
    }
    return stall == Duration::zero() || now - since_ < stall;
  }

 private:
  std::int64_t last_ = -1;  // no measure yet
  Time since_;              // when the measure last changed
};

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
/// `monitor` heartbeat, four per liveliness from GO). Used by the agents and the source, so the
/// run can go on without a monitor that went away, or stop with it under --require-monitor.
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

/// "lost (silent for 0.8 s)".
std::string SilentFor(Duration liveliness);

}  // namespace dsr::protocol
