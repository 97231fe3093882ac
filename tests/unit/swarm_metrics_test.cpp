// The swarm metrics of a vector run on small cases checked by hand: settling per component and
// of the vector, heading lag, turn radius, formation distortion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dsr/core/swarm_metrics.hpp"
#include "dsr/core/vector_scenario.hpp"

namespace dsr::test {
namespace {

// Two agents linked both ways (line:2), velocities in the plane.
struct TwoAgents {
  Graph graph = Graph::Load("line:2");
};

TEST(SwarmMetrics, DistortionIsTheLargestPairDeviationAndItsMean) {
  const TwoAgents two;
  SwarmMetricsAccumulator m(two.graph, 2, 0.5, {1.0, 0.0}, 1);
  const double zs[] = {1.0, 0.0};
  const double rows[3][4] = {{1, 0, 1, 0}, {1, 0, 3, 0}, {1, 0, 1, 0}};
  for (const auto& row : rows) m.Add(zs, row);
  // Shifts: k = 1 both (0.5, 0); k = 2 (1, 0) and (2, 0): deviation 1.
  EXPECT_EQ(m.row_distortion(), 1.0);
  const SwarmMetrics r = m.Result();
  EXPECT_EQ(r.formation_distortion_max, 1.0);
  EXPECT_EQ(r.formation_distortion_mean, 1.0 / 3.0);
  EXPECT_TRUE(r.vector.settled);
  EXPECT_EQ(r.vector.settling_steps, 2);  // agent 2 outside 2% of |Zd| at k = 1
  EXPECT_EQ(r.component[0].settling_steps, 2);
  EXPECT_EQ(r.component[1].settling_steps, 0);
  EXPECT_TRUE(r.aligned);  // every heading 0 from the profile's end
  EXPECT_EQ(r.heading_lag_steps, 0);
  EXPECT_TRUE(std::isinf(r.source_turn_radius));  // a heading that never changes: no turn
}

TEST(SwarmMetrics, HeadingLagAndTurnRadiusOfAQuarterTurn) {
  const TwoAgents two;
  // The source turns from +x to +y at k = 1 (its profile ends at k = 2); agent 2 follows at
  // twice the speed and turns only at k = 3.
  SwarmMetricsAccumulator m(two.graph, 2, 1.0, {0.0, 1.0}, 2);
  const double east[] = {1.0, 0.0}, north[] = {0.0, 1.0};
  const double* zs[5] = {east, north, north, north, north};
  const double rows[5][4] = {{1, 0, 1, 0}, {0, 1, 2, 0}, {0, 1, 2, 0}, {0, 1, 0, 1}, {0, 1, 0, 1}};
  for (int k = 0; k < 5; ++k) m.Add(zs[k], rows[k]);
  const SwarmMetrics r = m.Result();
  ASSERT_TRUE(r.aligned);
  EXPECT_EQ(r.profile_end_step, 2);
  EXPECT_EQ(r.heading_lag_steps, 1);  // misaligned at k = 2, aligned from k = 3
  EXPECT_EQ(r.heading_lag_time, 1.0);
  // One turn of pi/2 each: the source and agent 1 over a step of path 1 (k = 0 to 1), radius
  // 1 / (pi/2); agent 2 over a step of path 2 (k = 2 to 3), radius 2 / (pi/2).
  EXPECT_DOUBLE_EQ(r.source_turn_radius, 2.0 / M_PI);
  EXPECT_DOUBLE_EQ(r.turn_radius[0], 2.0 / M_PI);
  EXPECT_DOUBLE_EQ(r.turn_radius[1], 4.0 / M_PI);
  EXPECT_EQ(r.component[0].settling_steps, 3);  // agent 2's x is 2 at k = 2
  EXPECT_EQ(r.component[1].settling_steps, 3);
  EXPECT_EQ(r.vector.settling_steps, 3);
  // Shifts: k = 2 (1, 1) and (3, 0); k = 3 (1, 2) and (5, 0); k = 4 (1, 3) and (5, 1).
  EXPECT_DOUBLE_EQ(r.formation_distortion_max, std::sqrt(20.0));
  EXPECT_DOUBLE_EQ(r.formation_distortion_mean, (std::sqrt(5.0) + 2.0 * std::sqrt(20.0)) / 5.0);
}

TEST(SwarmMetrics, NeverAlignedSaysSo) {
  const TwoAgents two;
  SwarmMetricsAccumulator m(two.graph, 2, 1.0, {0.0, 1.0}, 1);
  const double north[] = {0.0, 1.0};
  const double rows[2][4] = {{0, 1, 1, 0}, {0, 1, 1, 0}};
  for (const auto& row : rows) m.Add(north, row);
  EXPECT_FALSE(m.Result().aligned);
  EXPECT_FALSE(m.Result().vector.settled);
}

// The DSR turn on the paper's grid: smaller heading lag and distortion than the standard law.
TEST(SwarmMetrics, DsrTurnsTheGridTighterThanTheStandardLaw) {
  auto run = [](double beta) {
    ScenarioOptions o;
    o.dim = 2;
    o.profile = "turn";
    o.beta = beta;
    const VectorScenario v = VectorScenario::Build(o);
    const VectorTrajectory t = Simulate(v);
    SwarmMetricsAccumulator m(v.shared().graph, 2, v.shared().dt, v.Zd(), v.ProfileEndStep());
    std::vector<double> zs, z;
    for (long long k = 0; k <= t.steps(); ++k) t.Row(k, zs, z), m.Add(zs.data(), z.data());
    return m.Result();
  };
  const SwarmMetrics standard = run(0.0), dsr = run(kPaperBeta);
  ASSERT_TRUE(dsr.aligned);
  if (standard.aligned) {
    EXPECT_LT(dsr.heading_lag_steps, standard.heading_lag_steps);
  }
  EXPECT_LT(dsr.formation_distortion_max, standard.formation_distortion_max);
  EXPECT_LT(dsr.formation_distortion_mean, standard.formation_distortion_mean);
}

}  // namespace
}  // namespace dsr::test
