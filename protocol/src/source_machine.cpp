// The source machine: its start (the barrier, GO) and Zs, published ahead of the pinned agents
// or on the real-time clock. Supervision and pauses: source_supervision.cpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>

#include "dsr/core/number_format.hpp"
#include "dsr/protocol/source_machine.hpp"
#include "source_detail.hpp"

namespace dsr::protocol {

namespace {

// "source: beta 0.529045 from step 10 (window 0: mean staleness 1.75 steps, tuned at delay 2; its
// last summary in 1 steps after its end)"; `lateness` -1: not said (lockstep, or none came).
std::string SwitchLine(const BetaSwitch& s, long long window, std::int64_t lateness) {
  const std::string chosen = s.tuning_delay < 0 ? "over " + FormatShort(100 * kAdaptiveBeyondShare) +
                                                      "% of its inputs older than every delay prepared: the standard law"
                                                : "tuned at delay " + std::to_string(s.tuning_delay);
  const std::string late =
      lateness >= 0 ? "; its last summary in " + std::to_string(lateness) + " steps after its end" : "";
  return "source: beta " + FormatShort(s.beta) + " from step " + std::to_string(s.from_step) + " (window " +
         std::to_string(window) + ": mean staleness " + FormatShort(s.mean_staleness) + " steps, " + chosen +
         late + ")";
}

}  // namespace

SourceConfig SourceConfig::For(const Scenario& scenario, const std::vector<Scenario>& more) {
  SourceConfig config;
  for (const AgentRow& r : scenario.graph.rows()) {
    config.agents.push_back(r.id);
    if (r.source_weight != 0.0) config.pinned.push_back(r.id);
  }
  config.steps = scenario.steps;
  config.dt = scenario.dt;
  config.profile = scenario.profile;
  for (const Scenario& component : more) config.profile_more.push_back(component.profile);
  config.input_delay = scenario.delivery.MinDelay();
  config.input_max_delay = scenario.delivery.MaxDelay();
  if (scenario.adaptive_beta) {
    config.adaptive_rule.emplace(MakeAdaptiveBetaRule(scenario));
  }
  return config;
}

SourceMachine::SourceMachine(SourceConfig config, Time created)
    : config_(std::move(config)),
      created_(created),
      dt_ns_(static_cast<std::int64_t>(config_.dt * 1e9)),
      record_(config_.run, 0, config_.steps),
      progress_(config_.pinned.size(), -1),
      last_heard_(config_.pinned.size()),
      presence_(config_.timing.liveliness) {
  rule_ = config_.adaptive_rule;  // the one the machine runs (the config keeps its start)
  // The tuning is an eigenvalue problem per trial beta (a second for D = 2 on grid:5x5): done
  // here, before the start, for every delay lockstep's staleness can show (0 to the model's
  // largest), and in real time up to 4 steps, rather than mid-run, where the source's silence
  // would look like its loss.
  const int prepared = static_cast<int>(std::max<std::int64_t>(config_.input_max_delay, config_.realtime ? kBetaRealTimeDelayBound : 0));
  const int ceilings = config_.realtime ? std::max(prepared, kBetaRealTimeCeilingBound) : prepared;
  if (rule_) rule_->Prepare(prepared, ceilings);
  // Real time: windows of the on-time updates, merged, and no delay tuned mid-run (AdaptiveBetaRule).
  if (rule_ && config_.realtime) rule_->SetRealTime(prepared, ceilings, kBetaRealTimeWindowsMerged);
  for (int id : config_.agents) peer_names_.push_back(PeerLabel(id));
  if (config_.expect_monitor) peer_names_.push_back("monitor");
  for (size_t i = 0; i < config_.pinned.size(); ++i) {
    const auto id = static_cast<size_t>(config_.pinned[i]);
    if (pinned_index_.size() <= id) pinned_index_.resize(id + 1, -1);
    pinned_index_[id] = static_cast<int>(i);
  }
  if (config_.wait_on_fault) custody_.assign(config_.pinned.size(), StateCustody(0));
  sample_.run = config_.run;
  sample_.zs_more.count = static_cast<std::uint32_t>(config_.profile_more.size());
  for (std::uint32_t c = 1; c <= sample_.zs_more.count; ++c)
    records_more_.emplace_back(config_.run, 0, config_.steps, kRecordBatch, c);
  out_.sources.reserve(static_cast<size_t>(kLookahead) + 1);  // a republish: the window
  out_.records.reserve(2 * (1 + records_more_.size()));
}

int SourceMachine::PinnedIndex(std::int64_t agent) const {
  if (agent < 0 || static_cast<size_t>(agent) >= pinned_index_.size()) return -1;
  return pinned_index_[static_cast<size_t>(agent)];
}

bool SourceMachine::Pending() const {
  return (Started() && !fault_.empty()) || !out_.log.empty() || !out_.controls.empty() || out_.stop.has_value();
}

std::vector<std::string> SourceMachine::PeersWithout(const std::map<std::string, PeerStatus>& peers,
                                                     bool PeerStatus::*flag) const {
  std::vector<std::string> missing;
  for (const std::string& name : peer_names_) {
    const auto found = peers.find(name);
    if (found == peers.end() || !(found->second.*flag)) missing.push_back(name);
  }
  return missing;
}

void SourceMachine::OnPinnedState(Time now, int topic_agent, const StateMsg& s) {
  // Only this run's samples of the topic's own agent, for a step of the run, move the source.
  if (phase_ == Phase::kStopped || s.run != config_.run || static_cast<int>(s.agent) != topic_agent) return;
  if (s.step != kLeavingStep && (s.step < 0 || s.step > config_.steps)) return;
  if (s.step == kLeavingStep) {  // a pinned agent leaving after a fault
    PinnedLost(now, static_cast<int>(s.agent), "left the run");
    out_.wake = true;
    return;
  }
  // In lockstep a pinned agent's Z[k] needs Zs[k-1] (Zs[k-1-D] D steps late): a later step is
  // no pinned agent's.
  if (!config_.realtime && s.step > published_ + 1 + config_.input_delay) return;
  const int i = PinnedIndex(s.agent);
  if (i < 0) return;
  const auto index = static_cast<size_t>(i);
  progress_[index] = std::max(progress_[index], s.step);
  if (Started()) last_heard_[index] = now;
  if (IsPaused(static_cast<int>(s.agent)) &&  // not lost after all
      std::find(heard_again_.begin(), heard_again_.end(), s.agent) == heard_again_.end())
    heard_again_.push_back(s.agent);
  if (!custody_.empty()) custody_[index].Hold(s.step, s.z, s.z_prev, s.v_prev);
  PublishAhead(now);
}

void SourceMachine::OnPinnedWritersGone(Time now, int agent) {
  if (phase_ == Phase::kStopped) return;
  PinnedLost(now, agent, "left the run");
  out_.wake = true;
}

void SourceMachine::OnMonitorBeat(Time now, std::uint64_t run, bool leaving) {
  if (phase_ == Phase::kStopped || run != config_.run) return;
  presence_.OnBeat(now, leaving);
  if (leaving) out_.wake = true;  // the supervising loop polls every 10 ms: no wake-up per beat
}

void SourceMachine::OnTick(Time now, const SourceTick& tick) {
  if (first_tick_) {
    first_tick_ = false;
    phase_since_ = now;
  }
  switch (phase_) {
    case Phase::kMatching:
      return Match(now, tick);
    case Phase::kAwaitingReady:
      return AwaitReady(now, tick);
    case Phase::kAbortingStart:
      return AbortStart(now, tick);
    case Phase::kStepping:
    case Phase::kFinishing:
      TakeSummaries(tick.summaries);
      return Supervise(now, tick);
    case Phase::kStopped:
      return;
  }
}

void SourceMachine::OnClockSummaries(Time, const std::vector<SummaryMsg>& summaries) {
  if (Started()) TakeSummaries(summaries);
}

std::int64_t SourceMachine::BetaDeadlineSteps() const {
  if (!rule_) return 0;
  const auto deadline = static_cast<std::int64_t>(std::ceil(SecondsOf(kBetaSummaryDeadline) / config_.dt));
  return std::max<std::int64_t>(rule_->settings().lead_steps, deadline);
}

std::int64_t SourceMachine::BetaMarginSteps(std::int64_t window_lateness) const {
  std::int64_t lateness = std::max<std::int64_t>(window_lateness, 0);
  for (std::int64_t earlier : recent_lateness_) lateness = std::max(lateness, earlier);
  return kBetaMarginFactor * lateness + kBetaMarginExtraSteps;
}

void SourceMachine::TakeSummaries(const std::vector<SummaryMsg>& summaries) {
  if (!rule_) return;
  const size_t n = config_.agents.size();
  for (const SummaryMsg& m : summaries) {
    // A decided window's (a resumed agent repeating one) or an unknown agent's is ignored.
    if (m.window < next_window_ || m.agent < 1 || m.agent > n) continue;
    WindowInbox& inbox = summaries_[m.window];
    inbox.places.resize(n);
    inbox.last_arrival = std::max(inbox.last_arrival, published_);
    // The first of an agent's summaries of a window is its: a resumed agent's empty one for a
    // window its lost process had already summarised changes nothing.
    if (inbox.places[m.agent - 1]) continue;
    StalenessSummary summary{static_cast<int>(m.agent), m.window, {}};
    if (const auto counts = UnpackSummary(m.words)) summary.counts = *counts;
    else summary.counts.cap = 0;  // not 34 buckets: the rule drops it and counts it
    inbox.places[m.agent - 1] = summary;
  }
  DecideWindows();
}

// In window order: lockstep agents wait at (w + 1) W + lead for window w's verdict, so every
// window is decided exactly as dsr-sim decides it, whenever its summaries arrive. In real time
// nobody waits: a window still short of a summary at its deadline had an agent silent (or too
// late), and is decided as it stands (the beta kept, counted); a switch comes no earlier than the
// margin after the step the source is at, for the announcement to reach everyone, and none is
// decided that would come after the run's last step.
void SourceMachine::DecideWindows() {
  const auto complete = [](const std::vector<std::optional<StalenessSummary>>& places) {
    return std::none_of(places.begin(), places.end(), [](const auto& p) { return !p.has_value(); });
  };
  const long long w_steps = rule_->settings().window_steps;
  while (true) {
    const std::int64_t window_end = (next_window_ + 1) * w_steps;
    const auto found = summaries_.find(next_window_);
    const std::int64_t lateness = found != summaries_.end() ? found->second.last_arrival - window_end : -1;
    const std::int64_t earliest = config_.realtime ? published_ + BetaMarginSteps(lateness) : 0;
    const std::int64_t lockstep_step = window_end + rule_->settings().lead_steps;
    if (config_.realtime && std::max(earliest, lockstep_step) >= config_.steps) break;
    const bool in = found != summaries_.end() && complete(found->second.places);
    const bool overdue = config_.realtime && published_ >= window_end + BetaDeadlineSteps();
    if (!in && !overdue) break;
    const std::vector<std::optional<StalenessSummary>> places =
        found != summaries_.end() ? found->second.places
                                  : std::vector<std::optional<StalenessSummary>>(config_.agents.size());
    const WindowVerdict verdict = rule_->Decide(next_window_, places, earliest);
    if (verdict.kind == WindowVerdict::Kind::kSwitch)
      out_.Say(SwitchLine(*verdict.announced, next_window_, config_.realtime ? lateness : -1));
    if (verdict.kind == WindowVerdict::Kind::kBad || verdict.kind == WindowVerdict::Kind::kMissing) {
      // In real time a silent agent makes every window one: the first few said, all counted.
      if (!config_.realtime || beta_warnings_ < kBetaWarningsSaid) out_.Warn("source: " + verdict.why);
      if (config_.realtime && ++beta_warnings_ == kBetaWarningsSaid)
        out_.Warn("source: further windows kept for a missing or bad summary are counted, not said");
    }
    // Lockstep agents wait for every verdict; real-time ones only follow the switches, and the
    // whole schedule on every window (hundreds of rows, to every process each 15 ms) made the
    // clocks late.
    if (!config_.realtime || verdict.kind == WindowVerdict::Kind::kSwitch) {
      ControlOut beta;
      beta.kind = ControlOut::Kind::kBeta;
      beta.step = next_window_;
      beta.words = PackSchedule(rule_->schedule());
      out_.Send(std::move(beta));
    }
    if (config_.realtime && lateness >= 0) RememberLateness(lateness);
    if (found != summaries_.end()) summaries_.erase(found);
    ++next_window_;
  }
}

void SourceMachine::RememberLateness(std::int64_t lateness) {
  recent_lateness_.push_back(lateness);
  if (recent_lateness_.size() >= static_cast<size_t>(kBetaRealTimeWindowsMerged)) recent_lateness_.pop_front();
}

void SourceMachine::Enter(Phase phase, Time now) {
  phase_ = phase;
  phase_since_ = now;
}

void SourceMachine::End(Stop stop) {
  out_.End(std::move(stop));
  phase_ = Phase::kStopped;
}

bool SourceMachine::BarrierMatched(const SourceMatches& m) const {
  const int pinned = static_cast<int>(config_.pinned.size());
  if (m.zs_readers < pinned) return false;
  // A peer can be READY (its reader matched our writer) before our writer has matched its
  // reader: GO sent then would not reach it.
  if (m.control_readers < config_.Peers()) return false;
  if (config_.expect_monitor && (m.record_readers < 1 || m.beat_writers < 1)) return false;
  const int writers_each = config_.per_receiver ? pinned : 1;
  return std::all_of(m.pinned_writers.begin(), m.pinned_writers.end(),
                     [&](int writers) { return writers >= writers_each; });
}

// Matches and READYs only grow while a start is healthy; their sum standing still for
// start_stall means the processes still missing are not coming.
bool SourceMachine::StartProgressing(Time now, const SourceTick& tick) {
  const SourceMatches& m = tick.matches;
  std::int64_t progress = m.zs_readers + m.control_readers + std::max(m.record_readers, 0) + std::max(m.beat_writers, 0);
  for (int writers : m.pinned_writers) progress += writers;
  for (const auto& [name, status] : tick.peers) progress += 1 + (status.ready ? 1 : 0);
  return start_watch_.Moving(now, progress, config_.timing.start_stall);
}

// "agent 7, agent 9 (never heard from: agent 9)": who is not READY, and, with `unheard_too`, which
// of them the source never heard a word from (not started, dead before it joined, not discovered).
std::string SourceMachine::NotReady(const SourceTick& tick, bool unheard_too) const {
  const auto missing = PeersWithout(tick.peers, &PeerStatus::ready);
  if (missing.empty())
    return "the source's own endpoints (its control writer matched " + std::to_string(tick.matches.control_readers) +
           " readers)";
  std::vector<std::string> unheard;
  for (const std::string& name : missing)
    if (!tick.peers.count(name)) unheard.push_back(name);
  std::string text = detail::Join(missing);
  if (unheard_too && !unheard.empty()) text += " (never heard from: " + detail::Join(unheard) + ")";
  return text;
}

void SourceMachine::Match(Time now, const SourceTick& tick) {
  if (!tick.stop_signal && !BarrierMatched(tick.matches) && now - phase_since_ < config_.timing.ready_timeout &&
      StartProgressing(now, tick))
    return;
  if (BarrierMatched(tick.matches)) out_.Say("source: own endpoints matched, wall clock " + FormatExact(tick.wall_s));
  Enter(Phase::kAwaitingReady, now);
  AwaitReady(now, tick);
}

void SourceMachine::AwaitReady(Time now, const SourceTick& tick) {
  if (tick.stop_signal) return End(detail::SignalStop(tick.stop_signal));
  if (tick.abort) {
    start_abort_ = *tick.abort;
    Enter(Phase::kAbortingStart, now);
    return AbortStart(now, tick);
  }
  // Everyone READY (each has matched all its endpoints) and our own endpoints matched.
  if (BarrierMatched(tick.matches) && PeersWithout(tick.peers, &PeerStatus::ready).empty()) return Go(now, tick);
  const bool progressing = StartProgressing(now, tick);
  if (now - phase_since_ < config_.timing.ready_timeout && progressing) return;
  const std::string after =
      progressing ? "after " + std::to_string(detail::WholeSeconds(config_.timing.ready_timeout)) + " s"
                  : "(nobody matched or became ready for " +
                        std::to_string(detail::WholeSeconds(config_.timing.start_stall)) + " s)";
  Abort("start barrier not reached " + after + ": not ready: " + NotReady(tick, !progressing), ExitStatus::kFailed);
}

void SourceMachine::AbortStart(Time now, const SourceTick& tick) {
  // Before the start, some peers may not have matched our control writer yet: give them a
  // moment, so the ABORT reaches them instead of leaving them to their barrier's timeout.
  if (!tick.stop_signal && tick.matches.control_readers < config_.Peers() &&
      now - phase_since_ < config_.timing.timeout)
    return;
  // Every peer is alive, waiting at its barrier, so each acknowledges once it has matched our
  // writer on its side too, which can come later than ours with theirs: a peer that had not when
  // 300 ms were up heard nothing and waited out its own barrier (the monitor, on a loaded host).
  Abort(start_abort_, ExitStatus::kFailed, false, config_.timing.timeout);
}

void SourceMachine::Go(Time now, const SourceTick& tick) {
  // Real time: step 0 starts a moment after GO, so every process has heard it by then.
  slot_ns_ = tick.wall_ns + std::chrono::duration_cast<std::chrono::nanoseconds>(kRealTimeStartDelay).count();
  ControlOut go;
  go.kind = ControlOut::Kind::kGo;
  go.time_ns = slot_ns_;
  out_.Send(go);
  out_.Say("source: everyone ready, GO " + FormatShort(SecondsOf(now - created_)) + " s after start, wall clock " +
           FormatExact(tick.wall_s));
  Enter(Phase::kStepping, now);
  last_progress_ = now;
  last_republish_ = now;
  std::fill(last_heard_.begin(), last_heard_.end(), now);
  if (config_.expect_monitor) presence_.Start(now);
  if (config_.realtime)
    PublishRecorded(0);  // Zs[0]; then Zs[k+1] at slot k, as the agents publish Z[k+1]
  else
    PublishAhead(now);
}

std::optional<std::int64_t> SourceMachine::NextSlotNs() const {
  if (!ClockDue()) return std::nullopt;
  return slot_ns_ + published_ * dt_ns_;
}

void SourceMachine::OnClockTick(Time now) {
  if (!ClockDue()) return;
  PublishRecorded(published_ + 1);
  last_progress_ = now;
  if (phase_ != Phase::kFinishing) return;
  last_republish_ = now;  // the supervision starts now
  if (rule_)
    out_.Say("source: beta: " + std::to_string(next_window_) + " windows decided, " +
             std::to_string(rule_->schedule().size() - 1) + " switches, " + std::to_string(rule_->missing_windows()) +
             " windows kept for a missing summary, " + std::to_string(rule_->dropped_summaries()) +
             " summaries dropped");
}

void SourceMachine::PublishAhead(Time now) {
  if (!Started() || config_.realtime) return;
  const std::int64_t slowest = *std::min_element(progress_.begin(), progress_.end());
  const std::int64_t target = std::min(config_.steps, std::max<std::int64_t>(slowest, 0) + kLookahead);
  while (published_ < target) {
    PublishRecorded(published_ + 1);
    last_progress_ = now;
  }
}

void SourceMachine::Publish(std::int64_t k) {
  sample_.step = k;
  sample_.zs = config_.profile.At(k, config_.dt);
  for (size_t c = 0; c < config_.profile_more.size(); ++c) sample_.zs_more.values[c] = config_.profile_more[c].At(k, config_.dt);
  out_.sources.push_back(sample_);
}

void SourceMachine::PublishRecorded(std::int64_t k) {
  Publish(k);
  published_ = k;
  if (k >= config_.steps && phase_ == Phase::kStepping) phase_ = Phase::kFinishing;
  if (!config_.expect_monitor) return;
  if (record_.Add(k, sample_.zs)) out_.records.push_back(record_.Take());
  for (size_t c = 0; c < records_more_.size(); ++c)  // due at the same steps as x's
    if (records_more_[c].Add(k, sample_.zs_more.values[c])) out_.records.push_back(records_more_[c].Take());
}

void SourceMachine::Republish(Time now) {
  // A pinned agent may have lost a value: send the window again.
  if (config_.realtime && phase_ != Phase::kFinishing) return;
  if (now - last_progress_ <= kRepublishAfter || now - last_republish_ <= kRepublishAfter) return;
  const std::int64_t slowest = *std::min_element(progress_.begin(), progress_.end());
  for (std::int64_t k = std::max<std::int64_t>(slowest, 0); k <= published_; ++k) Publish(k);
  last_republish_ = now;
}

}  // namespace dsr::protocol
