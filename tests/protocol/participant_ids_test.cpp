// Whom each process announces itself to under --discovery graph.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "dsr/core/scenario.hpp"
#include "dsr/protocol/participant_ids.hpp"

namespace dsr::protocol {
namespace {

Graph GraphOf(const std::string& spec) {
  ScenarioOptions options;
  options.graph = spec;
  return Scenario::Build(options).graph;
}

TEST(ParticipantIds, AnAgentTalksToItsNeighboursTheSourceAndBothMonitors) {
  const Graph grid = GraphOf("grid:3x3");  // row-major: agent 5 is the centre
  EXPECT_EQ(AgentPeers(grid, 5), (std::vector<int>{0, 2, 4, 6, 8, 10, 11}));
  EXPECT_EQ(AgentPeers(grid, 1), (std::vector<int>{0, 2, 4, 10, 11}));
  EXPECT_EQ(MonitorParticipant(grid, false), 10);
  EXPECT_EQ(MonitorParticipant(grid, true), 11);
}

TEST(ParticipantIds, OnADirectedGraphBothDirectionsCount) {
  const Graph ring = GraphOf("digraph:6:0:1");  // no random edges: each unreachable agent gets one
  for (int agent = 1; agent <= ring.size(); ++agent) {
    const std::vector<int> peers = AgentPeers(ring, agent);
    for (const InLink& link : ring.row(agent).in)
      EXPECT_NE(std::find(peers.begin(), peers.end(), link.from), peers.end()) << agent;
    for (int listener : ring.Listeners(agent))
      EXPECT_NE(std::find(peers.begin(), peers.end(), listener), peers.end()) << agent;
    EXPECT_TRUE(std::is_sorted(peers.begin(), peers.end()));
    EXPECT_EQ(std::adjacent_find(peers.begin(), peers.end()), peers.end());
  }
}

TEST(ParticipantIds, TheSourceAndTheMonitorsAnnounceThemselvesOnlyToEachOther) {
  const Graph grid = GraphOf("grid:2x2");
  EXPECT_EQ(HubPeers(grid, kSourceParticipant), (std::vector<int>{5, 6}));
  EXPECT_EQ(HubPeers(grid, MonitorParticipant(grid, false)), (std::vector<int>{0, 6}));
}

}  // namespace
}  // namespace dsr::protocol
