#include "agent_node.hpp"

#include "dsr/core/number_format.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

namespace dsr {

namespace {

std::vector<int> NeighbourIds(const AgentRow& row) {
  std::vector<int> ids;
  for (const InLink& link : row.in) ids.push_back(link.from);
  return ids;
}

// Why a sample was dropped: the inbox's refusals, then what the agent checks before the inbox.
enum Drop { kConflict, kTooFarAhead, kNotFinite, kUnknownSender, kOtherRun, kWrongTopic, kDropReasons };
const char* const kDropWhat[kDropReasons] = {"a conflicting value", "a step too far ahead", "a non-finite value",
                                             "an unexpected sender", "a sample of another run",
                                             "a sample naming another agent"};
const char* const kDropCounted[kDropReasons] = {"conflicting", "too far ahead", "not finite",
                                                "unexpected sender", "of another run",
                                                "naming another agent than its topic"};
// Who sent a sample, for messages only: built on the rare paths that report, never per sample.
std::string PeerLabel(int sender) { return sender == 0 ? "the source" : "agent " + std::to_string(sender); }

constexpr size_t kRecordBatch = 64;  // values per Record sample (the IDL bound)
constexpr auto kRepublishAfter = std::chrono::milliseconds(20);

}  // namespace

AgentNode::AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
                     node::Clock::time_point created, bool resume)
    : name_("agent " + std::to_string(id)),
      id_(id),
      created_(created),
      steps_(scenario.steps),
      dt_(scenario.dt),
      options_(options),
      pinned_(scenario.graph.row(id).source_weight != 0.0),
      listeners_(static_cast<int>(scenario.graph.Listeners(id).size()) + (pinned_ ? 1 : 0)),
      resuming_(resume),
      window_(LockstepWindow(scenario.graph, id)),
      in_ids_(NeighbourIds(scenario.graph.row(id))),
      // The first record batch is shorter by the agent's share of the batch, so the agents'
      // record writes are spread over the steps instead of all falling on every 64th one. Real
      // time, grid:5x5, dt = 0.75 ms: that step had 83 late updates, the others 20 on average.
      record_batch_(kRecordBatch - static_cast<size_t>(id - 1) * kRecordBatch /
                                       static_cast<size_t>(scenario.graph.size())),
      participant_(dds::WithParticipantId(options.dds, id), "dsr-agent-" + std::to_string(id)),
      control_(participant_, dds::Role::kAgent, static_cast<std::uint32_t>(id),
               node::RunFingerprint(scenario, options), false),
      law_(scenario.graph.row(id), scenario.gains,
           scenario.graph.initial()[static_cast<size_t>(id - 1)]),
      neighbours_(NeighbourIds(scenario.graph.row(id)), 0, window_, scenario.steps),
      source_({0}, 0, StepInbox::kUnbounded, scenario.steps),
      gathered_(scenario.graph.row(id).in.size(), 0.0),
      latest_step_(scenario.graph.row(id).in.size(), -1) {
  const AgentRow& row = law_.row();
  std::vector<std::string> out_topics{"state/" + std::to_string(id)};
  if (options.per_receiver) {
    out_topics.clear();
    for (int listener : scenario.graph.Listeners(id)) out_topics.push_back("inbox/" + std::to_string(listener));
    if (pinned_) out_topics.push_back("inbox/source");
  }
  state_writer_ = std::make_unique<dds::FanOutWriter<dsr_msgs::AgentStatePubSubType>>(
      participant_, out_topics, dds::StreamWriterQos(options.stream));
  if (options.expect_monitor) {
    record_writer_ = std::make_unique<dds::Writer<dsr_msgs::RecordPubSubType>>(
        participant_, "record", dds::RecordWriterQos());
    monitor_ = std::make_unique<node::MonitorWatch>(participant_, options.stream.liveliness_s);
  }
  CreateNeighbourReaders(row);
  if (options.wait_on_fault)
    custody_.assign(row.in.size(), StateCustody(id));
  if (resume) {
    for (int listener : scenario.graph.Listeners(id)) holders_.push_back(listener);
    if (pinned_) holders_.push_back(0);
    custody_reader_ = std::make_unique<dds::Reader<dsr_msgs::CustodyPubSubType>>(
        participant_, "custody", dds::ControlReaderQos(), [this](const dsr_msgs::Custody& c) { OnCustody(c); });
    control_.ResumeAs();
  }
  if (pinned_)
    source_reader_ = std::make_unique<dds::Reader<dsr_msgs::SourceValuePubSubType>>(
        participant_, "source", dds::StreamReaderQos(options.stream),
        [this](const dsr_msgs::SourceValue& s) { OnSource(s); },
        [this](int remaining) {
          if (remaining == 0) OnLeft("the source");
        });
  if (options.realtime && options.expect_monitor)
    report_writer_ = std::make_unique<dds::Writer<dsr_msgs::AgentReportPubSubType>>(
        participant_, "report", dds::ControlWriterQos());
  report_.run_id(participant_.run_hash());
  report_.agent(static_cast<std::uint32_t>(id));
  state_sample_.run_id(participant_.run_hash());
  state_sample_.agent(static_cast<std::uint32_t>(id));
  record_.run_id(participant_.run_hash());
  record_.agent(static_cast<std::uint32_t>(id));
}

