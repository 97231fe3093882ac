#include "dsr/dds/run_control.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <random>
#include <sstream>
#include <utility>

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

}  // namespace

std::string PeerName(Role role, std::uint32_t id) {
  switch (role) {
    case Role::kAgent:
      return "agent " + std::to_string(id);
    case Role::kSource:
      return "source";
    case Role::kMonitor:
      return "monitor";
  }
  return "unknown";
}

RunControl::RunControl(Participant& participant, Role role, std::uint32_t id,
                       std::uint64_t fingerprint, bool coordinator)
    : participant_(participant),
      role_(role),
      id_(id),
      fingerprint_(fingerprint),
      coordinator_(coordinator),
      instance_(DrawInstance()),
      started_ns_(NowNs()) {
  const std::string out = coordinator ? "control/down" : "control/up";
  const std::string in = coordinator ? "control/up" : "control/down";
  writer_ = std::make_unique<Writer<dsr_msgs::ControlPubSubType>>(participant, out, ControlWriterQos());
  reader_ = std::make_unique<Reader<dsr_msgs::ControlPubSubType>>(
      participant, in, ControlReaderQos(), [this](const dsr_msgs::Control& c) { OnControl(c); });
}

bool RunControl::Matched() const { return writer_->matched() >= 1 && reader_->matched() >= 1; }

int RunControl::ReadersMatched() const { return writer_->matched(); }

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
    std::lock_guard<std::mutex> lock(mutex_);
    go_sent_ = true;
    for (const auto& [name, peer] : peers_) c.instances().push_back(peer.instance);
  }
  writer_->Write(c);
}

void RunControl::SendPause(std::uint32_t agent, std::uint32_t pause, const std::string& text) {
  dsr_msgs::Control c;
  Fill(c, dsr_msgs::PAUSE, 0, text, 0);
  c.subject(agent);
  c.pause(pause);
  if (coordinator_) {
    std::lock_guard<std::mutex> lock(mutex_);
    replaceable_.insert(PeerName(Role::kAgent, agent));
  }
  writer_->Write(c);
}

void RunControl::SendResume(std::uint32_t agent, std::uint32_t pause, std::uint64_t instance) {
  dsr_msgs::Control c;
  Fill(c, dsr_msgs::RESUME, 0, "", 0);
  c.subject(agent);
  c.pause(pause);
  if (instance != 0) c.instances().push_back(instance);
  if (coordinator_) {  // the pause is over: nobody may take the agent's place any more
    std::lock_guard<std::mutex> lock(mutex_);
    replaceable_.erase(PeerName(Role::kAgent, agent));
  }
  writer_->Write(c);
}

std::vector<RunControl::Pause> RunControl::TakeHeardAgain() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(heard_again_, {});
}

std::uint64_t RunControl::InstanceOf(std::uint32_t agent) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto peer = peers_.find(PeerName(Role::kAgent, agent));
  return peer == peers_.end() ? 0 : peer->second.instance;
}

std::vector<RunControl::Pause> RunControl::pauses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Pause> out;
  for (const auto& [agent, pause] : pauses_) out.push_back(pause);
  return out;
}

std::vector<RunControl::Pause> RunControl::TakePauseRequests() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(pause_requests_, {});
}

std::vector<RunControl::Replacement> RunControl::TakeReplacements() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(replacements_, {});
}

std::optional<std::string> RunControl::refused() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refused_;
}

bool RunControl::AcceptInstanceLocked(const std::string& sender, const dsr_msgs::Control& c,
                                      std::optional<dsr_msgs::Control>& refuse) {
  PeerStatus& peer = peers_[sender];
  // After GO, another monitor is one joining to observe (dsr-monitor --join): what it says counts
  // for "monitor" (its FINISHED ends the run's wait for a monitor), and it takes nobody's place.
  if (go_sent_ && peer.instance != 0 && sender == PeerName(Role::kMonitor, 0)) return true;
  // A paused run waits for a new process of a lost agent (dsr-agent --resume): the first one to
  // speak takes the place; it counts once it is READY.
  if (go_sent_ && peer.instance != c.instance() && replaceable_.erase(sender)) {
    peer = PeerStatus{};
    peer.instance = c.instance();
    peer.started_ns = c.started_ns();
    peer.pid = c.pid();
    replacing_.insert(sender);
    std::cerr << PeerName(role_, id_) << ": process " << c.pid() << " takes the place of the lost " << sender
              << std::endl;
    return true;
  }
  if (peer.instance == 0 || peer.instance == c.instance()) {
    peer.instance = c.instance();
    peer.started_ns = c.started_ns();
    peer.pid = c.pid();
    return true;
  }
  // Two processes claim one identity. Before GO the later-started one is refused, whichever
  // spoke first; after GO the one the run started with stays.
  const bool newcomer_first = !go_sent_ && (c.started_ns() < peer.started_ns ||
                                            (c.started_ns() == peer.started_ns && c.instance() < peer.instance));
  std::uint64_t refused = c.instance();
  std::uint32_t refused_pid = c.pid();
  if (newcomer_first) {
    refused = peer.instance;
    refused_pid = peer.pid;
    peer = PeerStatus{};
    peer.instance = c.instance();
    peer.started_ns = c.started_ns();
    peer.pid = c.pid();
  }
  if (std::find(refused_instances_.begin(), refused_instances_.end(), refused) == refused_instances_.end()) {
    refused_instances_.push_back(refused);
    std::ostringstream text;
    text << sender << " is already process " << peer.pid << " in run " << participant_.run_id() << " (domain "
         << participant_.domain() << "); a second " << sender << " may not join";
    refuse.emplace();
    Fill(*refuse, dsr_msgs::REFUSE, 0, text.str(), 0);
    refuse->instances().push_back(refused);
    std::cerr << PeerName(role_, id_) << ": refused a second " << sender << " (process " << refused_pid
              << "): " << sender << " is process " << peer.pid << std::endl;
  }
  return newcomer_first;
}

