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

RepublishPace::RepublishPace(Duration liveliness) : cap_(std::max<Duration>(liveliness / 4, kRepublishAfter)) {}

void RepublishPace::Start(Time now) {
  last_progress_ = last_republish_ = now;
  wait_ = Base();
}

void RepublishPace::Progress(Time now) {
  if (stepped_) step_period_ += (now - last_progress_ - step_period_) / 8;
  stepped_ = true;
  last_progress_ = now;
  wait_ = Base();
}

Duration RepublishPace::Base() const { return std::clamp<Duration>(4 * step_period_, kRepublishAfter, cap_); }

bool RepublishPace::Due(Time now) {
  if (now - std::max(last_progress_, last_republish_) <= wait_) return false;
  last_republish_ = now;
  wait_ = std::min<Duration>(2 * wait_, cap_);
  return true;
}

}  // namespace dsr::protocol
