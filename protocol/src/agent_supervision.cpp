// The agent machine while the run goes on: peers and the monitor watched, pauses followed, the
// end of the run, and every way of leaving it.
#include "dsr/core/number_format.hpp"
#include "dsr/protocol/agent_machine.hpp"

namespace dsr::protocol {

void AgentMachine::Supervise(Time now, const AgentTick& tick) {
  if (tick.stop_signal != 0) return End(Stop::Signal(tick.stop_signal));
  if (tick.control.abort) return End(Stop::Quietly(ExitStatus::kFailed, name_ + ": run aborted: " + *tick.control.abort));
  if (tick.control.shutdown) return End(Stop::Success());
  if (config_.wait_on_fault) FollowPauses(now, tick.control);
  WatchPeers(now, tick.health);
  if (!fault_.empty()) return Leave(fault_);
  if (const auto overdue = Overdue(now)) return End(Stop::Aborting(ExitStatus::kFailed, *overdue));
  FinishOrRepublish(now);
}

std::optional<std::string> AgentMachine::Overdue(Time now) const {
  const bool done = law_.state().k >= config_.steps;
  if (pauses_.PausedFor(now) > config_.timing.FollowedPauseLimit())
    return name_ + ": paused for " + FormatShort(SecondsOf(pauses_.PausedFor(now))) +
           " s with neither RESUME nor ABORT from the source";
  if (pauses_.paused()) return std::nullopt;
  if (!done && now - last_progress_ > config_.timing.StallLimit()) return StallMessage();
  if (done && now - last_progress_ > config_.timing.ShutdownLimit())
    return name_ + ": finished step " + std::to_string(config_.steps) + " but no SHUTDOWN from the source";
  return std::nullopt;
}

std::string AgentMachine::StallMessage() const {
  const std::string after =
      " after " + std::to_string(static_cast<int>(SecondsOf(config_.timing.StallLimit()))) + " s";
  const std::string k = std::to_string(law_.state().k);
  if (const auto missing = neighbours_.FirstMissing())
    return name_ + ": no state from agent " + std::to_string(*missing) + " for step " + k + after;
  return name_ + ": no source value for step " + k + after;
}

void AgentMachine::FinishOrRepublish(Time now) {
  const bool done = law_.state().k >= config_.steps;
  if (done && phase_ == Phase::kStepping) {
    ControlOut finished;
    finished.kind = ControlOut::Kind::kFinished;
    finished.step = law_.state().k;
    out_.Send(finished);
    out_.Say(name_ + ": finished step " + std::to_string(config_.steps) + " " +
             FormatShort(SecondsOf(now - created_)) + " s after start");
    phase_ = Phase::kFinished;
  }
  // A neighbour may have lost our last sample, or may still need it, and it judges us alive by
  // our stream: send it again.
  if ((!config_.realtime || done) && now > RepublishDue()) {
    out_.states.push_back(state_sample_);
    last_republish_ = now;
    republish_wait_ = std::min(2 * republish_wait_, config_.timing.RepublishCeiling());
  }
}

Time AgentMachine::RepublishDue() {
  if (wait_since_progress_ != last_progress_) {  // progress since the last republish: start again
    wait_since_progress_ = last_progress_;
    republish_wait_ = config_.timing.republish_after;
  }
  return std::max(last_progress_, last_republish_) + republish_wait_;
}

void AgentMachine::FollowPauses(Time now, const ControlView& control) {
  for (auto& [agent, text] : std::exchange(pause_requests_, {})) {
    out_.Say(text + "; asking the run to wait for it (--on-fault wait)");
    ControlOut pause;
    pause.kind = ControlOut::Kind::kPause;
    pause.agent = static_cast<std::uint32_t>(agent);
    pause.text = text;
    out_.Send(pause);
  }
  for (int agent : std::exchange(heard_again_, {})) {
    if (!lost_agents_.count(agent)) continue;
    out_.Say(name_ + ": agent " + std::to_string(agent) + " heard again: it was not lost");
    ControlOut resume;
    resume.kind = ControlOut::Kind::kResume;
    resume.agent = static_cast<std::uint32_t>(agent);
    out_.Send(resume);
  }
  const std::string k = std::to_string(law_.state().k);
  const auto changes = pauses_.Follow(control.pauses, now);
  for (const auto& pause : changes.ended) {
    out_.Say(name_ + ": agent " + std::to_string(pause.agent) + " resumed; going on from step " + k);
    lost_agents_.erase(static_cast<int>(pause.agent));
  }
  if (!changes.ended.empty()) {  // every wait starts afresh
    last_progress_ = now;
    silence_.Restart(now);
  }
  for (const auto& pause : changes.begun) {
    out_.Say(name_ + ": paused at step " + k + ": " + pause.text + "; waiting up to " +
             FormatShort(SecondsOf(config_.timing.wait_timeout)) + " s for `dsr-agent --id " +
             std::to_string(pause.agent) + " --resume`");
    PublishCustody(pause);
  }
}

void AgentMachine::PublishCustody(const Pause& pause) {
  if (custody_.empty()) return;
  for (size_t lane = 0; lane < in_ids_.size(); ++lane)
    if (in_ids_[lane] == static_cast<int>(pause.agent))
      out_.custody.push_back({config_.run, pause.number, pause.agent, custody_[lane].Held()});
}

void AgentMachine::OnWatch(Time now, const Health& health) { WatchPeers(now, health); }

void AgentMachine::WatchPeers(Time now, const Health& health) {
  last_watch_ = now;
  const auto watched = [&](size_t peer) { return peer == in_ids_.size() || !lost_agents_.count(in_ids_[peer]); };
  if (const auto silent = silence_.FirstSilent(now, config_.timing.liveliness, watched)) {
    const std::string how = SilentFor(config_.timing.liveliness);
    if (*silent < in_ids_.size())
      LostAgent(in_ids_[*silent], how);
    else
      Lost("the source", how);
  }
  if (config_.expect_monitor) WatchMonitor(now, health.monitor_writers);
  if (fault_.empty() && health.dds_failure) fault_ = name_ + ": " + *health.dds_failure;
}

void AgentMachine::WatchMonitor(Time now, int writers) {
  std::string how;
  const auto change = presence_.Poll(now, writers, how);
  const std::int64_t k = law_.state().k;
  // The monitor goes once it holds our last record: normal after our last step.
  if (change == MonitorPresence::Change::kNone || k >= config_.steps) return;
  if (change == MonitorPresence::Change::kBack)
    out_.Say(name_ + ": a monitor joined at step " + std::to_string(k));
  else if (config_.require_monitor)
    Lost("the monitor", how);
  else
    out_.Say(name_ + ": the monitor " + how + " at step " + std::to_string(k) + "; the run goes on without it");
}

void AgentMachine::Lost(const std::string& who, const std::string& how) {
  // Leaving is normal once this agent has finished: the source ends the run when all have.
  if (!fault_.empty() || law_.state().k >= config_.steps) return;
  fault_ = name_ + ": " + who + " " + how + " at step " + std::to_string(law_.state().k);
  out_.wake = true;
}

void AgentMachine::LostAgent(int agent, const std::string& how) {
  if (!config_.wait_on_fault) return Lost("agent " + std::to_string(agent), how);
  if (law_.state().k >= config_.steps || !lost_agents_.insert(agent).second) return;
  pause_requests_.emplace_back(agent, name_ + ": agent " + std::to_string(agent) + " " + how + " at step " +
                                          std::to_string(law_.state().k));
  out_.wake = true;
}

void AgentMachine::Leave(const std::string& fault) {
  // Leave at once: our listeners see this writer go and stop too, in milliseconds instead of a
  // liveliness lease per hop. Tell them first: the discovery server that would tell them of a
  // deleted writer may be the very process that died.
  out_.farewell_state = Leaving(state_sample_);
  out_.farewell_record = Leaving(record_.Blank());
  End(Stop::Leaving(fault));
}

void AgentMachine::End(Stop stop) {
  if (phase_ == Phase::kStopped) return;
  if (phase_ == Phase::kStepping || phase_ == Phase::kFinished) stop.epilogue = drops_.Summary();
  phase_ = Phase::kStopped;
  out_.End(std::move(stop));
  out_.wake = true;
}

}  // namespace dsr::protocol
