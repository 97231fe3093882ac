// The lockstep bookkeeping and the CPU placement, without DDS.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dsr/core/graph.hpp"
#include "dsr/core/inbox.hpp"
#include "dsr/core/partition.hpp"

namespace dsr {
namespace {

using Offer = StepInbox::Offer;

TEST(StepInbox, CompletesAStepOnlyWhenEverySenderHasIt) {
  StepInbox inbox({2, 5, 9}, 0);
  EXPECT_EQ(inbox.Put(5, 0, 0.5), Offer::kStored);
  EXPECT_EQ(inbox.Put(2, 0, 0.2), Offer::kStored);
  EXPECT_FALSE(inbox.Complete());
  EXPECT_EQ(inbox.FirstMissing(), 9);
  EXPECT_EQ(inbox.Put(9, 0, 0.9), Offer::kStored);
  ASSERT_TRUE(inbox.Complete());
  double out[3];
  inbox.Take(out);
  EXPECT_EQ(out[0], 0.2);  // sender order, not arrival order
  EXPECT_EQ(out[1], 0.5);
  EXPECT_EQ(out[2], 0.9);
  EXPECT_EQ(inbox.next_step(), 1);
  EXPECT_FALSE(inbox.Complete());
}

TEST(StepInbox, RecoversALostSampleFromTheNextOnesPreviousValue) {
  StepInbox inbox({1}, 0);
  EXPECT_EQ(inbox.Put(1, 1, 0.11, 0.10), Offer::kStored);  // step 0's sample never came
  ASSERT_TRUE(inbox.Complete());
  double out = 0;
  inbox.Take(&out);
  EXPECT_EQ(out, 0.10);
  ASSERT_TRUE(inbox.Complete());
  inbox.Take(&out);
  EXPECT_EQ(out, 0.11);
}

TEST(StepInbox, HoldsStepsAheadForASenderThatRunsAhead) {
  StepInbox inbox({3}, 0);
  for (int k = 5; k >= 0; --k) EXPECT_EQ(inbox.Put(3, k, k * 1.0), Offer::kStored);
  for (int k = 0; k <= 5; ++k) {
    ASSERT_TRUE(inbox.Complete()) << k;
    double out = -1;
    inbox.Take(&out);
    EXPECT_EQ(out, k);
  }
  EXPECT_EQ(inbox.Latest(3), 5);
}

TEST(StepInbox, ClassifiesWhatItRefuses) {
  StepInbox inbox({1, 2}, 3, 100);
  EXPECT_EQ(inbox.Put(7, 3, 1.0), Offer::kUnknownSender);
  EXPECT_EQ(inbox.Put(1, 2, 1.0), Offer::kStale);
  EXPECT_EQ(inbox.Put(1, 103, 1.0), Offer::kTooFarAhead);
  EXPECT_EQ(inbox.Put(1, 3, std::nan("")), Offer::kNotFinite);
  EXPECT_EQ(inbox.Put(1, 3, std::numeric_limits<double>::infinity()), Offer::kNotFinite);
  EXPECT_EQ(inbox.Put(1, 3, 1.0), Offer::kStored);
  EXPECT_EQ(inbox.Put(1, 3, 1.0), Offer::kDuplicate);
  EXPECT_EQ(inbox.Put(1, 3, 2.0), Offer::kConflict);
  EXPECT_FALSE(inbox.Complete());
}

TEST(StepInbox, RefusesAWholeSampleWhoseValueOrPreviousIsNotFinite) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  StepInbox inbox({1}, 0, 100);
  EXPECT_EQ(inbox.Put(1, 1, nan, 0.5), Offer::kNotFinite);
  EXPECT_EQ(inbox.Put(1, 1, 0.5, -inf), Offer::kNotFinite);
  EXPECT_EQ(inbox.Put(1, 1, inf, nan), Offer::kNotFinite);
  EXPECT_FALSE(inbox.Complete()) << "the finite half of a refused sample was kept";
  EXPECT_EQ(inbox.Latest(1), -1);
}

TEST(StepInbox, RefusesStepsPastTheWindowOrTheLastStepWithoutKeepingTheirPrevious) {
  StepInbox inbox({1}, 0, 2, 10);
  EXPECT_EQ(inbox.Put(1, 2, 9.0, 8.0), Offer::kTooFarAhead);  // step 1 would be in the window
  EXPECT_FALSE(inbox.Complete());
  EXPECT_EQ(inbox.Latest(1), -1);
  EXPECT_EQ(inbox.Put(1, 1, 1.0, 0.0), Offer::kStored);  // the edge of the window
  double out = 0;
  for (int k = 0; k < 9; ++k) {
    ASSERT_TRUE(inbox.Complete());
    inbox.Take(&out);
    EXPECT_EQ(inbox.Put(1, k + 2, k + 2.0, k + 1.0), Offer::kStored) << k;
  }
  EXPECT_EQ(inbox.next_step(), 9);
  EXPECT_EQ(inbox.Put(1, 11, 11.0, 10.0), Offer::kTooFarAhead) << "past the last step";
  EXPECT_EQ(inbox.Put(1, std::numeric_limits<std::int64_t>::max(), 1.0, 1.0), Offer::kTooFarAhead);
}

TEST(StepInbox, PastAndNegativeStepsAreStaleEvenAtTheExtremes) {
  StepInbox inbox({1}, 5);
  EXPECT_EQ(inbox.Put(1, 4, 1.0, 1.0), Offer::kStale);
  EXPECT_EQ(inbox.Put(1, -7, 1.0, 1.0), Offer::kStale);
  EXPECT_EQ(inbox.Put(1, std::numeric_limits<std::int64_t>::min(), 1.0, 1.0), Offer::kStale);
  EXPECT_FALSE(inbox.Complete());
}

TEST(StepInbox, ASampleWhosePreviousContradictsAHeldValueIsRefusedWhole) {
  StepInbox inbox({1}, 0);
  EXPECT_EQ(inbox.Put(1, 0, 0.5), Offer::kStored);
  EXPECT_EQ(inbox.Put(1, 1, 7.0, 0.25), Offer::kConflict);
  double out = 0;
  inbox.Take(&out);
  EXPECT_EQ(out, 0.5);
  EXPECT_FALSE(inbox.Complete()) << "the step after a contradicting previous was kept";
  EXPECT_EQ(inbox.Put(1, 1, 0.75, 0.5), Offer::kStored) << "the true step 1 is still welcome";
  EXPECT_TRUE(inbox.Complete());
}

TEST(StepInbox, ARepeatedSampleIsADuplicateWhetherHeldOrConsumed) {
  StepInbox inbox({1}, 0);
  EXPECT_EQ(inbox.Put(1, 1, 0.75, 0.5), Offer::kStored);
  EXPECT_EQ(inbox.Put(1, 1, 0.75, 0.5), Offer::kDuplicate);
  double out = 0;
  inbox.Take(&out);
  inbox.Take(&out);
  EXPECT_EQ(inbox.Put(1, 1, 0.75, 0.5), Offer::kStale);
}

TEST(LockstepWindow, IsTwoStepsOnAnUndirectedGraph) {
  const Graph grid = Graph::Grid(3, 3);
  for (int id = 1; id <= grid.size(); ++id) EXPECT_EQ(LockstepWindow(grid, id), 2) << id;
}

TEST(LockstepWindow, FollowsTheShortestReturnPathOnADirectedRing) {
  // A ring 1 -> 2 -> 3 -> 4 -> 1: agent 1 listens to 4, which hears of 1 through 2 and 3.
  const Graph ring = Graph::Parse("agents 4\nsource 1\nedge 2 1\nedge 3 2\nedge 4 3\nedge 1 4\n", "ring");
  EXPECT_EQ(LockstepWindow(ring, 1), 4);
  EXPECT_EQ(LockstepWindow(ring, 3), 4);
}

TEST(LockstepWindow, GrowsWithTheDelay) {
  // D steps late, each link lets a neighbour run D + 1 steps ahead: (d + 1) (D + 1).
  const Graph grid = Graph::Grid(3, 3);
  EXPECT_EQ(LockstepWindow(grid, 5, 2), 6);
  const Graph ring = Graph::Parse("agents 4\nsource 1\nedge 2 1\nedge 3 2\nedge 4 3\nedge 1 4\n", "ring");
  EXPECT_EQ(LockstepWindow(ring, 1, 1), 8);
}

TEST(LockstepWindow, IsUnboundedForANeighbourThatDoesNotDependOnTheAgent) {
  const Graph chain = Graph::Parse("agents 2\nsource 1\nedge 2 1\n", "chain");
  EXPECT_EQ(LockstepWindow(chain, 2), StepInbox::kUnbounded);
}

int CutLinks(const Graph& g, const std::vector<int>& part) {
  int cut = 0;
  for (const AgentRow& r : g.rows())
    for (const InLink& link : r.in) cut += part[r.id - 1] != part[link.from - 1];
  return cut;
}

TEST(PartitionAgents, SplitsThePaperGridInHalvesAlongALine) {
  const Graph g = Graph::Grid(5, 5);
  const std::vector<int> part = PartitionAgents(g, 2);
  int first = 0;
  for (int p : part) first += p == 0;
  EXPECT_TRUE(first == 12 || first == 13) << first;
  // A straight split of a 5x5 grid cuts 5 or 6 of its 40 links (10 or 12 directed in-links);
  // the breadth-first split from the corner cut 16.
  EXPECT_LE(CutLinks(g, part), 12);
}

TEST(PartitionAgents, CutsLargeNetworksAsFewTimesAsTheirShapeAllows) {
  const Graph grid = Graph::Grid(20, 20);
  const std::vector<int> halves = PartitionAgents(grid, 2);
  EXPECT_EQ(std::count(halves.begin(), halves.end(), 0), 200);
  EXPECT_EQ(CutLinks(grid, halves), 40) << "a straight line across: 20 links, both directions";
  // A ring cut into 2 arcs crosses 2 links (each counted in both directions).
  const Graph ring = Graph::Ring(400);
  EXPECT_EQ(CutLinks(ring, PartitionAgents(ring, 2)), 4);
}

TEST(PartitionAgents, IsTheSameEveryTimeAndCoversEveryPart) {
  const Graph g = Graph::Grid(7, 7);
  const std::vector<int> a = PartitionAgents(g, 2), b = PartitionAgents(g, 2);
  EXPECT_EQ(a, b);
  const std::vector<int> four = PartitionAgents(g, 4);
  for (int p = 0; p < 4; ++p) EXPECT_NE(std::count(four.begin(), four.end(), p), 0) << p;
}

}  // namespace

