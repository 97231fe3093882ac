// The source machine once GO is out: the pinned agents' silence and leaving, the monitor, the
// pauses of --on-fault wait, and the end of the run (SHUTDOWN, or ABORT).
#include <algorithm>

#include "dsr/core/number_format.hpp"
#include "dsr/protocol/source_machine.hpp"
#include "source_detail.hpp"

namespace dsr::protocol {

namespace {

// A SIGKILLed monitor's (or replaced agent's) control reader stays matched (its participant's
// lease is 20 s) and never acknowledges SHUTDOWN: then wait only as long as the live processes
// need.
constexpr Duration kFlushPastALostReader = milliseconds(1000);

std::uint64_t InstanceOf(const std::map<std::string, PeerStatus>& peers, std::uint32_t agent) {
  const auto peer = peers.find(PeerLabel(static_cast<int>(agent)));
  return peer == peers.end() ? 0 : peer->second.instance;
}

}  // namespace

void SourceMachine::Supervise(Time now, const SourceTick& tick) {
  if (tick.stop_signal) return End(detail::SignalStop(tick.stop_signal));
  if (tick.abort) return Abort(*tick.abort, ExitStatus::kFailed);
  const auto unfinished = PeersWithout(tick.peers, &PeerStatus::finished);
  if (unfinished.empty()) return Shutdown();
  WatchMonitor(now, tick);
  FollowFaults(now, tick);
  if (tick.dds_failure && fault_.empty()) fault_ = *tick.dds_failure;
  if (!fault_.empty()) return Leave();
  if (unfinished == std::vector<std::string>{"monitor"} && EndWithoutMonitor(now)) return Shutdown();
  WatchPinned(now);
  Republish(now);
  if (const auto failure = Overdue(now, unfinished)) Abort(*failure, ExitStatus::kFailed);
}

void SourceMachine::WatchMonitor(Time now, const SourceTick& tick) {
  if (!config_.expect_monitor) return;
  std::string how;
  const auto change = presence_.Poll(now, tick.matches.beat_writers, how);
  if (change == MonitorPresence::Change::kNone) return;
  const std::string after = " after Zs[" + std::to_string(published_) + "]";
  if (change == MonitorPresence::Change::kBack) {
    monitor_present_ = true;
    out_.Say("source: a monitor joined" + after);
    return;
  }
  monitor_present_ = false;
  const auto monitor = tick.peers.find("monitor");
  // Finished, it holds the whole record and left cleanly: no reader of ours lingers, and SHUTDOWN's
  // flush keeps its full length (secure grid:20x20 on 2 cores: 1 of 400 agents had not
  // acknowledged SHUTDOWN after the short flush of a lost reader, 2026-12-24).
  if (monitor != tick.peers.end() && monitor->second.finished) return;
  monitor_lost_ = true;
  if (config_.require_monitor) {
    if (fault_.empty()) fault_ = "the monitor " + how + after;
  } else {
    out_.Say("source: the monitor " + how + after + "; the run goes on without it");
  }
}

bool SourceMachine::EndWithoutMonitor(Time now) {
  if (!monitor_present_) {
    out_.Say("source: every agent finished; the monitor is gone: ending without it");
    return true;
  }
  if (config_.require_monitor) return false;  // "not finished after the last step" bounds this
  if (!only_monitor_since_) only_monitor_since_ = now;
  if (now - *only_monitor_since_ <= config_.timing.MonitorFinishLimit()) return false;
  out_.Say("source: every agent finished; no FINISHED from the monitor after " +
           FormatShort(SecondsOf(config_.timing.MonitorFinishLimit())) + " s: ending without it");
  return true;
}

void SourceMachine::WatchPinned(Time now) {
  // A live pinned agent sends at least every 20 ms (a step or a republish).
  for (size_t i = 0; i < config_.pinned.size(); ++i)
    if (now - last_heard_[i] > config_.timing.liveliness && !IsPaused(config_.pinned[i]))
      PinnedLost(now, config_.pinned[i], SilentFor(config_.timing.liveliness));
}

std::optional<std::string> SourceMachine::Overdue(Time now, const std::vector<std::string>& unfinished) const {
  if (!paused_.empty()) return std::nullopt;  // a paused run waits, bounded by --wait-timeout
  if (phase_ == Phase::kStepping && now - last_progress_ > config_.timing.SourceProgressLimit()) {
    const std::int64_t slowest = *std::min_element(progress_.begin(), progress_.end());
    // The limit as it has always been printed: twice the whole seconds of --timeout.
    return "no progress of the pinned agents past step " + std::to_string(slowest) + " for " +
           std::to_string(2 * detail::WholeSeconds(config_.timing.timeout)) + " s";
  }
  if (phase_ == Phase::kFinishing && now - last_progress_ > config_.timing.SourceFinishLimit())
    return "not finished after the last step: " + detail::Join(unfinished);
  return std::nullopt;
}

void SourceMachine::PinnedLost(Time now, int agent, const std::string& how) {
  // Leaving is normal once the last Zs is out: the run is ending.
  if (!fault_.empty() || published_ >= config_.steps) return;
  const std::string what = PeerLabel(agent) + " " + how + " after Zs[" + std::to_string(published_) + "]";
  if (config_.wait_on_fault)
    Pause(now, static_cast<std::uint32_t>(agent), "source: " + what);
  else
    fault_ = what;
}

void SourceMachine::Abort(const std::string& message, ExitStatus status, bool leave, Duration flush) {
  Stop stop;
  stop.status = status;
  stop.line = message;
  stop.leave = leave;
  stop.abort = true;
  stop.flush_ms = detail::Milliseconds(flush);
  End(std::move(stop));
}

void SourceMachine::Leave() {
  // At once, so the pinned agents see it and stop too (see the agent's supervision).
  out_.farewell = Leaving(sample_);
  Abort(fault_, ExitStatus::kLeftAfterFault, true);
}

void SourceMachine::Shutdown() {
  ControlOut shutdown;
  shutdown.kind = ControlOut::Kind::kShutdown;
  out_.Send(shutdown);
  Stop stop;
  const bool lingering = monitor_lost_ || agent_replaced_;
  // Returns once every live reader acknowledged. As the first processes leave, their teardown
  // takes the CPU from the last to hear SHUTDOWN: on a crowded host allow what a live peer may lag
  // (grid:25x40 on 2 cores: 4 of 1000 agents still unacknowledged after 5 s, 2026-12-24).
  stop.flush_ms = detail::Milliseconds(lingering ? kFlushPastALostReader
                                                 : config_.timing.timeout + config_.timing.liveliness);
  End(std::move(stop));
}

void SourceMachine::FollowFaults(Time now, const SourceTick& tick) {
  if (!config_.wait_on_fault) return;
  for (const auto& request : tick.pause_requests) Pause(now, request.agent, request.text);
  auto heard_again = tick.heard_again;
  for (std::uint32_t agent : std::exchange(heard_again_, {})) heard_again.push_back({agent, 0, "the source"});
  for (const auto& heard : heard_again) {
    const auto pause = paused_.find(heard.agent);
    if (pause == paused_.end()) continue;
    out_.Say("source: agent " + std::to_string(heard.agent) + " was heard again by " + heard.text +
             ": it was not lost; the run goes on");
    EndPause(pause, InstanceOf(tick.peers, heard.agent), now);
  }
  for (const auto& r : tick.replacements) {
    const auto pause = paused_.find(r.agent);
    if (pause == paused_.end()) continue;
    out_.Say("source: agent " + std::to_string(r.agent) + " resumed as process " + std::to_string(r.pid) +
             " after " + FormatShort(SecondsOf(now - pause->second.since)) + " s; the run goes on");
    agent_replaced_ = true;
    EndPause(pause, r.instance, now);
  }
  for (const auto& [agent, pause] : paused_)
    if (now - pause.since > config_.timing.wait_timeout && fault_.empty())
      fault_ = pause.text + "; it did not resume within " + FormatShort(SecondsOf(config_.timing.wait_timeout)) +
               " s (--wait-timeout)";
  PublishCustody();
}

void SourceMachine::PublishCustody() {
  for (std::uint32_t agent : std::exchange(custody_due_, {})) {
    const auto pause = paused_.find(agent);
    if (pause == paused_.end()) continue;  // resumed meanwhile
    CustodyMsg c;
    c.run = config_.run;
    c.pause = pause->second.number;
    c.agent = agent;
    c.held = custody_[static_cast<size_t>(PinnedIndex(agent))].Held();
    out_.custody.push_back(std::move(c));
  }
}

void SourceMachine::Pause(Time now, std::uint32_t agent, const std::string& text) {
  if (!Started() || paused_.count(agent) || !fault_.empty()) return;
  const Paused pause{++pauses_, now, text};
  paused_[agent] = pause;
  ControlOut out;
  out.kind = ControlOut::Kind::kPause;
  out.text = text;
  out.agent = agent;
  out.pause = pause.number;
  out_.Send(out);
  if (PinnedIndex(agent) >= 0) custody_due_.push_back(agent);  // what the source holds of it
  out_.Say("source: pausing the run (pause " + std::to_string(pause.number) + "): " + text + "; waiting up to " +
           FormatShort(SecondsOf(config_.timing.wait_timeout)) + " s for `dsr-agent --id " + std::to_string(agent) +
           " --resume`");
  out_.wake = true;
}

void SourceMachine::EndPause(std::map<std::uint32_t, Paused>::iterator pause, std::uint64_t instance, Time now) {
  ControlOut resume;
  resume.kind = ControlOut::Kind::kResume;
  resume.agent = pause->first;
  resume.pause = pause->second.number;
  resume.instance = instance;
  out_.Send(resume);
  paused_.erase(pause);
  last_progress_ = now;  // every wait starts afresh
  std::fill(last_heard_.begin(), last_heard_.end(), now);
}

}  // namespace dsr::protocol
