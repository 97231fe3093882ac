#include "dsr/dds/run_control.hpp"

#include <sstream>

#include "dsr/dds/qos.hpp"

namespace dsr::dds {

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
      coordinator_(coordinator) {
  const std::string out = coordinator ? "control/down" : "control/up";
  const std::string in = coordinator ? "control/up" : "control/down";
  writer_ = std::make_unique<Writer<dsr_msgs::ControlPubSubType>>(participant, out, ControlWriterQos());
  reader_ = std::make_unique<Reader<dsr_msgs::ControlPubSubType>>(
      participant, in, ControlReaderQos(), [this](const dsr_msgs::Control& c) { OnControl(c); });
}

bool RunControl::Matched() const { return writer_->matched() >= 1 && reader_->matched() >= 1; }

int RunControl::ReadersMatched() const { return writer_->matched(); }

void RunControl::Send(dsr_msgs::ControlKind kind, std::int64_t step, const std::string& text,
                      std::int64_t time_ns) {
  dsr_msgs::Control c;
  c.run_id(participant_.run_hash());
  c.fingerprint(fingerprint_);
  c.kind(kind);
  c.sender_role(static_cast<std::uint32_t>(role_));
  c.sender_id(id_);
  c.step(step);
  c.time_ns(time_ns);
  c.text(text.substr(0, 200));
  writer_->Write(c);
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
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (c.fingerprint() != fingerprint_ && !abort_reason_) {
      std::ostringstream why;
      why << sender << " runs a different scenario (fingerprint " << std::hex << c.fingerprint()
          << ", expected " << fingerprint_ << "): same graph and parameters everywhere";
      abort_reason_ = why.str();
    }
    switch (c.kind()) {
      case dsr_msgs::READY:
        peers_[sender].ready = true;
        break;
      case dsr_msgs::FINISHED:
        peers_[sender].finished = true;
        peers_[sender].finished_step = c.step();
        break;
      case dsr_msgs::ABORT:
        if (!abort_reason_) abort_reason_ = c.text();
        break;
      case dsr_msgs::GO:
        start_ns_.store(c.time_ns());
        go_.store(true);
        break;
      case dsr_msgs::SHUTDOWN:
        shutdown_.store(true);
        break;
    }
  }
  participant_.signal().Notify();
}

}  // namespace dsr::dds
