#pragma once
// Whether the monitor is there, judged as the processes judge each other: by its stream (the
// `monitor` heartbeat, every 20 ms from GO). Used by the agents and the source, so the run can go
// on without a monitor that went away, or stop with it under --require-monitor.
#include <memory>
#include <mutex>
#include <string>

#include "dsr/dds/endpoints.hpp"
#include "dsr/node/common.hpp"
#include "dsr_messagesPubSubTypes.h"

namespace dsr::node {

class MonitorWatch {
 public:
  MonitorWatch(dds::Participant& participant, double liveliness_s);
  ~MonitorWatch() { reader_.reset(); }  // its callbacks use the members below

  /// The monitor's heartbeat writer is matched (part of the start barrier).
  bool Matched() const { return reader_->matched() >= 1; }
  /// At GO: the monitor counts as present from now on.
  void Start();

  enum class Change { kNone, kGone, kBack };
  /// What changed since the last call, each change once. kGone sets `how` ("left the run" or
  /// "lost (silent for 0.8 s)"); kBack is a monitor heard again (one joining mid-run).
  Change Poll(std::string& how);

 private:
  void OnBeat(const dsr_msgs::MonitorBeat& beat);

  dds::Participant& participant_;
  const double liveliness_s_;
  std::unique_ptr<dds::Reader<dsr_msgs::MonitorBeatPubSubType>> reader_;
  mutable std::mutex mutex_;
  bool started_ = false;
  bool present_ = false;   // as last reported by Poll
  bool heard_ = false;     // a beat since the last Poll
  std::string left_;       // a leaving beat since the last Poll
  bool unmatched_ = false; // a heartbeat writer went away since the last Poll
  Clock::time_point last_beat_;
};

}  // namespace dsr::node