void AgentNode::CreateNeighbourReaders(const AgentRow& row) {
  if (options_.per_receiver) {
    // One reader for all in-neighbours: one receive thread takes a step's samples in a burst,
    // where a reader per neighbour woke one thread per sample. A neighbour leaving is then not
    // told apart by its writer going: its silence or its "leaving" sample names it.
    if (!row.in.empty())
      neighbour_readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::AgentStatePubSubType>>(
          participant_, "inbox/" + std::to_string(id_), dds::StreamReaderQos(options_.stream),
          [this](const dsr_msgs::AgentState& s) { OnInbox(s); }));
    return;
  }
  for (size_t m = 0; m < row.in.size(); ++m)
    neighbour_readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::AgentStatePubSubType>>(
        participant_, "state/" + std::to_string(row.in[m].from), dds::StreamReaderQos(options_.stream),
        [this, from = row.in[m].from, m](const dsr_msgs::AgentState& s) { OnNeighbourState(from, m, s); },
        [this, from = row.in[m].from](int remaining) {
          // Another writer on its topic going (a refused duplicate, a probe) is no loss.
          if (remaining > 0) return;
          {
            std::lock_guard<node::PiMutex> lock(mutex_);
            LostAgentLocked(from, "left the run");
          }
          participant_.signal().Notify();
        }));
}

void AgentNode::OnInbox(const dsr_msgs::AgentState& s) {
  for (size_t m = 0; m < in_ids_.size(); ++m)
    if (in_ids_[m] == static_cast<int>(s.agent())) return OnNeighbourState(in_ids_[m], m, s);
  std::lock_guard<node::PiMutex> lock(mutex_);
  NoteDropLocked(kUnknownSender, PeerLabel(static_cast<int>(s.agent())) + " on inbox/" + std::to_string(id_), s.step());
}

AgentNode::~AgentNode() {
  // The readers' callbacks use the state below: stop them before it goes.
  neighbour_readers_.clear();
  source_reader_.reset();
  custody_reader_.reset();
  monitor_.reset();
}

bool AgentNode::BarrierMatched() const {
  if (!control_.Matched() || state_writer_->matched() < listeners_) return false;
  if (record_writer_ && record_writer_->matched() < 1) return false;
  if (monitor_ && !monitor_->Matched()) return false;
  if (report_writer_ && report_writer_->matched() < 1) return false;
  // Per receiver, the one reader has a writer per in-neighbour.
  const int writers_each = options_.per_receiver ? static_cast<int>(law_.row().in.size()) : 1;
  for (const auto& reader : neighbour_readers_)
    if (reader->matched() < writers_each) return false;
  return !source_reader_ || source_reader_->matched() >= 1;
}


bool AgentNode::NoteOffer(StepInbox::Offer offer, int sender_id, std::int64_t step) {
  using Offer = StepInbox::Offer;
  int reason = kDropReasons;
  switch (offer) {
    case Offer::kStored:
      return true;
    case Offer::kDuplicate:
    case Offer::kStale:
      ++ignored_;  // republished or late: normal, and harmless
      return true;
    case Offer::kConflict:
      reason = kConflict;
      break;
    case Offer::kTooFarAhead:
      reason = kTooFarAhead;
      break;
    case Offer::kNotFinite:
      reason = kNotFinite;
      break;
    case Offer::kUnknownSender:
      reason = kUnknownSender;
      break;
  }
  NoteDropLocked(reason, PeerLabel(sender_id), step);
  return false;
}

void AgentNode::NoteDropLocked(int reason, const std::string& sender, std::int64_t step) {
  ++dropped_[static_cast<size_t>(reason)];
  if (!problem_.empty()) return;
  problem_ = name_ + ": dropped " + kDropWhat[reason] + " from " + sender + " for step " + std::to_string(step);
  std::cerr << problem_ << std::endl;
}

std::string AgentNode::DropSummaryLocked() const {
  long long total = 0;
  std::string counts;
  for (int r = 0; r < kDropReasons; ++r) {
    const long long n = dropped_[static_cast<size_t>(r)];
    if (n == 0) continue;
    total += n;
    counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + kDropCounted[r];
  }
  if (total == 0) return "";
  return name_ + ": dropped " + std::to_string(total) + " bad sample(s) (" + counts + "; also ignored " +
         std::to_string(ignored_) + " repeated or past-step ones); the first: " + problem_;
}

void AgentNode::NoteHeardLocked(int sender) {
  if (last_heard_.empty()) return;  // set up at GO
  // Reported lost, yet here it is (a stall of the whole machine looks like a loss): say so, and
  // the source ends the pause.
  if (!lost_agents_.empty() && lost_agents_.count(sender)) heard_again_.insert(sender);
  const auto& in = law_.row().in;
  for (size_t m = 0; m < in.size(); ++m)
    if (in[m].from == sender) last_heard_[m] = node::Clock::now();
  if (sender == 0 && pinned_) last_heard_.back() = node::Clock::now();
}