std::optional<std::string> RunControl::abort_reason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return abort_reason_;
}

std::map<std::string, RunControl::PeerStatus> RunControl::peers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return peers_;
}

void RunControl::OnControl(const dsr_msgs::Control& c) {
  if (c.run_id() != participant_.run_hash()) return;  // another run on the same topic name
  const std::string sender = PeerName(static_cast<Role>(c.sender_role()), c.sender_id());
  std::optional<dsr_msgs::Control> refuse;
  Handle(sender, c, refuse);
  // Written outside the lock: a write may wait for the transport.
  if (refuse) writer_->Write(*refuse);
  participant_.signal().Notify();
}

void RunControl::Handle(const std::string& sender, const dsr_msgs::Control& c,
                              std::optional<dsr_msgs::Control>& refuse) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (coordinator_) {
    if (!AcceptInstanceLocked(sender, c, refuse)) return;  // a second process of one identity
  } else if (coordinator_instance_ == 0) {
    coordinator_instance_ = c.instance();
    coordinator_pid_ = c.pid();
  } else if (c.instance() != coordinator_instance_) {
    if (!abort_reason_)
      abort_reason_ = "two sources in run " + participant_.run_id() + " (processes " +
                      std::to_string(coordinator_pid_) + " and " + std::to_string(c.pid()) +
                      "): start one source per run";
    return;
  }
  if (c.kind() == dsr_msgs::ABORT) {  // its text says why, even from a mismatched peer
    if (!abort_reason_) abort_reason_ = c.text();
    return;
  }
  if (c.fingerprint() != fingerprint_) {
    if (!abort_reason_) {
      std::ostringstream why;
      why << sender << " runs a different scenario (fingerprint " << std::hex << c.fingerprint()
          << ", expected " << fingerprint_ << "): same graph and parameters everywhere";
      abort_reason_ = why.str();
    }
    return;  // nothing it says counts
  }
  const auto mine = [&] {
    return std::find(c.instances().begin(), c.instances().end(), instance_) != c.instances().end();
  };
  switch (c.kind()) {
    case dsr_msgs::READY:
      peers_[sender].ready = true;
      if (replacing_.erase(sender)) replacements_.push_back({c.sender_id(), c.instance(), c.pid()});
      break;
    case dsr_msgs::FINISHED:
      peers_[sender].finished = true;
      peers_[sender].finished_step = c.step();
      break;
    case dsr_msgs::GO:
      if (resuming_.load()) break;  // the run started without this process: RESUME names it
      if (!mine() && !observer_.load()) {
        if (!refused_)
          refused_ = "the run started with another process as " + PeerName(role_, id_) + "; a second " +
                     PeerName(role_, id_) + " may not join" +
                     (role_ == Role::kMonitor ? " (dsr-monitor --join records a run under way)" : "");
        break;
      }
      start_ns_.store(c.time_ns());
      go_.store(true);
      break;
    case dsr_msgs::SHUTDOWN:
      shutdown_.store(true);
      break;
    case dsr_msgs::REFUSE:
      if (mine() && !refused_ && !observer_.load()) refused_ = c.text();
      break;
    case dsr_msgs::PAUSE:
      if (coordinator_)
        pause_requests_.push_back(Pause{c.subject(), c.pause(), c.text().to_string()});
      else
        pauses_[c.subject()] = Pause{c.subject(), c.pause(), c.text().to_string()};
      break;
    case dsr_msgs::RESUME: {
      if (coordinator_) {
        heard_again_.push_back(Pause{c.subject(), c.pause(), sender});
        break;
      }
      const auto paused = pauses_.find(c.subject());
      if (paused != pauses_.end() && paused->second.number <= c.pause()) pauses_.erase(paused);
      if (resuming_.load() && role_ == Role::kAgent && c.subject() == id_ && mine()) resumed_.store(true);
      break;
    }
    case dsr_msgs::ABORT:
      break;
  }
}

}  // namespace dsr::dds
