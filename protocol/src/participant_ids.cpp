#include "dsr/protocol/participant_ids.hpp"

#include <algorithm>

namespace dsr::protocol {

std::vector<int> AgentPeers(const Graph& graph, int agent) {
  std::vector<int> peers{kSourceParticipant, MonitorParticipant(graph, false), MonitorParticipant(graph, true)};
  for (const InLink& link : graph.row(agent).in) peers.push_back(AgentParticipant(link.from));
  for (int listener : graph.Listeners(agent)) peers.push_back(AgentParticipant(listener));
  std::sort(peers.begin(), peers.end());
  peers.erase(std::unique(peers.begin(), peers.end()), peers.end());
  return peers;
}

std::vector<int> HubPeers(const Graph& graph, int self) {
  std::vector<int> peers;
  for (int id : {kSourceParticipant, MonitorParticipant(graph, false), MonitorParticipant(graph, true)})
    if (id != self) peers.push_back(id);
  return peers;
}

}  // namespace dsr::protocol