std::optional<size_t> AgentNode::SilentPeerLocked(node::Clock::time_point now) const {
  const auto limit = std::chrono::duration<double>(options_.stream.liveliness_s);
  const auto& in = law_.row().in;
  for (size_t m = 0; m < last_heard_.size(); ++m)
    if (now - last_heard_[m] > limit && (m == in.size() || !lost_agents_.count(in[m].from))) return m;
  return std::nullopt;
}

void AgentNode::WatchPeersLocked(node::Clock::time_point now) {
  if (const auto silent = SilentPeerLocked(now)) {
    const std::string how = "lost (silent for " + FormatShort(options_.stream.liveliness_s) + " s)";
    if (*silent < law_.row().in.size())
      LostAgentLocked(law_.row().in[*silent].from, how);
    else
      LostLocked("the source", how);
  }
  WatchMonitorLocked();
  NoteDdsFailureLocked();
}

void AgentNode::WatchMonitorLocked() {
  if (!monitor_) return;
  std::string how;
  const auto change = monitor_->Poll(how);
  const std::int64_t k = law_.state().k;
  // The monitor goes once it holds our last record: normal after our last step.
  if (change == node::MonitorWatch::Change::kNone || k >= steps_) return;
  if (change == node::MonitorWatch::Change::kBack)
    std::cout << name_ << ": a monitor joined at step " << k << std::endl;
  else if (options_.require_monitor)
    LostLocked("the monitor", how);
  else
    std::cout << name_ << ": the monitor " << how << " at step " << k << "; the run goes on without it"
              << std::endl;
}

void AgentNode::OnLeft(const std::string& who) {
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    LostLocked(who, "left the run");
  }
  participant_.signal().Notify();
}

void AgentNode::LostAgentLocked(int agent, const std::string& how) {
  if (!options_.wait_on_fault) return LostLocked("agent " + std::to_string(agent), how);
  if (law_.state().k >= steps_ || !lost_agents_.insert(agent).second) return;
  pause_requests_.emplace_back(agent, name_ + ": agent " + std::to_string(agent) + " " + how + " at step " +
                                          std::to_string(law_.state().k));
}

void AgentNode::LostLocked(const std::string& who, const std::string& how) {
  // Leaving is normal once this agent has finished: the source ends the run when all have.
  if (!fault_.empty() || law_.state().k >= steps_) return;
  fault_ = name_ + ": " + who + " " + how + " at step " + std::to_string(law_.state().k);
}

void AgentNode::OnNeighbourState(int topic_agent, size_t lane, const dsr_msgs::AgentState& s) {
  {
    std::lock_guard<std::mutex> lock(mail_mutex_);
    mail_.push_back({topic_agent, lane, s, {}});
  }
  DeliverMail();
}

void AgentNode::OnSource(const dsr_msgs::SourceValue& s) {
  {
    std::lock_guard<std::mutex> lock(mail_mutex_);
    mail_.push_back({0, 0, {}, s});
  }
  DeliverMail();
}

// A receive thread that finds the node lock taken by another receive thread leaves its sample
// in the mail and returns: the holder delivers it after unlocking. Sleeping on the lock instead
// cost a futex wait and a wake-up per sample (perf: 12% of an agent's samples in lock waits while
// another thread wrote its state). Held by any other thread (supervision, start, the clock), the
// lock is waited for as before, since those threads do not deliver.
void AgentNode::DeliverMail() {
  while (true) {
    std::unique_lock<node::PiMutex> node(mutex_, std::try_to_lock);
    if (!node.owns_lock()) {
      if (delivering_.load()) return;  // the holder looks at the mail after unlocking
      node.lock();
    }
    delivering_.store(true);
    {
      std::lock_guard<std::mutex> lock(mail_mutex_);
      mail_taken_.swap(mail_);
    }
    for (const Mail& m : mail_taken_) {  // in arrival order: one topic's samples stay in order
      if (m.from == 0)
        SourceLocked(m.source);
      else
        NeighbourStateLocked(m.from, m.lane, m.state);
    }
    mail_taken_.clear();
    delivering_.store(false);
    node.unlock();
    std::lock_guard<std::mutex> lock(mail_mutex_);
    if (mail_.empty()) return;
  }
}

void AgentNode::NeighbourStateLocked(int topic_agent, size_t lane, const dsr_msgs::AgentState& s) {
  if (s.run_id() != participant_.run_hash()) {  // a run on the same domain, or garbage
    NoteDropLocked(kOtherRun, "state/" + std::to_string(topic_agent), s.step());
    return;
  }
  if (static_cast<int>(s.agent()) != topic_agent) {  // only agent J writes state/J
    NoteDropLocked(kWrongTopic, "agent " + std::to_string(s.agent()) + " on state/" + std::to_string(topic_agent),
                   s.step());
    return;
  }
  if (s.step() == node::kLeavingStep) {  // a neighbour stopping after a fault says so before it goes
    LostLocked("agent " + std::to_string(s.agent()), "left the run");
    participant_.signal().Notify();
    return;
  }
  if (resuming_ && !resume_point_) return;  // --resume: the step to start from is not known yet
  if (options_.realtime) {  // keep the newest state of each neighbour
    if (!std::isfinite(s.z())) return NoteDropLocked(kNotFinite, PeerLabel(topic_agent), s.step());
    if (s.step() > steps_) return NoteDropLocked(kTooFarAhead, PeerLabel(topic_agent), s.step());
    NoteHeardLocked(topic_agent);
    const auto& in = law_.row().in;
    for (size_t m = 0; m < in.size(); ++m)
      if (in[m].from == topic_agent && s.step() > latest_step_[m]) {
        latest_step_[m] = s.step();
        gathered_[m] = s.z();
      }
    return;
  }
  if (NoteOffer(neighbours_.Put(topic_agent, s.step(), s.z(), s.z_prev()), topic_agent, s.step())) {
    NoteHeardLocked(topic_agent);  // a bad sample is no sign of life
    if (!custody_.empty()) custody_[lane].Hold(s.step(), s.z(), s.z_prev(), s.v_prev());
  }
  AdvanceLocked();
}

