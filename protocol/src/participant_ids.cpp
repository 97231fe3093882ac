#include "dsr/protocol/participant_ids.hpp"

#include <algorithm>

namespace dsr::protocol {

ParticipantLayout::ParticipantLayout(int agents, int per_hub)
    : agents_(agents),
      per_hub_(per_hub <= 0 || per_hub >= agents ? std::max(agents, 1) : per_hub),
      blocks_((agents + per_hub_ - 1) / per_hub_) {
  blocks_ = std::max(blocks_, 1);
}

int ParticipantLayout::FirstAgentOf(int block) const { return block * per_hub_ + 1; }

int ParticipantLayout::LastAgentOf(int block) const { return std::min(agents_, (block + 1) * per_hub_); }

int ParticipantLayout::HomeOf(int id) const {
  if (id <= agents_ + 2) return id;
  switch ((id - agents_) % 3) {
    case 0:
      return Source(0);
    case 1:
      return Monitor(false, 0);
    default:
      return Monitor(true, 0);
  }
}

std::string ParticipantLayout::WhoIs(int id) const {
  if (id >= 1 && id <= agents_) return "agent " + std::to_string(id);
  const int home = HomeOf(id);
  std::string who = home == Source(0) ? "the source" : home == Monitor(false, 0) ? "the monitor" : "the joining monitor";
  if (blocks_ == 1) return who;
  const int block = HubBlockOf(id);
  return who + " (agents " + std::to_string(FirstAgentOf(block)) + "-" + std::to_string(LastAgentOf(block)) + ")";
}

std::vector<int> ParticipantLayout::AgentPeers(const Graph& graph, int agent) const {
  const int block = BlockOf(agent);
  std::vector<int> peers{Source(block), Monitor(false, block), Monitor(true, block)};
  for (const InLink& link : graph.row(agent).in) peers.push_back(AgentParticipant(link.from));
  for (int listener : graph.Listeners(agent)) peers.push_back(AgentParticipant(listener));
  std::sort(peers.begin(), peers.end());
  peers.erase(std::unique(peers.begin(), peers.end()), peers.end());
  return peers;
}

std::vector<int> ParticipantLayout::HubPeers(int self) const {
  const int block = HubBlockOf(self);
  std::vector<int> peers;
  for (int id : {Source(block), Monitor(false, block), Monitor(true, block)})
    if (id != self) peers.push_back(id);
  return peers;
}

}  // namespace dsr::protocol
