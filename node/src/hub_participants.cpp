#include "dsr/node/hub_participants.hpp"

namespace dsr::node {

HubParticipants::HubParticipants(const dds::DdsOptions& options, const protocol::ParticipantLayout& layout,
                                 protocol::Hub hub, const std::string& name)
    : layout_(layout) {
  for (int block = 0; block < layout.blocks(); ++block) {
    const int id = layout.Of(hub, block);
    participants_.push_back(std::make_unique<dds::Participant>(
        dds::WithPeers(dds::WithParticipantId(options, id), layout.HubPeers(id)),
        block == 0 ? name : name + "-" + std::to_string(block)));
    if (block > 0) participants_.back()->WakeWith(home());
  }
}

std::vector<dds::Participant*> HubParticipants::All() {
  std::vector<dds::Participant*> all;
  for (const auto& participant : participants_) all.push_back(participant.get());
  return all;
}

void HubParticipants::Enable() {
  for (const auto& participant : participants_) participant->Enable();
}

std::optional<std::string> HubParticipants::failure() const {
  for (const auto& participant : participants_)
    if (auto failure = participant->failure()) return failure;
  return std::nullopt;
}

}  // namespace dsr::node