void AgentNode::SourceLocked(const dsr_msgs::SourceValue& s) {
  if (s.run_id() != participant_.run_hash()) return NoteDropLocked(kOtherRun, "source", s.step());
  if (s.step() == node::kLeavingStep) {
    LostLocked("the source", "left the run");
    participant_.signal().Notify();
    return;
  }
  if (options_.realtime) {
    if (!std::isfinite(s.zs())) return NoteDropLocked(kNotFinite, "the source", s.step());
    if (s.step() > steps_) return NoteDropLocked(kTooFarAhead, "the source", s.step());
    NoteHeardLocked(0);
    if (s.step() > latest_zs_step_) {
      latest_zs_step_ = s.step();
      latest_zs_ = s.zs();
    }
    return;
  }
  if (resuming_ && !resume_point_) return;  // --resume: the step to start from is not known yet
  if (NoteOffer(source_.Put(0, s.step(), s.zs()), 0, s.step())) NoteHeardLocked(0);
  AdvanceLocked();
}

void AgentNode::AdvanceLocked() {
  if (!started_ || options_.realtime) return;
  while (law_.state().k < steps_ && neighbours_.Complete() && (!pinned_ || source_.Complete())) {
    neighbours_.Take(gathered_.data());
    double zs = 0.0;
    if (pinned_) source_.Take(&zs);
    law_.Step(gathered_.data(), zs);
    PublishStateLocked();
    last_progress_ = node::Clock::now();
  }
}

void AgentNode::PublishStateLocked() {
  if (!state_writer_) return;  // left the run after a fault
  RecordStateLocked();
  state_writer_->Write(state_sample_);
}

void AgentNode::RecordStateLocked() {
  const DsrState& st = law_.state();
  state_sample_.step(st.k);
  state_sample_.z(st.z);
  state_sample_.z_prev(st.z_prev);
  state_sample_.v_prev(st.v_prev);
  if (!record_writer_) return;  // no monitor, or left the run
  if (record_.values().empty()) record_.first_step(st.k);
  record_.values().push_back(st.z);
  if (record_.values().size() == record_batch_ || st.k == steps_) {
    FlushRecordLocked();
    record_batch_ = kRecordBatch;
  }
}

void AgentNode::FlushRecordLocked() {
  if (record_.values().empty()) return;
  if (record_out_)
    record_out_->Post(record_);
  else
    record_writer_->Write(record_);
  record_.values().clear();
}

std::string AgentNode::StallMessageLocked() const {
  const std::int64_t k = law_.state().k;
  const double waited = std::chrono::duration<double>(options_.timeout).count();
  if (const auto missing = neighbours_.FirstMissing())
    return name_ + ": no state from agent " + std::to_string(*missing) + " for step " +
           std::to_string(k) + " after " + std::to_string(static_cast<int>(waited)) + " s";
  return name_ + ": no source value for step " + std::to_string(k) + " after " +
         std::to_string(static_cast<int>(waited)) + " s";
}

int AgentNode::Fail(const std::string& message, int status) {
  std::cerr << message << std::endl;
  control_.Send(dsr_msgs::ABORT, 0, message);
  control_.Flush(std::chrono::milliseconds(300));  // a dead peer never acknowledges
  return status;
}

int AgentNode::ReportBarrierMissed() {
  std::string missing;
  if (state_writer_->matched() < listeners_)
    missing += " " + std::to_string(listeners_ - state_writer_->matched()) + " state reader(s);";
  if (record_writer_ && record_writer_->matched() < 1) missing += " the monitor;";
  if (monitor_ && !monitor_->Matched()) missing += " the monitor's heartbeat;";
  if (!control_.Matched()) missing += " the source's control topics;";
  if (options_.per_receiver) {
    if (!neighbour_readers_.empty() && neighbour_readers_[0]->matched() < static_cast<int>(law_.row().in.size()))
      missing += " " + std::to_string(law_.row().in.size() - static_cast<size_t>(neighbour_readers_[0]->matched())) +
                 " in-neighbour(s) on inbox/" + std::to_string(id_) + ";";
  } else {
    for (size_t m = 0; m < neighbour_readers_.size(); ++m)
      if (neighbour_readers_[m]->matched() < 1) missing += " agent " + std::to_string(law_.row().in[m].from) + ";";
  }
  if (source_reader_ && source_reader_->matched() < 1) missing += " the source;";
  std::cerr << name_ << ": start barrier not reached: missing" << missing << " (knows "
            << participant_.participants_known() << " other participants)" << std::endl;
  return 3;
}