// A vector state's components are one sample: judged, stored and taken whole.
TEST(StepInbox, TakesSamplesOfSeveralComponentsWhole) {
  StepInbox inbox({2, 5}, 0, 1 << 20, StepInbox::kUnbounded, 2);
  const double a[] = {1.0, -1.0}, b[] = {2.0, -2.0}, b_other_y[] = {2.0, -3.0};
  EXPECT_EQ(inbox.Put(2, 0, a, nullptr), StepInbox::Offer::kStored);
  EXPECT_FALSE(inbox.Complete());
  EXPECT_EQ(inbox.Put(5, 0, b, nullptr), StepInbox::Offer::kStored);
  EXPECT_EQ(inbox.Put(5, 0, b, nullptr), StepInbox::Offer::kDuplicate);
  EXPECT_EQ(inbox.Put(5, 0, b_other_y, nullptr), StepInbox::Offer::kConflict) << "y alone differs";
  const double nan_y[] = {3.0, std::nan("")};
  EXPECT_EQ(inbox.Put(2, 1, nan_y, nullptr), StepInbox::Offer::kNotFinite);
  ASSERT_TRUE(inbox.Complete());
  double out[4] = {};
  inbox.Take(out);
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[1], -1.0);
  EXPECT_EQ(out[2], 2.0);
  EXPECT_EQ(out[3], -2.0);
  // Step 2 with its step 1 as `previous`: both held, each with both components.
  const double two[] = {5.0, -5.0}, one[] = {4.0, -4.0};
  EXPECT_EQ(inbox.Put(2, 2, two, one), StepInbox::Offer::kStored);
  EXPECT_EQ(inbox.Put(5, 1, b, nullptr), StepInbox::Offer::kStored);
  ASSERT_TRUE(inbox.Complete());
  inbox.Take(out);
  EXPECT_EQ(out[0], 4.0);
  EXPECT_EQ(out[1], -4.0);
}

}  // namespace dsr
