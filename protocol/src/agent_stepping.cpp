// The agent machine's hot path: a neighbour's or the source's sample checked, stored, and the law
// stepped as soon as a step's inputs are complete (lockstep), or kept as the newest input for the
// clock (real time).
#include <algorithm>
#include <cmath>

#include "dsr/core/number_format.hpp"
#include "dsr/protocol/agent_machine.hpp"

namespace dsr::protocol {

namespace {

// A sample whose component count is not the run's is not of this run's kind: refused whole (as
// not finite: garbage), before anything of it is stored.
StepInbox::Offer PutState(StepInbox& inbox, const StateMsg& s) {
  const auto more = static_cast<size_t>(inbox.width() - 1);
  if (more == 0 && s.z_more.count == 0) return inbox.Put(static_cast<int>(s.agent), s.step, s.z, s.z_prev);
  if (s.z_more.count != more || s.z_prev_more.count != more) return StepInbox::Offer::kNotFinite;
  std::array<double, 1 + kMaxMoreComponents> z{}, z_prev{};
  z[0] = s.z;
  z_prev[0] = s.z_prev;
  std::copy_n(s.z_more.values.begin(), more, z.begin() + 1);
  std::copy_n(s.z_prev_more.values.begin(), more, z_prev.begin() + 1);
  return inbox.Put(static_cast<int>(s.agent), s.step, z.data(), z_prev.data());
}

StepInbox::Offer PutSource(StepInbox& inbox, const SourceMsg& s) {
  const auto more = static_cast<size_t>(inbox.width() - 1);
  if (more == 0 && s.zs_more.count == 0) return inbox.Put(0, s.step, s.zs);
  if (s.zs_more.count != more) return StepInbox::Offer::kNotFinite;
  std::array<double, 1 + kMaxMoreComponents> zs{};
  zs[0] = s.zs;
  std::copy_n(s.zs_more.values.begin(), more, zs.begin() + 1);
  return inbox.Put(0, s.step, zs.data(), nullptr);
}

// Real time: a sample is stored only whole, every component finite and as many as the run's
// (one of another kind is garbage, refused as not finite, as PutState refuses it).
bool FiniteOfWidth(const StateMsg& s, int dim) {
  const auto more = static_cast<size_t>(dim - 1);
  if (s.z_more.count != more || !std::isfinite(s.z)) return false;
  return std::all_of(s.z_more.values.begin(), s.z_more.values.begin() + static_cast<std::ptrdiff_t>(more),
                     [](double v) { return std::isfinite(v); });
}

bool FiniteOfWidth(const SourceMsg& s, int dim) {
  const auto more = static_cast<size_t>(dim - 1);
  if (s.zs_more.count != more || !std::isfinite(s.zs)) return false;
  return std::all_of(s.zs_more.values.begin(), s.zs_more.values.begin() + static_cast<std::ptrdiff_t>(more),
                     [](double v) { return std::isfinite(v); });
}

}  // namespace

void AgentMachine::OnInbox(Time now, const StateMsg& s) {
  for (size_t lane = 0; lane < in_ids_.size(); ++lane)
    if (in_ids_[lane] == static_cast<int>(s.agent)) return OnState(now, in_ids_[lane], lane, s);
  drops_.Drop(DropLedger::kUnknownSender,
              PeerLabel(static_cast<int>(s.agent)) + " on inbox in agent-" + std::to_string(config_.id), s.step, out_);
}

void AgentMachine::OnState(Time now, int topic_agent, size_t lane, const StateMsg& s) {
  if (s.run != config_.run)  // a run on the same domain, or garbage
    return drops_.Drop(DropLedger::kOtherRun, "state/" + std::to_string(topic_agent), s.step, out_);
  if (static_cast<int>(s.agent) != topic_agent)  // only agent J writes state/J
    return drops_.Drop(DropLedger::kWrongTopic,
                       "agent " + std::to_string(s.agent) + " on state/" + std::to_string(topic_agent), s.step, out_);
  if (s.step == kLeavingStep)  // a neighbour stopping after a fault says so before it goes
    return Lost("agent " + std::to_string(s.agent), "left the run");
  if (config_.resume && !resume_point_) return;  // the step to start from is not known yet
  if (config_.realtime) {
    if (!FiniteOfWidth(s, config_.dim()))
      return drops_.Drop(DropLedger::kNotFinite, PeerLabel(topic_agent), s.step, out_);
    if (s.step > config_.steps)
      return drops_.Drop(DropLedger::kTooFarAhead, PeerLabel(topic_agent), s.step, out_);
    Heard(topic_agent, lane, now);
    return StoreRealTime(lane, s);
  }
  if (drops_.Offer(PutState(neighbours_, s), topic_agent, s.step, out_)) {
    Heard(topic_agent, lane, now);  // a bad sample is no sign of life
    if (!custody_.empty()) custody_[lane].Hold(s.step, s.z, s.z_prev, s.v_prev);
  }
  Advance(now);
}

void AgentMachine::StoreRealTime(size_t lane, const StateMsg& s) {
  if (s.step <= latest_step_[lane]) return;  // keep the newest state of each neighbour
  latest_step_[lane] = s.step;
  // Every component of the one sample: a sample's components arrive together, so the clock
  // steps each component with the same step's inputs.
  const auto dim = static_cast<size_t>(config_.dim());
  latest_z_[lane * dim] = s.z;
  for (size_t c = 1; c < dim; ++c) latest_z_[lane * dim + c] = s.z_more.values[c - 1];
}

void AgentMachine::OnSource(Time now, const SourceMsg& s) {
  if (s.run != config_.run) return drops_.Drop(DropLedger::kOtherRun, "source", s.step, out_);
  if (s.step == kLeavingStep) return Lost("the source", "left the run");
  if (config_.realtime) {
    if (!FiniteOfWidth(s, config_.dim())) return drops_.Drop(DropLedger::kNotFinite, "the source", s.step, out_);
    if (s.step > config_.steps) return drops_.Drop(DropLedger::kTooFarAhead, "the source", s.step, out_);
    Heard(0, in_ids_.size(), now);
    if (s.step > latest_zs_step_) {
      latest_zs_step_ = s.step;
      latest_zs_[0] = s.zs;
      for (size_t c = 1; c < latest_zs_.size(); ++c) latest_zs_[c] = s.zs_more.values[c - 1];
    }
    return;
  }
  if (config_.resume && !resume_point_) return;  // the step to start from is not known yet
  if (drops_.Offer(PutSource(source_, s), 0, s.step, out_)) Heard(0, in_ids_.size(), now);
  Advance(now);
}

void AgentMachine::OnNeighbourWritersGone(int agent) { LostAgent(agent, "left the run"); }

void AgentMachine::OnSourceWritersGone() { Lost("the source", "left the run"); }

void AgentMachine::Heard(int sender, size_t lane, Time now) {
  // Reported lost, yet here it is (a stall of the whole machine looks like a loss): say so, and
  // the source ends the pause.
  if (!lost_agents_.empty() && lost_agents_.count(sender)) heard_again_.insert(sender);
  silence_.Heard(lane, now);
}

void AgentMachine::Advance(Time now) {
  if (phase_ != Phase::kStepping || config_.realtime) return;
  if (!delayed_source_.empty()) return AdvanceDelayed(now);
  const bool pinned = config_.pinned();
  while (law_.state().k < config_.steps && neighbours_.Complete() && (!pinned || source_.Complete()) &&
         BetaKnownFor(law_.state().k)) {
    const std::int64_t k = law_.state().k;
    neighbours_.Take(inputs_.data());
    std::fill(zs_.begin(), zs_.end(), 0.0);
    if (pinned) source_.Take(zs_.data());
    if (config_.adaptive_beta) {
      SteerBeta(k);
      for (size_t lane = 0; lane < gathered_.size(); ++lane) CountWindow(k, k);  // lockstep: every input of step k
      if (pinned) CountWindow(k, k);
    }
    StepComponents(inputs_.data(), zs_.data());
    if (config_.adaptive_beta) SummariseWindow(k);
    PublishState();
    last_progress_ = now;
  }
}

// Under a delivery model step k needs the inputs through k - MinDelay only: the inboxes are taken
// that far, in step order, into the delay lines, which give what had arrived by step k.
void AgentMachine::AdvanceDelayed(Time now) {
  const bool pinned = config_.pinned();
  const auto dim = static_cast<size_t>(config_.dim());
  while (law_.state().k < config_.steps) {
    DelayLine& source = delayed_source_.front();
    const std::int64_t k = law_.state().k;
    const std::int64_t needed = source.NeededThrough(k);
    while (neighbours_.next_step() <= needed && neighbours_.Complete()) {
      const std::int64_t step = neighbours_.next_step();
      neighbours_.Take(taken_.data());
      for (size_t line = 0; line < delayed_.size(); ++line) delayed_[line].Push(step, taken_[line]);
    }
    while (pinned && source_.next_step() <= needed && source_.Complete()) {
      const std::int64_t step = source_.next_step();
      source_.Take(zs_.data());
      for (size_t c = 0; c < dim; ++c) delayed_source_[c].Push(step, zs_[c]);
    }
    if (neighbours_.next_step() <= needed || (pinned && source_.next_step() <= needed)) return;
    if (!BetaKnownFor(k)) return;
    for (size_t line = 0; line < delayed_.size(); ++line) inputs_[line] = delayed_[line].At(k);
    for (size_t c = 0; c < dim; ++c) zs_[c] = pinned ? delayed_source_[c].At(k) : 0.0;
    if (config_.adaptive_beta) {
      SteerBeta(k);
      // As dsr-sim counts: the step each neighbour's delay line gave (its first component's:
      // a sample's components arrive together), the source's when pinned.
      for (size_t line = 0; line < delayed_.size(); line += dim) CountWindow(k, delayed_[line].held_step());
      if (pinned) CountWindow(k, source.held_step());
    }
    StepComponents(inputs_.data(), zs_.data());
    if (config_.adaptive_beta) SummariseWindow(k);
    PublishState();
    last_progress_ = now;
  }
}

bool AgentMachine::BetaKnownFor(std::int64_t k) const {
  if (!config_.adaptive_beta) return true;
  // Window w's switch takes effect at (w + 1) W + lead: update k needs every window w with
  // (w + 1) W + lead <= k decided, whatever the control topics' timing (lockstep's bits).
  const std::int64_t w = config_.adaptive_beta->window_steps, lead = config_.adaptive_beta->lead_steps;
  if (k - lead < w) return true;
  return beta_decided_through_ >= (k - lead) / w - 1;
}

void AgentMachine::SteerBeta(std::int64_t k) {
  while (beta_next_ < beta_schedule_.size() && beta_schedule_[beta_next_].from_step <= k) {
    const BetaSwitch& next = beta_schedule_[beta_next_++];
    // Real time only (lockstep waits for the verdict): the announcement came after its step. Set
    // at once, counted and said.
    if (next.from_step < k) {
      ++beta_late_;
      out_.Warn(name_ + ": beta " + FormatShort(next.beta) + " announced for step " + std::to_string(next.from_step) +
                " reached it at step " + std::to_string(k));
    }
    if (next.window >= 0) beta_applied_.push_back({next.from_step, next.beta, k});
    law_.set_beta(next.beta);
    for (DsrAgentLaw& more : laws_more_) more.set_beta(next.beta);  // one beta for every component
  }
}

void AgentMachine::SummariseWindow(std::int64_t k) {
  if (!window_staleness_) return;
  const std::optional<StalenessCounts> done = window_staleness_->Done(k);
  if (done) SendSummary(k / config_.adaptive_beta->window_steps, *done);
}

void AgentMachine::SendSummary(std::int64_t window, const StalenessCounts& counts) {
  ControlOut summary;
  summary.kind = ControlOut::Kind::kSummary;
  summary.step = window;
  summary.words = PackSummary(counts);
  out_.Send(std::move(summary));
  out_.wake = true;  // the source waits for every agent's summary before it decides
}

void AgentMachine::FollowBeta(Time now, const ControlView& control) {
  OnBetaVerdict(now, control.beta_decided_through, control.beta_schedule_words);
}

void AgentMachine::OnBetaVerdict(Time now, std::int64_t decided_through, const std::vector<std::uint64_t>& words) {
  if (!config_.adaptive_beta || decided_through <= beta_decided_through_) return;
  const std::optional<BetaSchedule> schedule = UnpackSchedule(words);
  if (!schedule || schedule->size() < beta_schedule_.size()) {
    out_.Warn(name_ + ": a malformed beta schedule from the source for window " + std::to_string(decided_through) +
              ": ignored");
    return;
  }
  beta_schedule_ = *schedule;
  beta_decided_through_ = decided_through;
  Advance(now);  // an update may have waited for this verdict
}

void AgentMachine::StepComponents(const double* inputs, const double* zs) {
  const auto dim = static_cast<size_t>(config_.dim());
  for (size_t c = 0; c < dim; ++c) {
    for (size_t lane = 0; lane < gathered_.size(); ++lane) gathered_[lane] = inputs[lane * dim + c];
    (c == 0 ? law_ : laws_more_[c - 1]).Step(gathered_.data(), zs[c]);
  }
}

void AgentMachine::PublishState() {
  RecordState();
  out_.states.push_back(state_sample_);
}

void AgentMachine::RecordState() {
  const DsrState& st = law_.state();
  state_sample_.step = st.k;
  state_sample_.z = st.z;
  state_sample_.z_prev = st.z_prev;
  state_sample_.v_prev = st.v_prev;
  for (size_t c = 0; c < laws_more_.size(); ++c) {
    const DsrState& more = laws_more_[c].state();
    state_sample_.z_more.values[c] = more.z;
    state_sample_.z_prev_more.values[c] = more.z_prev;
    state_sample_.v_prev_more.values[c] = more.v_prev;
  }
  if (!config_.expect_monitor) return;
  if (record_.Add(st.k, st.z)) out_.records.push_back(record_.Take());
  // The components' batches fill in step with x's: due at the same steps.
  for (size_t c = 0; c < laws_more_.size(); ++c)
    if (records_more_[c].Add(st.k, laws_more_[c].state().z)) out_.records.push_back(records_more_[c].Take());
}

void AgentMachine::OnClockTick(Time now, bool late) {
  if (late) ++report_.late;
  const std::int64_t k = law_.state().k;
  CountStaleness(k);
  if (config_.adaptive_beta) {
    SteerBeta(k);
    // The newest input held of each in-neighbour and of the source, as the histogram counts
    // them (nothing yet: older than Z[0]). Not those of a late update: the clock itself was
    // late, a stall of this machine (after one, the catching-up updates hold inputs tens of steps
    // old), not a delay of the network, which leaves the clock on time.
    if (late) {
      ++late_uncounted_;
    } else {
      for (std::int64_t step : latest_step_) CountWindow(k, step);
      if (config_.pinned()) CountWindow(k, latest_zs_step_);
    }
  }
  StepComponents(latest_z_.data(), latest_zs_.data());
  if (config_.adaptive_beta) SummariseWindow(k);
  ++report_.updates;
  PublishState();
  last_progress_ = now;
  if (report_.updates % updates_per_minute_ != 0) return;
  out_.Say(name_ + ": real time: minute " + std::to_string(report_.updates / updates_per_minute_) + ": " +
           std::to_string(report_.late - late_before_minute_) + " of " + std::to_string(updates_per_minute_) +
           " updates late");
  late_before_minute_ = report_.late;
}

void AgentMachine::CountStaleness(std::int64_t k) {
  for (std::int64_t step : latest_step_) {
    const std::int64_t stale = step < 0 ? k + 1 : k - step;  // nothing yet: older than Z[0]
    report_.stale_sum += stale;
    report_.stale_max = std::max(report_.stale_max, stale);
    ++report_.stale_inputs;
    ++report_.stale_counts[StalenessHistogram::BucketOf(stale)];
    if (stale == 0) ++report_.fresh_inputs;
  }
}

void AgentMachine::OnClockDone() {
  if (config_.expect_monitor) out_.report = report_;
  const double late_percent = 100.0 * static_cast<double>(report_.late) / static_cast<double>(config_.steps);
  const double mean = static_cast<double>(report_.stale_sum) /
                      static_cast<double>(std::max<std::int64_t>(report_.stale_inputs, 1));
  out_.Say(name_ + ": real time: " + std::to_string(report_.late) + " of " + std::to_string(config_.steps) +
           " updates late (" + FormatShort(late_percent) + "%), mean input staleness " + FormatShort(mean) +
           " steps, max " + std::to_string(report_.stale_max));
  if (!config_.adaptive_beta) return;
  // What the law ran: each switch's step and beta (17 digits, as the monitor's schedule has
  // them), and the update it was set at when that was later.
  std::string applied;
  for (const AppliedBeta& a : beta_applied_) {
    applied += " " + std::to_string(a.from_step) + "=" + FormatExact(a.beta);
    if (a.at_update != a.from_step) applied += "@" + std::to_string(a.at_update);
  }
  out_.Say(name_ + ": beta schedule applied:" + (applied.empty() ? " none" : applied) + " (" +
           std::to_string(beta_late_) + " late; the inputs of " + std::to_string(late_uncounted_) +
           " late updates not counted)");
}

}  // namespace dsr::protocol