int AgentNode::Barrier() {
  std::cout << name_ << ": DDS entities created " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  auto& signal = participant_.signal();
  node::KeepAlive(options_.ready_timeout + options_.timeout);
  if (!signal.WaitUntil([&] { return BarrierMatched() || control_.abort_reason() || node::StopRequested(); },
                        options_.ready_timeout))
    return ReportBarrierMissed();
  if (node::StopRequested()) return 128 + node::StopSignal();
  if (const auto reason = control_.abort_reason()) {
    std::cerr << name_ << ": run aborted: " << *reason << std::endl;
    return 3;
  }
  std::cout << name_ << ": endpoints matched " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  if (resuming_) return ResumeBarrier();
  if (const int status = ReadyAndAwait([&] { return control_.go(); }, "no GO from the source after the start barrier"))
    return status;
  std::cout << name_ << ": GO " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  std::lock_guard<node::PiMutex> lock(mutex_);
  StartSteppingLocked();
  PublishStateLocked();  // Z[0]
  AdvanceLocked();
  return 0;
}

int AgentNode::ReadyAndAwait(const std::function<bool()>& started, const std::string& not_started) {
  node::KeepAlive(options_.ready_timeout + options_.timeout);
  control_.Send(dsr_msgs::READY);
  if (!participant_.signal().WaitUntil(
          [&] { return started() || control_.abort_reason() || control_.refused() || node::StopRequested(); },
          options_.ready_timeout)) {
    std::cerr << name_ << ": " << not_started << std::endl;
    return 3;
  }
  if (node::StopRequested()) return 128 + node::StopSignal();
  if (const auto refused = control_.refused()) {
    // Before any step, and without an ABORT: the run belongs to the process that holds the id.
    std::cerr << name_ << ": refusing to run: " << *refused << std::endl;
    return 2;
  }
  if (const auto reason = control_.abort_reason()) {
    std::cerr << name_ << ": run aborted: " << *reason << std::endl;
    return 3;
  }
  return 0;
}

void AgentNode::StartSteppingLocked() {
  if (monitor_) monitor_->Start();
  started_ = true;
  last_progress_ = node::Clock::now();
  last_heard_.assign(law_.row().in.size() + (pinned_ ? 1 : 0), last_progress_);
}

namespace {
// The pause of the run that waits for `agent`, if any.
std::optional<dds::RunControl::Pause> PauseFor(const dds::RunControl& control, int agent) {
  for (const auto& pause : control.pauses())
    if (static_cast<int>(pause.agent) == agent) return pause;
  return std::nullopt;
}
}  // namespace

int AgentNode::ResumeBarrier() {
  auto& signal = participant_.signal();
  if (holders_.empty()) {
    std::cerr << name_ << ": cannot resume: no process listens to agent " << id_
              << ", so none holds its state" << std::endl;
    return 2;
  }
  // The run must be paused for this agent, and every listener must have said what it holds.
  std::optional<dds::RunControl::Pause> pause;
  node::KeepAlive(2 * options_.ready_timeout + options_.timeout);  // this wait, then the RESUME
  signal.WaitUntil(  // what it found is judged below
      [&] {
        if (node::StopRequested() || control_.abort_reason()) return true;
        pause = PauseFor(control_, id_);
        std::lock_guard<node::PiMutex> lock(mutex_);
        return pause && CustodyCompleteLocked(pause->number);
      },
      options_.ready_timeout);
  if (node::StopRequested()) return 128 + node::StopSignal();
  if (const auto reason = control_.abort_reason()) {
    std::cerr << name_ << ": run aborted: " << *reason << std::endl;
    return 3;
  }
  const std::string waited = FormatShort(std::chrono::duration<double>(options_.ready_timeout).count()) + " s";
  if (!pause) {
    std::cerr << name_ << ": cannot resume: run " << participant_.run_id() << " is not paused for agent " << id_
              << " after " << waited << " (its processes need --on-fault wait, and the loss must be detected first)"
              << std::endl;
    return 2;
  }
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    std::string missing;
    for (int holder : holders_)
      if (!custody_received_.count(holder) || custody_received_.at(holder).pause() != pause->number)
        missing += (missing.empty() ? "" : ", ") + PeerLabel(holder);
    if (!missing.empty()) {
      std::cerr << name_ << ": cannot resume: no state of agent " << id_ << " from " << missing << " after "
                << waited << std::endl;
      return 3;
    }
    if (const std::string why = AdoptCustodyLocked(pause->number); !why.empty()) {
      std::cerr << name_ << ": cannot resume: " << why << std::endl;
      return 3;
    }
  }
  if (const int status =
          ReadyAndAwait([&] { return control_.resumed(); }, "no RESUME from the source after " + waited))
    return status;
  std::lock_guard<node::PiMutex> lock(mutex_);
  std::cout << name_ << ": resumed at step " << law_.state().k << " (pause " << pause->number << "), "
            << FormatShort(node::SecondsSince(created_)) << " s after start" << std::endl;
  StartSteppingLocked();
  PublishResumedLocked();
  AdvanceLocked();
  return 0;
}

