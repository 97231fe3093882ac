#include "dsr/node/monitor_watch.hpp"

#include "dsr/core/number_format.hpp"
#include "dsr/dds/qos.hpp"

namespace dsr::node {

MonitorWatch::MonitorWatch(dds::Participant& participant, double liveliness_s)
    : participant_(participant), liveliness_s_(liveliness_s) {
  reader_ = std::make_unique<dds::Reader<dsr_msgs::MonitorBeatPubSubType>>(
      participant, "monitor", dds::BeatReaderQos(),
      [this](const dsr_msgs::MonitorBeat& b) { OnBeat(b); },
      [this](int writers_left) {
        if (writers_left > 0) return;  // another monitor still beats
        {
          std::lock_guard<std::mutex> lock(mutex_);
          unmatched_ = true;
        }
        participant_.signal().Notify();
      });
}

void MonitorWatch::Start() {
  std::lock_guard<std::mutex> lock(mutex_);
  started_ = true;
  present_ = true;
  heard_ = false;
  left_.clear();
  last_beat_ = Clock::now();
}

void MonitorWatch::OnBeat(const dsr_msgs::MonitorBeat& beat) {
  if (beat.run_id() != participant_.run_hash()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!beat.leaving()) {  // the supervising loops poll every 10-20 ms: no wake-up per beat
    heard_ = true;
    last_beat_ = Clock::now();
    return;
  }
  left_ = "left the run";
  participant_.signal().Notify();
}

MonitorWatch::Change MonitorWatch::Poll(std::string& how) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!started_) return Change::kNone;
  const bool heard = heard_;
  heard_ = false;
  // Another monitor may still be matched (one joined beside it): then its beats decide.
  if (unmatched_ && reader_->matched() == 0 && left_.empty()) left_ = "left the run";
  unmatched_ = false;
  if (present_) {
    const bool silent = Clock::now() - last_beat_ > std::chrono::duration<double>(liveliness_s_);
    if (left_.empty() && !silent) return Change::kNone;
    how = !left_.empty() ? left_ : "lost (silent for " + FormatShort(liveliness_s_) + " s)";
    left_.clear();
    present_ = false;
    return Change::kGone;
  }
  left_.clear();
  if (!heard) return Change::kNone;
  present_ = true;
  return Change::kBack;
}

}  // namespace dsr::node
