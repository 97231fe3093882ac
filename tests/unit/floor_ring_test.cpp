// dsr-floor's ring (bench/floor_ring.hpp): which slot holds which step, and that the two waits
// it prescribes (for the in-neighbours' step, for the listeners before a slot is overwritten)
// never let a reader see another step than the one it wants and never deadlock, in any order
// of the agents' actions.
#include "floor_ring.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include "dsr/core/graph.hpp"

namespace {

using dsr::bench::BitsHash;
using dsr::bench::FloorRing;

TEST(FloorRing, SlotsAndWaitsOfAnImmediateDelivery) {
  const FloorRing ring(FloorRing::DepthFor(0), 0);
  EXPECT_EQ(ring.depth(), 4);
  EXPECT_EQ(ring.Slot(0), 0);
  EXPECT_EQ(ring.Slot(5), 1);
  EXPECT_EQ(ring.NeededBefore(0), 0);
  EXPECT_EQ(ring.NeededBefore(7), 7);
  // Step 9 overwrites step 5, which a listener reads to step 5 -> 6: it must have published 6.
  EXPECT_EQ(ring.ListenersBefore(9), 6);
  EXPECT_LE(ring.ListenersBefore(3), 0);  // slot 3 held nothing yet
}

TEST(FloorRing, ADelayedDeliveryReadsOlderStepsAndKeepsThemLonger) {
  const FloorRing ring(FloorRing::DepthFor(2), 2);
  EXPECT_EQ(ring.depth(), 6);
  EXPECT_EQ(ring.NeededBefore(1), 0);
  EXPECT_EQ(ring.NeededBefore(10), 8);
  // Step 12 overwrites step 6, read to step 8 -> 9 at the earliest.
  EXPECT_EQ(ring.ListenersBefore(12), 9);
}

TEST(FloorRing, RefusesADepthThatCanDeadlock) {
  EXPECT_THROW(FloorRing(2, 1), std::invalid_argument);
  EXPECT_THROW(FloorRing(4, -1), std::invalid_argument);
  EXPECT_NO_THROW(FloorRing(3, 1));
}

TEST(BitsHash, TellsValuesThatCompareEqualApart) {
  BitsHash zero, negative_zero, same;
  zero.Add(0.0);
  negative_zero.Add(-0.0);
  same.Add(0.0);
  EXPECT_NE(zero.value(), negative_zero.value());
  EXPECT_EQ(zero.value(), same.value());
}

// Every agent of `graph` as dsr-floor's loop, one action at a time: read the next input sample
// it needs (if published), or write its next step (if every listener allows it). The actions of
// all agents interleave in a seeded random order. Each ring slot holds the step written into it;
// a read must find the step it wants there. Returns false on a deadlock.
bool RunInAnyOrder(const dsr::Graph& graph, const FloorRing& ring, std::int64_t steps, unsigned seed) {
  const int n = graph.size();
  struct Agent {
    std::vector<int> in, listeners;
    std::vector<std::int64_t> pushed;  // per in-neighbour: the last step read
    std::int64_t published = 0;
  };
  std::vector<Agent> agents(static_cast<size_t>(n));
  std::vector<std::vector<std::int64_t>> slots(static_cast<size_t>(n), std::vector<std::int64_t>(ring.depth(), -1));
  for (int id = 1; id <= n; ++id) {
    Agent& a = agents[static_cast<size_t>(id - 1)];
    for (const dsr::InLink& link : graph.row(id).in) a.in.push_back(link.from);
    a.listeners = graph.Listeners(id);
    a.pushed.assign(a.in.size(), -1);
    slots[static_cast<size_t>(id - 1)][0] = 0;  // step 0, known to all
  }
  auto of = [&](int id) -> Agent& { return agents[static_cast<size_t>(id - 1)]; };
  // Agent `id`'s next action, done if it can be; whether it could.
  auto act = [&](int id) {
    Agent& a = of(id);
    const std::int64_t k = a.published;
    if (k == steps) return false;
    for (size_t m = 0; m < a.in.size(); ++m) {
      if (a.pushed[m] >= ring.NeededBefore(k)) continue;
      const std::int64_t want = a.pushed[m] + 1;
      if (of(a.in[m]).published < want) return false;
      EXPECT_EQ(slots[static_cast<size_t>(a.in[m] - 1)][static_cast<size_t>(ring.Slot(want))], want)
          << "agent " << id << " read agent " << a.in[m] << "'s slot for step " << want;
      a.pushed[m] = want;
      return true;
    }
    for (int listener : a.listeners)
      if (of(listener).published < ring.ListenersBefore(k + 1)) return false;
    slots[static_cast<size_t>(id - 1)][static_cast<size_t>(ring.Slot(k + 1))] = k + 1;
    a.published = k + 1;
    return true;
  };
  std::mt19937 order(seed);
  std::vector<int> ids(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ids[static_cast<size_t>(i)] = i + 1;
  while (true) {
    std::shuffle(ids.begin(), ids.end(), order);
    bool acted = false;
    for (int id : ids)
      if (act(id)) {
        acted = true;
        break;
      }
    if (acted) continue;
    for (const Agent& a : agents)
      if (a.published != steps) return false;
    return true;
  }
}

TEST(FloorRing, NoReaderSeesAnotherStepAndNothingDeadlocksInAnyOrder) {
  for (const char* spec : {"grid:3x3", "ring:5", "star:6", "digraph:8:0.3:4"}) {
    const dsr::Graph graph = dsr::Graph::Load(spec);
    for (int delay : {0, 1, 3}) {
      // The smallest depth allowed and the one dsr-floor uses.
      for (int depth : {delay + 2, FloorRing::DepthFor(delay)}) {
        const FloorRing ring(depth, delay);
        for (unsigned seed = 1; seed <= 5; ++seed)
          EXPECT_TRUE(RunInAnyOrder(graph, ring, 60, seed))
              << spec << ", delay " << delay << ", depth " << depth << ", seed " << seed << ": deadlock";
      }
    }
  }
}

}  // namespace