void AgentNode::OnCustody(const dsr_msgs::Custody& c) {
  if (c.run_id() != participant_.run_hash() || static_cast<int>(c.agent()) != id_) return;
  const int holder = static_cast<int>(c.holder());
  if (std::find(holders_.begin(), holders_.end(), holder) == holders_.end()) return;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    auto held = custody_received_.find(holder);
    if (held == custody_received_.end() || c.pause() >= held->second.pause()) custody_received_[holder] = c;
  }
  participant_.signal().Notify();
}

bool AgentNode::CustodyCompleteLocked(std::uint32_t pause) const {
  for (int holder : holders_) {
    const auto held = custody_received_.find(holder);
    if (held == custody_received_.end() || held->second.pause() != pause) return false;
  }
  return true;
}

std::string AgentNode::AdoptCustodyLocked(std::uint32_t pause) {
  std::vector<HeldState> held;
  for (int holder : holders_) {
    const dsr_msgs::Custody& c = custody_received_.at(holder);
    HeldState h;
    h.holder = holder;
    h.any = c.held();
    h.state = DsrState{c.step(), c.z(), c.z_prev(), c.v_prev()};
    h.first = c.first();
    h.values.assign(c.values().begin(), c.values().end());
    const bool finite = std::isfinite(h.state.z) && std::isfinite(h.state.z_prev) && std::isfinite(h.state.v_prev) &&
                        std::all_of(h.values.begin(), h.values.end(), [](double v) { return std::isfinite(v); });
    if (h.any && (!finite || h.state.k < 0 || h.state.k > steps_ || h.values.empty() ||
                  h.first + static_cast<std::int64_t>(h.values.size()) - 1 != h.state.k))
      return PeerLabel(holder) + " sent a malformed state of agent " + std::to_string(id_) + " (pause " +
             std::to_string(pause) + ")";
    held.push_back(std::move(h));
  }
  std::string error;
  auto point = ChooseResumePoint(held, error);
  if (!point) return "the listeners of agent " + std::to_string(id_) + " disagree: " + error;
  if (point->state.k >= 0) {
    law_ = DsrAgentLaw(law_.row(), law_.gains(), point->state);
    neighbours_ = StepInbox(NeighbourIds(law_.row()), point->state.k, window_, steps_);
    source_ = StepInbox({0}, point->state.k, StepInbox::kUnbounded, steps_);
    std::cout << name_ << ": resuming from step " << point->state.k << " as " << PeerLabel(point->from_holder)
              << " holds it (Z[" << point->first << ".." << point->state.k << "] for the record), "
              << FormatShort(node::SecondsSince(created_)) << " s after start" << std::endl;
  } else {
    std::cout << name_ << ": resuming from step 0: no listener holds a state of it" << std::endl;
  }
  resume_point_ = std::move(point);
  return "";
}

void AgentNode::PublishResumedLocked() {
  if (!resume_point_ || resume_point_->state.k < 0) return PublishStateLocked();  // Z[0], as at GO
  const DsrState& st = law_.state();
  state_sample_.step(st.k);
  state_sample_.z(st.z);
  state_sample_.z_prev(st.z_prev);
  state_sample_.v_prev(st.v_prev);
  state_writer_->Write(state_sample_);
  if (!record_writer_) return;
  // The monitor lost the batch that died with the process: send what the listeners kept. It
  // takes the steps it lacks and checks the others against what it has.
  const std::vector<double>& values = resume_point_->values;
  for (size_t begin = 0; begin < values.size(); begin += kRecordBatch) {
    const size_t end = std::min(values.size(), begin + kRecordBatch);
    record_.first_step(resume_point_->first + static_cast<std::int64_t>(begin));
    record_.values().assign(values.begin() + static_cast<std::ptrdiff_t>(begin),
                            values.begin() + static_cast<std::ptrdiff_t>(end));
    record_writer_->Write(record_);
  }
  record_.values().clear();
}

void AgentNode::CountStalenessLocked(std::int64_t k) {
  for (std::int64_t step : latest_step_) {
    const std::int64_t stale = step < 0 ? k + 1 : k - step;  // nothing yet: older than Z[0]
    report_.stale_sum(report_.stale_sum() + stale);
    report_.stale_max(std::max<std::int64_t>(report_.stale_max(), stale));
    report_.stale_inputs(report_.stale_inputs() + 1);
    if (stale == 0) report_.fresh_inputs(report_.fresh_inputs() + 1);
  }
}

