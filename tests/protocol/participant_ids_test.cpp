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
  const ParticipantLayout layout(grid.size(), 0);
  EXPECT_EQ(layout.AgentPeers(grid, 5), (std::vector<int>{0, 2, 4, 6, 8, 10, 11}));
  EXPECT_EQ(layout.AgentPeers(grid, 1), (std::vector<int>{0, 2, 4, 10, 11}));
  EXPECT_EQ(layout.Monitor(false, 0), 10);
  EXPECT_EQ(layout.Monitor(true, 0), 11);
  EXPECT_EQ(layout.Count(), 12);
}

TEST(ParticipantIds, OnADirectedGraphBothDirectionsCount) {
  const Graph ring = GraphOf("digraph:6:0:1");  // no random edges: each unreachable agent gets one
  for (int agent = 1; agent <= ring.size(); ++agent) {
    const std::vector<int> peers = ParticipantLayout(ring.size(), 0).AgentPeers(ring, agent);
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
  const ParticipantLayout layout(grid.size(), 0);
  EXPECT_EQ(layout.HubPeers(kSourceParticipant), (std::vector<int>{5, 6}));
  EXPECT_EQ(layout.HubPeers(layout.Monitor(false, 0)), (std::vector<int>{0, 6}));
}

TEST(ParticipantIds, AtMostPerHubAgentsOrNoneAtAllAreOneBlock) {
  EXPECT_EQ(ParticipantLayout(9, 0).blocks(), 1);
  EXPECT_EQ(ParticipantLayout(9, 9).blocks(), 1);
  EXPECT_EQ(ParticipantLayout(9, 50).blocks(), 1);
  EXPECT_EQ(ParticipantLayout(9, 4).blocks(), 3);  // 1-4, 5-8, 9
  EXPECT_EQ(ParticipantLayout(400, 50).blocks(), 8);
  EXPECT_EQ(ParticipantLayout(9, 50).Count(), 12);  // the ids of a run without blocks, unchanged
}

TEST(ParticipantIds, EachBlockOfAgentsTalksToItsOwnParticipantOfEveryHub) {
  const Graph grid = GraphOf("grid:3x3");
  const ParticipantLayout layout(grid.size(), 4);  // blocks 1-4, 5-8, 9
  EXPECT_EQ(layout.FirstAgentOf(1), 5);
  EXPECT_EQ(layout.LastAgentOf(1), 8);
  EXPECT_EQ(layout.LastAgentOf(2), 9);
  EXPECT_EQ(layout.BlockOf(4), 0);
  EXPECT_EQ(layout.BlockOf(5), 1);
  EXPECT_EQ(layout.BlockOf(9), 2);
  // Block 0 keeps the ids of a run without blocks; block b takes n + 3b, n + 3b + 1, n + 3b + 2.
  EXPECT_EQ(layout.Source(0), 0);
  EXPECT_EQ(layout.Monitor(false, 0), 10);
  EXPECT_EQ(layout.Source(1), 12);
  EXPECT_EQ(layout.Monitor(false, 1), 13);
  EXPECT_EQ(layout.Monitor(true, 2), 17);
  EXPECT_EQ(layout.Count(), 18);
  EXPECT_EQ(layout.AgentPeers(grid, 5), (std::vector<int>{2, 4, 6, 8, 12, 13, 14}));  // the centre: block 1
  EXPECT_EQ(layout.AgentPeers(grid, 1), (std::vector<int>{0, 2, 4, 10, 11}));
  EXPECT_EQ(layout.AgentPeers(grid, 9), (std::vector<int>{6, 8, 15, 16, 17}));
}

TEST(ParticipantIds, AHubsParticipantsAnnounceThemselvesToTheOtherHubsOfTheirBlock) {
  const ParticipantLayout layout(9, 4);
  EXPECT_EQ(layout.HubPeers(layout.Source(0)), (std::vector<int>{10, 11}));
  EXPECT_EQ(layout.HubPeers(layout.Source(1)), (std::vector<int>{13, 14}));
  EXPECT_EQ(layout.HubPeers(layout.Monitor(true, 2)), (std::vector<int>{15, 16}));
}

TEST(ParticipantIds, EveryParticipantIsHomeInItsOwnProcessAndSaysWhoItIs) {
  const ParticipantLayout layout(9, 4);
  for (int block = 0; block < layout.blocks(); ++block) {
    EXPECT_EQ(layout.HomeOf(layout.Source(block)), 0);
    EXPECT_EQ(layout.HomeOf(layout.Monitor(false, block)), 10);
    EXPECT_EQ(layout.HomeOf(layout.Monitor(true, block)), 11);
  }
  EXPECT_EQ(layout.HomeOf(7), 7);
  EXPECT_EQ(layout.WhoIs(7), "agent 7");
  EXPECT_EQ(layout.WhoIs(0), "the source (agents 1-4)");
  EXPECT_EQ(layout.WhoIs(16), "the monitor (agents 9-9)");
  EXPECT_EQ(ParticipantLayout(9, 0).WhoIs(11), "the joining monitor");
}

}  // namespace
}  // namespace dsr::protocol
