// What listeners hold of an agent, and the state a resumed agent continues from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "dsr/core/custody.hpp"
#include "dsr/core/dsr_law.hpp"
#include "dsr/core/scenario.hpp"
#include "reference.hpp"

namespace dsr::test {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(StateCustody, KeepsTheNewestStateAndTheLastValuesContiguous) {
  StateCustody custody(4, 8);
  EXPECT_FALSE(custody.Held().any);
  custody.Hold(0, 1.0, 1.0, 0.0);
  custody.Hold(1, 2.0, 1.0, 0.5);
  custody.Hold(3, 4.0, 3.0, 0.7);  // step 2 lost: its value comes with step 3
  custody.Hold(2, 3.0, 2.0, 0.6);  // late: older than what is held
  custody.Hold(3, 4.0, 3.0, 0.7);  // a repeat
  custody.Hold(4, 5.0, 4.0, std::nan(""));  // not finite: not held
  const HeldState held = custody.Held();
  EXPECT_TRUE(held.any);
  EXPECT_EQ(held.holder, 4);
  EXPECT_EQ(held.state.k, 3);
  EXPECT_EQ(held.state.z_prev, 3.0);
  EXPECT_EQ(held.state.v_prev, 0.7);
  EXPECT_EQ(held.first, 0);
  EXPECT_EQ(held.values, (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
}

TEST(StateCustody, KeepsOnlyItsCapacityAndRestartsAfterAGap) {
  StateCustody custody(0, 4);
  for (int k = 0; k < 10; ++k) custody.Hold(k, k, k - 1, 0.0);
  HeldState held = custody.Held();
  EXPECT_EQ(held.first, 6);
  EXPECT_EQ(held.values, (std::vector<double>{6, 7, 8, 9}));
  custody.Hold(20, 20, 19, 0.0);  // steps 10..18 never came: only 19 and 20 are known
  held = custody.Held();
  EXPECT_EQ(held.first, 19);
  EXPECT_EQ(held.values, (std::vector<double>{19, 20}));
}

TEST(ChooseResumePoint, NobodyHoldingAnythingMeansStartingAtStepZero) {
  std::string error;
  const auto point = ChooseResumePoint({StateCustody(2).Held(), StateCustody(4).Held()}, error);
  ASSERT_TRUE(point) << error;
  EXPECT_EQ(point->state.k, -1);
}

TEST(ChooseResumePoint, RefusesHoldersThatDisagree) {
  StateCustody a(2), b(4);
  a.Hold(5, 1.0, 0.5, 0.1);
  b.Hold(5, 1.0, 0.5, 0.2);  // same step, another v[k-1]
  std::string error;
  EXPECT_FALSE(ChooseResumePoint({a.Held(), b.Held()}, error));
  EXPECT_EQ(error, "agent 2 and agent 4 hold different states for step 5");

  StateCustody c(0), d(6);
  c.Hold(5, 1.0, 0.5, 0.1);
  d.Hold(6, 2.0, -0.5, 0.1);  // says Z[5] = -0.5
  EXPECT_FALSE(ChooseResumePoint({c.Held(), d.Held()}, error));
  EXPECT_EQ(error, "the source and agent 6 hold different values of Z[5]");
}

// The whole point: an agent killed after step K and resumed from what its listeners hold goes on
// bit for bit as if nothing happened, even when the listeners saw different last steps.
TEST(ChooseResumePoint, AResumedAgentContinuesBitForBit) {
  const Scenario s = MakeScenarioAtFraction(Graph::Grid(3, 3), 0.5, 0.95, SourceProfile::Step(0.02), 600);
  const Trajectory reference = Simulate(s);
  const int id = 5;  // the centre: listened to by agents 2, 4, 6 and 8
  const AgentRow& row = s.graph.row(id);
  auto inputs = [&](std::int64_t k) {
    std::vector<double> z;
    for (const InLink& link : row.in) z.push_back(reference.z[static_cast<size_t>(k)][static_cast<size_t>(link.from - 1)]);
    return z;
  };
  const std::int64_t killed_after = 417;
  std::vector<StateCustody> holders;
  for (int listener : s.graph.Listeners(id)) holders.emplace_back(listener, 256);
  DsrAgentLaw law(row, s.gains, s.graph.initial()[static_cast<size_t>(id - 1)]);
  auto publish = [&](size_t to) {
    const DsrState& st = law.state();
    holders[to].Hold(st.k, st.z, st.z_prev, st.v_prev);
  };
  for (std::int64_t k = 0; k <= killed_after; ++k) {
    if (k > 0) law.Step(inputs(k - 1), reference.zs[static_cast<size_t>(k - 1)]);
    for (size_t h = 0; h < holders.size(); ++h) {
      // Listener 0 lost every third sample; listener 1 never got the last one.
      if (h == 0 && k % 3 == 1) continue;
      if (h == 1 && k == killed_after) continue;
      publish(h);
    }
  }
  std::vector<HeldState> held;
  for (const StateCustody& c : holders) held.push_back(c.Held());
  std::string error;
  const auto point = ChooseResumePoint(held, error);
  ASSERT_TRUE(point) << error;
  ASSERT_EQ(point->state.k, killed_after);
  // The values reach back far enough to refill a monitor's record (one batch of 64 and more).
  EXPECT_LE(point->first, killed_after - 128);
  for (size_t m = 0; m < point->values.size(); ++m)
    EXPECT_TRUE(SameBits(point->values[m],
                         reference.z[static_cast<size_t>(point->first) + m][static_cast<size_t>(id - 1)]));

  DsrAgentLaw resumed(row, s.gains, point->state);
  for (std::int64_t k = killed_after; k < s.steps; ++k) {
    const double z = resumed.Step(inputs(k), reference.zs[static_cast<size_t>(k)]);
    ASSERT_TRUE(SameBits(z, reference.z[static_cast<size_t>(k + 1)][static_cast<size_t>(id - 1)])) << "step " << k + 1;
  }
}

}  // namespace
}  // namespace dsr::test
