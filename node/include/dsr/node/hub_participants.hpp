#pragma once
// The DDS participants of a hub, the source or a monitor: one per block of agents
// (protocol::ParticipantLayout), in one process. Each announces itself to the other hubs'
// participants of its block, and the block's agents announce themselves to it; so a hub's
// discovery and secure handshakes grow with the block, not with n. The first participant is the
// process's own (control with the other hubs, heartbeats, the source's record); the news of every
// one of them wakes the first one's waiters.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dsr/dds/participant.hpp"
#include "dsr/protocol/participant_ids.hpp"

namespace dsr::node {

class HubParticipants {
 public:
  /// Hub `hub`'s participants of every block of `layout`, created disabled (dds::Participant);
  /// Enable() starts them all.
  HubParticipants(const dds::DdsOptions& options, const protocol::ParticipantLayout& layout, protocol::Hub hub,
                  const std::string& name);

  dds::Participant& home() { return *participants_.front(); }
  const dds::Participant& home() const { return *participants_.front(); }
  int blocks() const { return static_cast<int>(participants_.size()); }
  dds::Participant& OfBlock(int block) { return *participants_.at(static_cast<std::size_t>(block)); }
  /// The participant agent `agent` talks to.
  dds::Participant& OfAgent(int agent) { return OfBlock(layout_.BlockOf(agent)); }
  std::vector<dds::Participant*> All();
  const protocol::ParticipantLayout& layout() const { return layout_; }

  void Enable();
  /// The first DDS failure any of them reported (dds::Participant::failure).
  std::optional<std::string> failure() const;

 private:
  protocol::ParticipantLayout layout_;
  std::vector<std::unique_ptr<dds::Participant>> participants_;
};

}  // namespace dsr::node
