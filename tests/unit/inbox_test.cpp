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

TEST(PartitionAgents, IsTheSameEveryTimeAndCoversEveryPart) {
  const Graph g = Graph::Grid(7, 7);
  const std::vector<int> a = PartitionAgents(g, 2), b = PartitionAgents(g, 2);
  EXPECT_EQ(a, b);
  const std::vector<int> four = PartitionAgents(g, 4);
  for (int p = 0; p < 4; ++p) EXPECT_NE(std::count(four.begin(), four.end(), p), 0) << p;
}

}  // namespace
}  // namespace dsr