int AgentNode::RunClock() {
  // --rt-write thread: 25 clocks tick together on 2 cores, and a clock that also wrote its state
  // (a write wakes every listener) made the last clocks of a tick late. The clock hands its
  // state to this writer, of normal scheduling, instead. Made before the clock's priority is
  // raised, so that its thread keeps normal scheduling. Only Supervise, which runs on this
  // thread after the clock loop, ever replaces state_writer_ and record_writer_.
  std::optional<node::WriterThread<dsr_msgs::AgentState>> state_out;
  if (options_.rt_write_thread)
    state_out.emplace(node::Backlog::kNewestOnly, [this](dsr_msgs::AgentState& s) { state_writer_->Write(s); });
  // Record batches always go through a thread: the record is reliable, and its write blocked the
  // clock for 0.3-26 ms about ten times a run (measured), each time making it late for as many
  // periods.
  std::optional<node::WriterThread<dsr_msgs::Record>> record_out;
  if (record_writer_) {
    record_out.emplace(node::Backlog::kEvery, [this](dsr_msgs::Record& r) { record_writer_->Write(r); });
    std::lock_guard<node::PiMutex> lock(mutex_);
    record_out_ = &*record_out;
  }
  // However the loop ends: from here on, FlushRecordLocked writes itself again. Declared after
  // record_out, so it runs first, and record_out then writes every batch still pending.
  struct RecordHandBack {
    AgentNode& agent;
    ~RecordHandBack() {
      std::lock_guard<node::PiMutex> lock(agent.mutex_);
      agent.record_out_ = nullptr;
    }
  } hand_back{*this};
  const std::string warning = node::RaiseClockThreadPriority(options_.rt_priority);
  if (!warning.empty()) std::cerr << name_ << ": " << warning << std::endl;
  const auto dt_ns = static_cast<std::int64_t>(dt_ * 1e9);
  // All clocks tick together. Spreading the agents' phases over the period was measured worse
  // here (17% late against 2% at dt = 0.75 ms): the receive threads then never get a quiet gap.
  const std::int64_t start = control_.start_ns();
  // Supervise, which watches the peers in lockstep, runs only after the clock loop: the clock
  // watches them too, or a SIGKILLed agent went unnoticed until the monitor's 10 s record
  // timeout and the run ended 20 s after the kill (measured). Every 10 ms is plenty against the
  // 0.8 s silence limit.
  const std::int64_t watch_every = std::max<std::int64_t>(1, 10'000'000 / dt_ns);
  for (std::int64_t k = 0; k < steps_; ++k) {
    if (node::StopRequested()) return 128 + node::StopSignal();
    if (control_.abort_reason() || HasFault()) return 0;  // Supervise reports it
    const std::int64_t due = start + k * dt_ns;
    node::SleepUntilWallNs(due);
    node::KeepAlive(2 * options_.timeout);
    dsr_msgs::AgentState sample;
    {
      std::lock_guard<node::PiMutex> lock(mutex_);
      if (node::WallNs() - due > dt_ns) report_.late(report_.late() + 1);
      CountStalenessLocked(k);
      law_.Step(gathered_.data(), latest_zs_);
      report_.updates(report_.updates() + 1);
      RecordStateLocked();
      sample = state_sample_;
      last_progress_ = node::Clock::now();
      if (k % watch_every == 0) WatchPeersLocked(last_progress_);
    }
    // Written outside the node lock: a write wakes every listener, and the receive threads
    // storing neighbour states must not wait for that.
    if (state_out)
      state_out->Post(sample);
    else
      state_writer_->Write(sample);
  }
  state_out.reset();  // the last state written before the report
  if (report_writer_) report_writer_->Write(report_);
  const double late_percent = 100.0 * static_cast<double>(report_.late()) / static_cast<double>(steps_);
  std::cout << name_ << ": real time: " << report_.late() << " of " << steps_ << " updates late ("
            << FormatShort(late_percent) << "%), mean input staleness "
            << FormatShort(static_cast<double>(report_.stale_sum()) /
                           static_cast<double>(std::max<std::int64_t>(report_.stale_inputs(), 1)))
            << " steps, max " << report_.stale_max() << std::endl;
  return 0;
}

int AgentNode::Run() {
  if (const int status = Barrier()) return status;
  if (options_.realtime)
    if (const int status = RunClock()) return status;
  const int status = Supervise();
  std::lock_guard<node::PiMutex> lock(mutex_);
  if (const std::string summary = DropSummaryLocked(); !summary.empty()) std::cerr << summary << std::endl;
  return status;
}

