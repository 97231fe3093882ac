#include "dsr/dds/run_control.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <random>

#include "dsr/dds/qos.hpp"

namespace dsr::dds {

namespace {

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Unpredictable and never 0 (0 means "no instance yet").
std::uint64_t DrawInstance() {
  std::random_device device;
  std::uint64_t token = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  token ^= static_cast<std::uint64_t>(NowNs()) * 0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(getpid());
  return token ? token : 1;
}

// The IDL's ControlKind and protocol::ControlMsg::Kind list the kinds in one order.
static_assert(static_cast<int>(dsr_msgs::READY) == static_cast<int>(protocol::ControlMsg::Kind::kReady));
static_assert(static_cast<int>(dsr_msgs::REFUSE) == static_cast<int>(protocol::ControlMsg::Kind::kRefuse));
static_assert(static_cast<int>(dsr_msgs::RESUME) == static_cast<int>(protocol::ControlMsg::Kind::kResume));
static_assert(static_cast<int>(dsr_msgs::BETA) == static_cast<int>(protocol::ControlMsg::Kind::kBeta));

protocol::ControlMsg ToMsg(const dsr_msgs::Control& c) {
  protocol::ControlMsg m;
  m.run = c.run_id();
  m.fingerprint = c.fingerprint();
  m.kind = static_cast<protocol::ControlMsg::Kind>(c.kind());
  m.sender_role = c.sender_role();
  m.sender_id = c.sender_id();
  m.step = c.step();
  m.time_ns = c.time_ns();
  m.text = c.text().to_string();
  m.instance = c.instance();
  m.started_ns = c.started_ns();
  m.pid = c.pid();
  m.instances = c.instances();
  m.subject = c.subject();
  m.pause = c.pause();
  return m;
}

protocol::ControlSelf SelfOf(const Participant& participant, Role role, std::uint32_t id,
                             std::uint64_t fingerprint, bool coordinator, std::uint64_t instance) {
  protocol::ControlSelf self;
  self.role = role;
  self.id = id;
  self.fingerprint = fingerprint;
  self.coordinator = coordinator;
  self.instance = instance;
  self.run = participant.run_hash();
  self.run_id = participant.run_id();
  self.domain = participant.domain();
  return self;
}

}  // namespace

RunControl::RunControl(std::vector<Participant*> participants, Role role, std::uint32_t id,
                       std::uint64_t fingerprint, bool coordinator)
    : participant_(*participants.front()),
      role_(role),
      id_(id),
      fingerprint_(fingerprint),
      coordinator_(coordinator),
      instance_(DrawInstance()),
      started_ns_(NowNs()),
      book_(SelfOf(participant_, role, id, fingerprint, coordinator, instance_)) {
  const std::string out = coordinator ? "control/down" : "control/up";
  const std::string in = coordinator ? "control/up" : "control/down";
  for (Participant* participant : participants) {
    writers_.push_back(std::make_unique<Writer<dsr_msgs::ControlPubSubType>>(*participant, out, ControlWriterQos()));
    readers_.push_back(std::make_unique<Reader<dsr_msgs::ControlPubSubType>>(
        *participant, in, ControlReaderQos(), [this](const dsr_msgs::Control& c) { OnControl(c); }));
  }
}

bool RunControl::Matched() const {
  return std::all_of(writers_.begin(), writers_.end(), [](const auto& w) { return w->matched() >= 1; }) &&
         std::all_of(readers_.begin(), readers_.end(), [](const auto& r) { return r->matched() >= 1; });
}

int RunControl::ReadersMatched() const {
  int matched = 0;
  for (const auto& writer : writers_) matched += writer->matched();
  return matched;
}

bool RunControl::Flush(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool all = true;
  for (const auto& writer : writers_) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    all = writer->WaitForAcknowledgments(std::max(left, std::chrono::milliseconds(0))) && all;
  }
  return all;
}

void RunControl::Write(dsr_msgs::Control& c) {
  for (const auto& writer : writers_) writer->Write(c);
}

void RunControl::Fill(dsr_msgs::Control& c, dsr_msgs::ControlKind kind, std::int64_t step,
                      const std::string& text, std::int64_t time_ns) const {
  c.run_id(participant_.run_hash());
  c.fingerprint(fingerprint_);
  c.kind(kind);
  c.sender_role(static_cast<std::uint32_t>(role_));
  c.sender_id(id_);
  c.step(step);
  c.time_ns(time_ns);
  c.text(text.substr(0, 200));
  c.instance(instance_);
  c.started_ns(started_ns_);
  c.pid(static_cast<std::uint32_t>(getpid()));
}

void RunControl::Send(dsr_msgs::ControlKind kind, std::int64_t step, const std::string& text,
                      std::int64_t time_ns) {
  dsr_msgs::Control c;
  Fill(c, kind, step, text, time_ns);
  if (coordinator_ && kind == dsr_msgs::GO) {
    // From now on the accepted instances are final; GO names them.
    sync::MutexLock lock(mutex_);
    c.instances() = book_.GoSent();
  }
  Write(c);
}

