// The agent machine from its creation to its first step: the start barrier, READY and GO, and
// for dsr-agent --resume the custody handshake and RESUME.
#include "dsr/protocol/agent_machine.hpp"

#include <algorithm>
#include <cmath>

#include "dsr/core/number_format.hpp"

namespace dsr::protocol {

namespace {

std::vector<int> NeighbourIds(const AgentRow& row) {
  std::vector<int> ids;
  for (const InLink& link : row.in) ids.push_back(link.from);
  return ids;
}

std::vector<int> HoldersOf(const AgentConfig& c) {
  std::vector<int> holders = c.listeners;
  if (c.pinned()) holders.push_back(0);
  return holders;
}

// The pause of the run that waits for `agent`, if any.
std::optional<Pause> PauseFor(const std::vector<Pause>& pauses, int agent) {
  for (const auto& pause : pauses)
    if (static_cast<int>(pause.agent) == agent) return pause;
  return std::nullopt;
}

bool WellFormed(const HeldState& h, std::int64_t steps) {
  const bool finite = std::isfinite(h.state.z) && std::isfinite(h.state.z_prev) && std::isfinite(h.state.v_prev) &&
                      std::all_of(h.values.begin(), h.values.end(), [](double v) { return std::isfinite(v); });
  return !h.any || (finite && h.state.k >= 0 && h.state.k <= steps && !h.values.empty() &&
                    h.first + static_cast<std::int64_t>(h.values.size()) - 1 == h.state.k);
}

}  // namespace

void AgentOutbox::Clear() {
  ClearCommon();
  states.clear();
  records.clear();
  custody.clear();
  report.reset();
  wake = false;
}

AgentConfig AgentConfig::For(const Scenario& scenario, int id, const std::vector<Scenario>& more) {
  AgentConfig c;
  c.id = id;
  c.agents = scenario.graph.size();
  c.steps = scenario.steps;
  c.dt = scenario.dt;
  c.row = scenario.graph.row(id);
  c.gains = scenario.gains;
  c.z0 = scenario.graph.initial()[static_cast<size_t>(id - 1)];
  for (const Scenario& component : more) c.z0_more.push_back(component.graph.initial()[static_cast<size_t>(id - 1)]);
  c.listeners = scenario.graph.Listeners(id);
  c.delivery = scenario.delivery;
  c.window = LockstepWindow(scenario.graph, id, scenario.delivery.MinDelay());
  c.adaptive_beta = scenario.adaptive_beta;
  return c;
}

AgentMachine::AgentMachine(AgentConfig config, Time created)
    : config_(std::move(config)),
      name_("agent " + std::to_string(config_.id)),
      created_(created),
      in_ids_(NeighbourIds(config_.row)),
      phase_since_(created),
      law_(config_.row, config_.gains, config_.z0),
      neighbours_(in_ids_, 0, config_.window, config_.steps, config_.dim()),
      source_({0}, 0, StepInbox::kUnbounded, config_.steps, config_.dim()),
      gathered_(in_ids_.size(), 0.0),
      inputs_(in_ids_.size() * static_cast<size_t>(config_.dim()), 0.0),
      zs_(static_cast<size_t>(config_.dim()), 0.0),
      record_(config_.run, static_cast<std::uint32_t>(config_.id), config_.steps,
              StaggeredFirstBatch(config_.id, config_.agents)),
      drops_(name_),
      silence_(in_ids_.size() + (config_.pinned() ? 1 : 0)),
      presence_(config_.timing.liveliness),
      latest_step_(in_ids_.size(), -1),
      latest_z_(in_ids_.size() * static_cast<size_t>(config_.dim()), 0.0),
      latest_zs_(static_cast<size_t>(config_.dim()), 0.0) {
  state_sample_.run = config_.run;
  state_sample_.agent = static_cast<std::uint32_t>(config_.id);
  if (config_.adaptive_beta) {
    window_staleness_.emplace(config_.adaptive_beta->window_steps);
    beta_schedule_ = {BetaSwitch{0, config_.gains.beta}};  // the start, until the source says more
  }
  const auto more = static_cast<std::uint32_t>(config_.z0_more.size());
  for (std::uint32_t c = 1; c <= more; ++c) {
    laws_more_.emplace_back(config_.row, config_.gains, config_.z0_more[c - 1]);
    records_more_.emplace_back(config_.run, static_cast<std::uint32_t>(config_.id), config_.steps,
                               StaggeredFirstBatch(config_.id, config_.agents), c);
  }
  state_sample_.z_more.count = state_sample_.z_prev_more.count = state_sample_.v_prev_more.count = more;
  report_.run = config_.run;
  report_.agent = static_cast<std::uint32_t>(config_.id);
  if (config_.dt > 0.0) updates_per_minute_ = std::max<std::int64_t>(1, std::llround(60.0 / config_.dt));
  if (config_.wait_on_fault) custody_.assign(in_ids_.size(), StateCustody(config_.id));
  if (!config_.delivery.Immediate()) {
    for (int sender : in_ids_)
      for (int c = 0; c < config_.dim(); ++c) delayed_.emplace_back(config_.delivery, config_.id, sender);
    for (int c = 0; c < config_.dim(); ++c) delayed_source_.emplace_back(config_.delivery, config_.id, 0);
    taken_.assign(inputs_.size(), 0.0);
  }
  if (config_.resume) holders_ = HoldersOf(config_);
}

void AgentMachine::OnTick(Time now, const AgentTick& tick) {
  last_event_ = now;
  if (first_tick_) {  // the waits count from the first look, as the adapter starts them
    first_tick_ = false;
    phase_since_ = now;
  }
  switch (phase_) {
    case Phase::kMatching:
      return Match(now, tick);
    case Phase::kAwaitingGo:
      return AwaitGo(now, tick);
    case Phase::kAwaitingCustody:
      return AwaitCustody(now, tick);
    case Phase::kAwaitingResume:
      return AwaitResume(now, tick);
    case Phase::kStepping:
    case Phase::kFinished:
      FollowBeta(now, tick.control);
      return Supervise(now, tick);
    case Phase::kStopped:
      return;
  }
}

Duration AgentMachine::LookAgainWithin() const {
  const bool starting = phase_ == Phase::kMatching || phase_ == Phase::kAwaitingGo;
  if (starting) return kStartLookEvery;
  const Time due = std::max(last_progress_, last_republish_) +
                   (wait_since_progress_ == last_progress_ ? republish_wait_ : config_.timing.republish_after);
  // Stepping, the samples wake the machine and a stop signal wakes the main thread: the look of
  // its own is for the monitor's presence and the peers' silence, each judged over a liveliness.
  // A look every 200 ms (a quarter of the default liveliness) was 0.8-1.0 us of each agent-step
  // of grid:20x20 on the 2-core VM, where the step itself costs 30.
  const Duration look = std::min(due - last_event_, config_.timing.liveliness);
  return std::max<Duration>(look, milliseconds(1));
}

bool AgentMachine::StartInterrupted(const AgentTick& tick, bool refusable) {
  if (tick.stop_signal != 0) {
    End(Stop::Signal(tick.stop_signal));
  } else if (refusable && tick.control.refused) {
    // Before any step, and without an ABORT: the run belongs to the process that holds the id.
    End(Stop::Quietly(ExitStatus::kBadInput, name_ + ": refusing to run: " + *tick.control.refused));
  } else if (tick.control.abort) {
    End(Stop::Quietly(ExitStatus::kFailed, name_ + ": run aborted: " + *tick.control.abort));
  }
  return phase_ == Phase::kStopped;
}

// Matches only grow while this agent's part of a start is healthy; none for start_stall means the
// peers it still lacks are not coming (dead, or never started), and the source's ABORT cannot
// reach an agent that has not matched its control topic.
bool AgentMachine::StartProgressing(Time now, const AgentMatches& m) {
  std::int64_t progress = (m.control ? 1 : 0) + m.state_readers + std::max(m.record_readers, 0) +
                          std::max(m.beat_writers, 0) + std::max(m.report_readers, 0) +
                          std::max(m.source_writers, 0) + m.participants_known;
  for (int writers : m.neighbour_writers) progress += writers;
  return start_watch_.Moving(now, progress, config_.timing.start_stall);
}

void AgentMachine::Match(Time now, const AgentTick& tick) {
  const bool matched = BarrierMatched(tick.matches);
  if (!matched && !tick.control.abort && tick.stop_signal == 0) {
    const bool progressing = StartProgressing(now, tick.matches);
    const bool timed_out = now - phase_since_ > config_.timing.ready_timeout;
    if (timed_out || !progressing)
      End(Stop::Quietly(ExitStatus::kFailed,
                        name_ + ": start barrier not reached" +
                            (timed_out ? std::string()
                                         : " (nothing matched for " +
                                               FormatShort(SecondsOf(config_.timing.start_stall)) + " s)") +
                            ": missing" + BarrierMissing(tick.matches) + " (knows " +
                            std::to_string(tick.matches.participants_known) + " other participants)"));
    return;
  }
  // An ABORT of a start that never matched here: what this agent itself was missing says who did
  // not discover whom.
  if (!matched && tick.control.abort && tick.stop_signal == 0) {
    std::string missing = BarrierMissing(tick.matches);
    missing.pop_back();  // its last ';'
    return End(Stop::Quietly(ExitStatus::kFailed,
                             name_ + ": run aborted: " + *tick.control.abort + "; " + name_ + " was missing" + missing));
  }
  if (StartInterrupted(tick, false)) return;
  out_.Say(name_ + ": endpoints matched " + FormatShort(SecondsOf(now - created_)) + " s after start, wall clock " +
           FormatExact(tick.wall_s));
  if (!config_.resume) return EnterReady(now, Phase::kAwaitingGo);
  if (holders_.empty())
    return End(Stop::Quietly(ExitStatus::kBadInput, name_ + ": cannot resume: no process listens to agent " + std::to_string(config_.id) +
                    ", so none holds its state"));
  phase_ = Phase::kAwaitingCustody;
  phase_since_ = now;
}

bool AgentMachine::BarrierMatched(const AgentMatches& m) const {
  if (!m.control || m.state_readers < static_cast<int>(config_.listeners.size()) + (config_.pinned() ? 1 : 0))
    return false;
  if (m.record_readers == 0 || m.beat_writers == 0 || m.report_readers == 0) return false;
  // Per receiver, the one reader has a writer per in-neighbour.
  const int writers_each = config_.per_receiver ? static_cast<int>(in_ids_.size()) : 1;
  for (int writers : m.neighbour_writers)
    if (writers < writers_each) return false;
  return m.source_writers != 0;
}

std::string AgentMachine::BarrierMissing(const AgentMatches& m) const {
  std::string missing;
  const int listeners = static_cast<int>(config_.listeners.size()) + (config_.pinned() ? 1 : 0);
  if (m.state_readers < listeners) missing += " " + std::to_string(listeners - m.state_readers) + " state reader(s);";
  if (m.record_readers == 0) missing += " the monitor;";
  if (m.beat_writers == 0) missing += " the monitor's heartbeat;";
  if (!m.control) missing += " the source's control topics;";
  if (config_.per_receiver) {
    const int in = static_cast<int>(in_ids_.size());
    if (!m.neighbour_writers.empty() && m.neighbour_writers[0] < in)
      missing += " " + std::to_string(in - m.neighbour_writers[0]) + " in-neighbour(s) on inbox in agent-" +
                 std::to_string(config_.id) + ";";
  } else {
    for (size_t lane = 0; lane < m.neighbour_writers.size(); ++lane)
      if (m.neighbour_writers[lane] < 1) missing += " agent " + std::to_string(in_ids_[lane]) + ";";
  }
  if (m.source_writers == 0) missing += " the source;";
  return missing;
}

void AgentMachine::EnterReady(Time now, Phase next) {
  ControlOut ready;
  ready.kind = ControlOut::Kind::kReady;
  out_.Send(ready);
  phase_ = next;
  phase_since_ = now;
}

void AgentMachine::AwaitGo(Time now, const AgentTick& tick) {
  if (!tick.control.go && !tick.control.refused && !tick.control.abort && tick.stop_signal == 0) {
    if (now - phase_since_ > config_.timing.ready_timeout)
      End(Stop::Quietly(ExitStatus::kFailed, name_ + ": no GO from the source after the start barrier"));
    // The source's control topics unmatched after they had matched: it left (an ABORT that did
    // not reach this agent, or a crash), and no GO will come.
    else if (!tick.matches.control)
      End(Stop::Quietly(ExitStatus::kFailed, name_ + ": the source left before GO (its control topics unmatched)"));
    return;
  }
  if (StartInterrupted(tick, true)) return;
  out_.Say(name_ + ": GO " + FormatShort(SecondsOf(now - created_)) + " s after start, wall clock " +
           FormatExact(tick.wall_s));
  StartStepping(now);
  PublishState();  // Z[0]
  Advance(now);
}

void AgentMachine::AwaitCustody(Time now, const AgentTick& tick) {
  const auto pause = PauseFor(tick.control.pauses, config_.id);
  const auto has_custody = [&](int holder) {
    const auto held = custody_received_.find(holder);
    return held != custody_received_.end() && pause && held->second.pause == pause->number;
  };
  const bool complete = pause && std::all_of(holders_.begin(), holders_.end(), has_custody);
  const bool timed_out = now - phase_since_ > config_.timing.ready_timeout;
  if (!complete && !timed_out && !tick.control.abort && tick.stop_signal == 0) return;
  if (StartInterrupted(tick, false)) return;
  const std::string waited = FormatShort(SecondsOf(config_.timing.ready_timeout)) + " s";
  const std::string cannot = name_ + ": cannot resume: ";
  if (!pause)
    return End(Stop::Quietly(ExitStatus::kBadInput, cannot + "run " + config_.run_id + " is not paused for agent " + std::to_string(config_.id) +
                    " after " + waited + " (its processes need --on-fault wait, and the loss must be detected first)"));
  std::string missing;
  for (int holder : holders_)
    if (!has_custody(holder)) missing += (missing.empty() ? "" : ", ") + PeerLabel(holder);
  if (!missing.empty())
    return End(Stop::Quietly(ExitStatus::kFailed, cannot + "no state of agent " + std::to_string(config_.id) + " from " + missing + " after " + waited));
  if (const std::string why = AdoptCustody(now, pause->number); !why.empty())
    return End(Stop::Quietly(ExitStatus::kFailed, cannot + why));
  resume_pause_ = pause;
  EnterReady(now, Phase::kAwaitingResume);
}

void AgentMachine::AwaitResume(Time now, const AgentTick& tick) {
  if (!tick.control.resumed && !tick.control.refused && !tick.control.abort && tick.stop_signal == 0) {
    if (now - phase_since_ > config_.timing.ready_timeout)
      End(Stop::Quietly(ExitStatus::kFailed, name_ + ": no RESUME from the source after " + FormatShort(SecondsOf(config_.timing.ready_timeout)) +
               " s"));
    return;
  }
  if (StartInterrupted(tick, true)) return;
  out_.Say(name_ + ": resumed at step " + std::to_string(law_.state().k) + " (pause " +
           std::to_string(resume_pause_->number) + "), " + FormatShort(SecondsOf(now - created_)) +
           " s after start");
  StartStepping(now);
  PublishResumed();
  SendLostSummaries(std::max(beta_decided_through_, tick.control.beta_decided_through));
  Advance(now);
}

void AgentMachine::StartStepping(Time now) {
  presence_.Start(now);
  phase_ = Phase::kStepping;
  phase_since_ = now;
  last_progress_ = now;
  last_republish_ = now;
  republish_wait_ = config_.timing.republish_after;
  wait_since_progress_ = now;
  last_watch_ = now;
  silence_.Restart(now);
}

void AgentMachine::OnCustody(const CustodyMsg& c) {
  if (c.run != config_.run || static_cast<int>(c.agent) != config_.id) return;
  const int holder = c.held.holder;
  if (std::find(holders_.begin(), holders_.end(), holder) == holders_.end()) return;
  const auto held = custody_received_.find(holder);
  if (held == custody_received_.end() || c.pause >= held->second.pause) custody_received_[holder] = c;
}

std::string AgentMachine::AdoptCustody(Time now, std::uint32_t pause) {
  std::vector<HeldState> held;
  for (int holder : holders_) {
    const HeldState& h = custody_received_.at(holder).held;
    if (!WellFormed(h, config_.steps))
      return PeerLabel(holder) + " sent a malformed state of agent " + std::to_string(config_.id) + " (pause " +
             std::to_string(pause) + ")";
    held.push_back(h);
  }
  std::string error;
  auto point = ChooseResumePoint(held, error);
  if (!point) return "the listeners of agent " + std::to_string(config_.id) + " disagree: " + error;
  if (point->state.k >= 0) {
    law_ = DsrAgentLaw(config_.row, config_.gains, point->state);
    neighbours_ = StepInbox(in_ids_, point->state.k, config_.window, config_.steps, config_.dim());
    source_ = StepInbox({0}, point->state.k, StepInbox::kUnbounded, config_.steps);
    out_.Say(name_ + ": resuming from step " + std::to_string(point->state.k) + " as " +
             PeerLabel(point->from_holder) + " holds it (Z[" + std::to_string(point->first) + ".." +
             std::to_string(point->state.k) + "] for the record), " + FormatShort(SecondsOf(now - created_)) + " s after start");
  } else {
    out_.Say(name_ + ": resuming from step 0: no listener holds a state of it");
  }
  resume_point_ = std::move(point);
  return "";
}

// --beta adaptive: the summaries of the windows that ended before the resume step and that the
// source has not decided may have died with the lost process, and lockstep waits for every one.
// This process did not count them: it says so with an empty summary, which the source drops,
// keeping the beta (as for its own first window, which starts late), unless the lost process's
// came first.
void AgentMachine::SendLostSummaries(std::int64_t decided_through) {
  if (!config_.adaptive_beta || !resume_point_) return;
  const std::int64_t window_steps = config_.adaptive_beta->window_steps;
  const std::int64_t ended_before = law_.state().k / window_steps;  // windows 0..ended_before-1
  StalenessCounts none;
  none.steps.assign(static_cast<size_t>(none.cap), 0);
  for (std::int64_t w = std::max<std::int64_t>(decided_through + 1, 0); w < ended_before; ++w) SendSummary(w, none);
}

void AgentMachine::PublishResumed() {
  if (!resume_point_ || resume_point_->state.k < 0) return PublishState();  // Z[0], as at GO
  const DsrState& st = law_.state();
  state_sample_.step = st.k;
  state_sample_.z = st.z;
  state_sample_.z_prev = st.z_prev;
  state_sample_.v_prev = st.v_prev;
  out_.states.push_back(state_sample_);
  if (!config_.expect_monitor) return;
  // The monitor lost the batch that died with the process: send what the listeners kept. It
  // takes the steps it lacks and checks the others against what it has.
  const std::vector<double>& values = resume_point_->values;
  for (size_t begin = 0; begin < values.size(); begin += kRecordBatch) {
    const size_t end = std::min(values.size(), begin + kRecordBatch);
    RecordMsg batch = record_.Blank();
    batch.first_step = resume_point_->first + static_cast<std::int64_t>(begin);
    batch.values.assign(values.begin() + static_cast<std::ptrdiff_t>(begin),
                        values.begin() + static_cast<std::ptrdiff_t>(end));
    out_.records.push_back(std::move(batch));
  }
}

}  // namespace dsr::protocol