int AgentNode::Supervise() {
  using namespace std::chrono;
  auto& signal = participant_.signal();
  bool finished_sent = false;
  auto last_republish = node::Clock::now();
  while (true) {
    if (node::StopRequested()) return 128 + node::StopSignal();
    if (const auto reason = control_.abort_reason()) {
      std::cerr << name_ << ": run aborted: " << *reason << std::endl;
      return 3;
    }
    if (control_.shutdown()) break;
    node::KeepAlive(2 * options_.timeout + std::chrono::seconds(5));  // one pass of this loop
    FollowPauses();
    // Decide under the lock, act after it: deleting an entity or waiting for acknowledgments
    // waits for DDS threads whose callbacks take this lock.
    std::string failure;
    int status = 3;
    std::unique_ptr<dds::FanOutWriter<dsr_msgs::AgentStatePubSubType>> leaving_state;
    std::unique_ptr<dds::Writer<dsr_msgs::RecordPubSubType>> leaving_record;
    {
      std::lock_guard<node::PiMutex> lock(mutex_);
      const auto now = node::Clock::now();
      const bool done = law_.state().k >= steps_;
      WatchPeersLocked(now);
      if (!fault_.empty()) {
        // Leave at once: our listeners see this writer go and stop too, in milliseconds
        // instead of a liveliness lease per hop.
        leaving_state = std::move(state_writer_);
        leaving_record = std::move(record_writer_);
        failure = fault_;
        status = 4;
      } else if (pauses_.PausedFor(now) > options_.wait_timeout + 2 * options_.timeout) {
        failure = name_ + ": paused for " + FormatShort(duration<double>(pauses_.PausedFor(now)).count()) +
                  " s with neither RESUME nor ABORT from the source";
      } else if (!pauses_.paused() && !done && now - last_progress_ > options_.timeout) {
        failure = StallMessageLocked();
      } else if (!pauses_.paused() && done && now - last_progress_ > options_.timeout + options_.timeout) {
        failure = name_ + ": finished step " + std::to_string(steps_) + " but no SHUTDOWN from the source";
      } else {
        if (done && !finished_sent) {
          control_.Send(dsr_msgs::FINISHED, law_.state().k);
          finished_sent = true;
          std::cout << name_ << ": finished step " << steps_ << " " << FormatShort(node::SecondsSince(created_))
                    << " s after start" << std::endl;
        }
        // A neighbour may have lost our last sample, or may still need it, and it judges us
        // alive by our stream: send it again.
        if ((!options_.realtime || done) && now - last_progress_ > kRepublishAfter &&
            now - last_republish > kRepublishAfter) {
          state_writer_->Write(state_sample_);
          last_republish = now;
        }
      }
    }
    if (!failure.empty()) {
      if (leaving_state) {
        // Tell our listeners before we go: the discovery server that would tell them of a
        // deleted writer may be the very process that died.
        dsr_msgs::AgentState leaving = state_sample_;
        leaving.step(node::kLeavingStep);
        leaving_state->Write(leaving);
      }
      if (leaving_record) {  // and the monitor, for the same reason
        dsr_msgs::Record last = record_;
        last.first_step(node::kLeavingStep);
        last.values().clear();
        leaving_record->Write(last);
      }
      leaving_state.reset();
      leaving_record.reset();
      return Fail(failure, status);
    }
    signal.WaitUntil([&] { return control_.shutdown() || control_.abort_reason().has_value() || HasFault(); },
                     milliseconds(20));
  }
  return 0;
}

void AgentNode::FollowPauses() {
  if (!options_.wait_on_fault) return;
  std::vector<std::pair<int, std::string>> requests;
  std::set<int> heard_again;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    requests.swap(pause_requests_);
    for (int agent : heard_again_)
      if (lost_agents_.count(agent)) heard_again.insert(agent);
    heard_again_.clear();
  }
  for (const auto& [agent, text] : requests) {
    std::cout << text << "; asking the run to wait for it (--on-fault wait)" << std::endl;
    control_.SendPause(static_cast<std::uint32_t>(agent), 0, text);
  }
  for (int agent : heard_again) {
    std::cout << name_ << ": agent " << agent << " heard again: it was not lost" << std::endl;
    control_.SendResume(static_cast<std::uint32_t>(agent), 0, 0);
  }
  const auto announced = control_.pauses();
  node::PauseFollower::Changes changes;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    const auto now = node::Clock::now();
    const std::int64_t k = law_.state().k;
    changes = pauses_.Follow(announced, now);
    for (const auto& pause : changes.ended) {
      std::cout << name_ << ": agent " << pause.agent << " resumed; going on from step " << k << std::endl;
      lost_agents_.erase(static_cast<int>(pause.agent));
    }
    if (!changes.ended.empty()) {  // every wait starts afresh
      last_progress_ = now;
      std::fill(last_heard_.begin(), last_heard_.end(), now);
    }
    for (const auto& pause : changes.begun)
      std::cout << name_ << ": paused at step " << k << ": " << pause.text << "; waiting up to "
                << FormatShort(std::chrono::duration<double>(options_.wait_timeout).count())
                << " s for `dsr-agent --id " << pause.agent << " --resume`" << std::endl;
  }
  for (const auto& pause : changes.begun) PublishCustody(pause);
}

void AgentNode::PublishCustody(const dds::RunControl::Pause& pause) {
  const auto& in = law_.row().in;
  const auto lane = std::find_if(in.begin(), in.end(), [&](const InLink& l) { return l.from == static_cast<int>(pause.agent); });
  if (lane == in.end() || custody_.empty()) return;  // not a listener of the lost agent
  HeldState held;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    held = custody_[static_cast<size_t>(lane - in.begin())].Held();
  }
  custody_out_.Publish(pause.number, pause.agent, held);  // outside the lock: see CustodyPublisher
}

bool AgentNode::HasFault() {
  std::lock_guard<node::PiMutex> lock(mutex_);
  NoteDdsFailureLocked();
  return !fault_.empty();
}

void AgentNode::NoteDdsFailureLocked() {
  if (!fault_.empty()) return;
  if (const auto failure = participant_.failure()) fault_ = name_ + ": " + *failure;
}

}  // namespace dsr