void RunControl::Send(const protocol::ControlOut& c) {
  using Kind = protocol::ControlOut::Kind;
  switch (c.kind) {
    case Kind::kPause:
      return SendPause(c.agent, c.pause, c.text);
    case Kind::kResume:
      return SendResume(c.agent, c.pause, c.instance);
    case Kind::kReady:
      return Send(dsr_msgs::READY, c.step, c.text, c.time_ns);
    case Kind::kGo:
      return Send(dsr_msgs::GO, c.step, c.text, c.time_ns);
    case Kind::kFinished:
      return Send(dsr_msgs::FINISHED, c.step, c.text, c.time_ns);
    case Kind::kShutdown:
      return Send(dsr_msgs::SHUTDOWN, c.step, c.text, c.time_ns);
    case Kind::kAbort:
      return Send(dsr_msgs::ABORT, c.step, c.text, c.time_ns);
    case Kind::kSummary:
    case Kind::kBeta: {
      dsr_msgs::Control m;
      Fill(m, c.kind == Kind::kSummary ? dsr_msgs::SUMMARY : dsr_msgs::BETA, c.step, c.text, 0);
      m.instances() = c.words;
      return Write(m);
    }
  }
}

void RunControl::SendPause(std::uint32_t agent, std::uint32_t pause, const std::string& text) {
  dsr_msgs::Control c;
  Fill(c, dsr_msgs::PAUSE, 0, text, 0);
  c.subject(agent);
  c.pause(pause);
  if (coordinator_) {
    sync::MutexLock lock(mutex_);
    book_.PauseSent(agent);
  }
  Write(c);
}

void RunControl::SendResume(std::uint32_t agent, std::uint32_t pause, std::uint64_t instance) {
  dsr_msgs::Control c;
  Fill(c, dsr_msgs::RESUME, 0, "", 0);
  c.subject(agent);
  c.pause(pause);
  if (instance != 0) c.instances().push_back(instance);
  if (coordinator_) {  // the pause is over: nobody may take the agent's place any more
    sync::MutexLock lock(mutex_);
    book_.ResumeSent(agent);
  }
  Write(c);
}

bool RunControl::go() const {
  sync::MutexLock lock(mutex_);
  return book_.go();
}

std::int64_t RunControl::start_ns() const {
  sync::MutexLock lock(mutex_);
  return book_.start_ns();
}

bool RunControl::shutdown() const {
  sync::MutexLock lock(mutex_);
  return book_.shutdown();
}

std::optional<std::string> RunControl::abort_reason() const {
  sync::MutexLock lock(mutex_);
  return book_.abort_reason();
}

std::optional<std::string> RunControl::refused() const {
  sync::MutexLock lock(mutex_);
  return book_.refused();
}

std::vector<RunControl::Pause> RunControl::pauses() const {
  sync::MutexLock lock(mutex_);
  return book_.pauses();
}

void RunControl::ResumeAs() {
  sync::MutexLock lock(mutex_);
  book_.ResumeAs();
}

bool RunControl::resumed() const {
  sync::MutexLock lock(mutex_);
  return book_.resumed();
}

void RunControl::JoinAsObserver() {
  sync::MutexLock lock(mutex_);
  book_.JoinAsObserver();
}

std::vector<RunControl::Pause> RunControl::TakePauseRequests() {
  sync::MutexLock lock(mutex_);
  return book_.TakePauseRequests();
}

std::vector<RunControl::Replacement> RunControl::TakeReplacements() {
  sync::MutexLock lock(mutex_);
  return book_.TakeReplacements();
}

std::vector<RunControl::Pause> RunControl::TakeHeardAgain() {
  sync::MutexLock lock(mutex_);
  return book_.TakeHeardAgain();
}

std::vector<protocol::ControlMsg> RunControl::TakeSummaries() {
  sync::MutexLock lock(mutex_);
  return book_.TakeSummaries();
}

std::int64_t RunControl::beta_decided_through() const {
  sync::MutexLock lock(mutex_);
  return book_.beta_decided_through();
}

std::vector<std::uint64_t> RunControl::beta_schedule_words() const {
  sync::MutexLock lock(mutex_);
  return book_.beta_schedule_words();
}

std::uint64_t RunControl::InstanceOf(std::uint32_t agent) const {
  sync::MutexLock lock(mutex_);
  return book_.InstanceOf(agent);
}

std::map<std::string, RunControl::PeerStatus> RunControl::peers() const {
  sync::MutexLock lock(mutex_);
  return book_.peers();
}

void RunControl::OnControl(const dsr_msgs::Control& c) {
  if (c.run_id() != participant_.run_hash()) return;  // another run on the same topic name
  protocol::ControlBook::Outcome outcome;
  {
    sync::MutexLock lock(mutex_);
    outcome = book_.Handle(ToMsg(c));
  }
  for (const auto& line : outcome.log) std::cerr << line.text << std::endl;
  // Written outside the lock: a write may wait for the transport.
  if (outcome.refuse) {
    dsr_msgs::Control refuse;
    Fill(refuse, dsr_msgs::REFUSE, 0, outcome.refuse->text, 0);
    refuse.instances().push_back(outcome.refuse->refused);
    Write(refuse);
  }
  participant_.signal().Notify();
}

}  // namespace dsr::dds
