#include "dsr/protocol/control_book.hpp"

#include <algorithm>
#include <sstream>

namespace dsr::protocol {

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

ControlBook::Outcome ControlBook::Handle(const ControlMsg& c) {
  Outcome out;
  if (c.run != self_.run) return out;  // another run on the same topic name
  const std::string sender = PeerName(static_cast<Role>(c.sender_role), c.sender_id);
  if (self_.coordinator) {
    if (!Accept(sender, c, out)) return out;  // a second process of one identity
  } else if (!FromOurSource(c)) {
    return out;
  }
  if (c.kind == ControlMsg::Kind::kAbort) {  // its text says why, even from a mismatched peer
    if (!abort_reason_) abort_reason_ = c.text;
    return out;
  }
  if (c.fingerprint != self_.fingerprint) {
    FingerprintMismatch(sender, c);
    return out;  // nothing it says counts
  }
  if (self_.coordinator)
    Up(sender, c);
  else
    Down(c);
  return out;
}

bool ControlBook::Accept(const std::string& sender, const ControlMsg& c, Outcome& out) {
  PeerStatus& peer = peers_[sender];
  // After GO, another monitor is one joining to observe (dsr-monitor --join): what it says counts
  // for "monitor" (its FINISHED ends the run's wait for a monitor), and it takes nobody's place.
  if (go_sent_ && peer.instance != 0 && sender == PeerName(Role::kMonitor, 0)) return true;
  const auto adopt = [&] {
    peer = PeerStatus{};
    peer.instance = c.instance;
    peer.started_ns = c.started_ns;
    peer.pid = c.pid;
  };
  // A paused run waits for a new process of a lost agent (dsr-agent --resume): the first one to
  // speak takes the place; it counts once it is READY.
  if (go_sent_ && peer.instance != c.instance && replaceable_.erase(sender)) {
    adopt();
    replacing_.insert(sender);
    out.log.push_back({LogLine::Stream::kErr, Self() + ": process " + std::to_string(c.pid) +
                                                  " takes the place of the lost " + sender});
    return true;
  }
  if (peer.instance == 0 || peer.instance == c.instance) {
    peer.instance = c.instance;
    peer.started_ns = c.started_ns;
    peer.pid = c.pid;
    return true;
  }
  // Two processes claim one identity. Before GO the later-started one is refused, whichever
  // spoke first; after GO the one the run started with stays.
  const bool newcomer_first = !go_sent_ && (c.started_ns < peer.started_ns ||
                                            (c.started_ns == peer.started_ns && c.instance < peer.instance));
  std::uint64_t refused = c.instance;
  std::uint32_t refused_pid = c.pid;
  if (newcomer_first) {
    refused = peer.instance;
    refused_pid = peer.pid;
    adopt();
  }
  Refuse(sender, refused, refused_pid, out);
  return newcomer_first;
}

void ControlBook::Refuse(const std::string& sender, std::uint64_t instance, std::uint32_t pid, Outcome& out) {
  if (std::find(refused_instances_.begin(), refused_instances_.end(), instance) != refused_instances_.end())
    return;  // each refused once
  refused_instances_.push_back(instance);
  const PeerStatus& peer = peers_[sender];
  std::ostringstream text;
  text << sender << " is already process " << peer.pid << " in run " << self_.run_id << " (domain " << self_.domain
       << "); a second " << sender << " may not join";
  out.refuse = Outcome::Refusal{instance, text.str()};
  out.log.push_back({LogLine::Stream::kErr, Self() + ": refused a second " + sender + " (process " +
                                                std::to_string(pid) + "): " + sender + " is process " +
                                                std::to_string(peer.pid)});
}

bool ControlBook::FromOurSource(const ControlMsg& c) {
  if (coordinator_instance_ == 0) {
    coordinator_instance_ = c.instance;
    coordinator_pid_ = c.pid;
    return true;
  }
  if (c.instance == coordinator_instance_) return true;
  if (!abort_reason_)
    abort_reason_ = "two sources in run " + self_.run_id + " (processes " + std::to_string(coordinator_pid_) +
                    " and " + std::to_string(c.pid) + "): start one source per run";
  return false;
}

void ControlBook::FingerprintMismatch(const std::string& sender, const ControlMsg& c) {
  if (abort_reason_) return;
  std::ostringstream why;
  why << sender << " runs a different scenario (fingerprint " << std::hex << c.fingerprint << ", expected "
      << self_.fingerprint << "): same graph and parameters everywhere";
  abort_reason_ = why.str();
}

bool ControlBook::Mine(const ControlMsg& c) const {
  return std::find(c.instances.begin(), c.instances.end(), self_.instance) != c.instances.end();
}

void ControlBook::Up(const std::string& sender, const ControlMsg& c) {
  switch (c.kind) {
    case ControlMsg::Kind::kReady:
      peers_[sender].ready = true;
      if (replacing_.erase(sender)) replacements_.push_back({c.sender_id, c.instance, c.pid});
      break;
    case ControlMsg::Kind::kFinished:
      peers_[sender].finished = true;
      peers_[sender].finished_step = c.step;
      break;
    case ControlMsg::Kind::kPause:
      pause_requests_.push_back(Pause{c.subject, c.pause, c.text});
      break;
    case ControlMsg::Kind::kResume:
      heard_again_.push_back(Pause{c.subject, c.pause, sender});
      break;
    case ControlMsg::Kind::kSummary:
      if (c.sender_role == static_cast<std::uint32_t>(Role::kAgent)) summaries_.push_back(c);
      break;
    default:  // GO, SHUTDOWN and REFUSE go down, never up
      break;
  }
}

void ControlBook::Down(const ControlMsg& c) {
  switch (c.kind) {
    case ControlMsg::Kind::kGo:
      if (resuming_) break;  // the run started without this process: RESUME names it
      if (!Mine(c) && !observer_) {
        if (!refused_)
          refused_ = "the run started with another process as " + Self() + "; a second " + Self() + " may not join" +
                     (self_.role == Role::kMonitor ? " (dsr-monitor --join records a run under way)" : "");
        break;
      }
      start_ns_ = c.time_ns;
      go_ = true;
      break;
    case ControlMsg::Kind::kShutdown:
      shutdown_ = true;
      break;
    case ControlMsg::Kind::kRefuse:
      if (Mine(c) && !refused_ && !observer_) refused_ = c.text;
      break;
    case ControlMsg::Kind::kPause:
      pauses_[c.subject] = Pause{c.subject, c.pause, c.text};
      break;
    case ControlMsg::Kind::kResume: {
      const auto paused = pauses_.find(c.subject);
      if (paused != pauses_.end() && paused->second.number <= c.pause) pauses_.erase(paused);
      if (resuming_ && self_.role == Role::kAgent && c.subject == self_.id && Mine(c)) resumed_ = true;
      break;
    }
    case ControlMsg::Kind::kBeta:
      // Verdicts come in window order; a late repeat of an older one says nothing new.
      if (c.step > beta_decided_through_) {
        beta_decided_through_ = c.step;
        beta_schedule_words_ = c.instances;
      }
      break;
    default:  // READY, FINISHED and SUMMARY go up
      break;
  }
}

std::vector<std::uint64_t> ControlBook::GoSent() {
  go_sent_ = true;
  std::vector<std::uint64_t> instances;
  for (const auto& [name, peer] : peers_) instances.push_back(peer.instance);
  return instances;
}

void ControlBook::PauseSent(std::uint32_t agent) { replaceable_.insert(PeerName(Role::kAgent, agent)); }

void ControlBook::ResumeSent(std::uint32_t agent) { replaceable_.erase(PeerName(Role::kAgent, agent)); }

std::vector<Pause> ControlBook::pauses() const {
  std::vector<Pause> out;
  for (const auto& [agent, pause] : pauses_) out.push_back(pause);
  return out;
}

std::uint64_t ControlBook::InstanceOf(std::uint32_t agent) const {
  const auto peer = peers_.find(PeerName(Role::kAgent, agent));
  return peer == peers_.end() ? 0 : peer->second.instance;
}

}  // namespace dsr::protocol
