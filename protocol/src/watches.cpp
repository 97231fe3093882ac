#include "dsr/protocol/watches.hpp"

#include <algorithm>

#include "dsr/core/number_format.hpp"

namespace dsr::protocol {

void SilenceWatch::Restart(Time now) {
  started_ = true;
  std::fill(last_heard_.begin(), last_heard_.end(), now);
}

std::string SilentFor(Duration liveliness) { return "lost (silent for " + FormatShort(SecondsOf(liveliness)) + " s)"; }

void MonitorPresence::Start(Time now) {
  started_ = true;
  present_ = true;
  heard_ = false;
  left_.clear();
  last_beat_ = now;
}

void MonitorPresence::OnBeat(Time now, bool leaving) {
  if (leaving) {
    left_ = "left the run";
    return;
  }
  heard_ = true;
  last_beat_ = now;
}

MonitorPresence::Change MonitorPresence::Poll(Time now, int writers, std::string& how) {
  if (!started_) return Change::kNone;
  const bool heard = heard_;
  heard_ = false;
  // Another monitor may still be matched (one joined beside it): then its beats decide.
  if (unmatched_ && writers == 0 && left_.empty()) left_ = "left the run";
  unmatched_ = false;
  if (present_) {
    const bool silent = now - last_beat_ > liveliness_;
    if (left_.empty() && !silent) return Change::kNone;
    how = !left_.empty() ? left_ : SilentFor(liveliness_);
    left_.clear();
    present_ = false;
    return Change::kGone;
  }
  left_.clear();
  if (!heard) return Change::kNone;
  present_ = true;
  return Change::kBack;
}

}  // namespace dsr::protocol
