// Settling step, deviation Delta, Delta*, Zd Delta and the formation, on trajectories by hand.
#include <gtest/gtest.h>

#include <vector>

#include "dsr/core/metrics.hpp"
#include "expect_text.hpp"

namespace dsr::test {
namespace {

Trajectory MakeTrajectory(double dt, std::vector<std::vector<double>> z) {
  Trajectory t;
  t.dt = dt;
  t.zs.assign(z.size(), 0.0);
  t.z = std::move(z);
  return t;
}

TEST(Settling, FirstStepAfterWhichAllStayInTheBand) {
  // zd = 1, band 2%: inside means |z - 1| <= 0.02.
  const Trajectory t = MakeTrajectory(0.1, {{0.0, 0.0},
                                            {0.5, 1.5},
                                            {0.99, 1.01},    // inside, but leaves again
                                            {1.03, 1.0},     // agent 1 outside
                                            {1.01, 0.99},    // inside from here on
                                            {1.0, 1.005}});
  const TransitionMetrics m = ComputeMetrics(t, 1.0);
  EXPECT_TRUE(m.settled);
  EXPECT_EQ(m.settling_steps, 4);
  EXPECT_DOUBLE_EQ(m.settling_time, 0.4);
  // A wider band takes in step 3 too (|1.03 - 1| <= 0.05), but not step 1.
  EXPECT_EQ(ComputeMetrics(t, 1.0, 0.05).settling_steps, 2);
}

TEST(Settling, NotSettledWhenTheLastRowIsOutside) {
  const Trajectory t = MakeTrajectory(0.1, {{0.0, 0.0}, {1.0, 1.0}, {1.0, 1.0}, {1.0, 0.97}});
  const TransitionMetrics m = ComputeMetrics(t, 1.0);
  EXPECT_FALSE(m.settled);
  EXPECT_EQ(m.settling_steps, 0);
  EXPECT_EQ(m.delta_star, 0.0);
  // Delta runs to the horizon: only step 3 has a spread, |1 - 0.985| + |0.97 - 0.985| = 0.03.
  EXPECT_NEAR(m.delta, 0.1 / 1.0 * 0.03, 1e-15);
}

// Two agents, zd = 2, dt = 0.5. Spreads |Z[k] - mean|_1: k=0 {0,0.2}: 0.2 (not counted);
// k=1 {1,3}: 2; k=2 {1.5,2.5}: 1; k=3 {2.01,1.99}: 0.02 (counted); k=4 {2,2.03}: 0.03 (not).
// Settles at k = 3 (tolerance 0.04; 1.5 is outside).
const Trajectory& TwoAgents() {
  static const Trajectory t =
      MakeTrajectory(0.5, {{0.0, 0.2}, {1.0, 3.0}, {1.5, 2.5}, {2.01, 1.99}, {2.0, 2.03}});
  return t;
}

TEST(Deviation, DeltaByHand) {
  const TransitionMetrics m = ComputeMetrics(TwoAgents(), 2.0);
  ASSERT_TRUE(m.settled);
  EXPECT_EQ(m.settling_steps, 3);
  EXPECT_DOUBLE_EQ(m.settling_time, 1.5);
  const double delta = 0.5 / 2.0 * (2.0 + 1.0 + 0.02);  // (dt / Zd) sum_{k=1}^{3}
  EXPECT_NEAR(m.delta, delta, 1e-15);
  EXPECT_NEAR(m.delta_star, delta / 1.5, 1e-15);
  EXPECT_NEAR(m.delta_zd, 2.0 * delta, 1e-15);
  EXPECT_DOUBLE_EQ(m.delta_star, m.delta / m.settling_time);
  EXPECT_DOUBLE_EQ(m.delta_zd, 2.0 * m.delta);
}

TEST(Formation, DistortionFromTheIntegratedVelocities) {
  // X[k+1] = X[k] + dt Z[k]: shifts after each step (0.5 * running sums of Z[0..k]):
  // (0,0.1), (0.5,1.6), (1.25,2.85), (2.255,3.845): distortion from the mean 0.05, 0.55, 0.8,
  // 0.795. Z[4] moves nothing: X is recorded up to X[steps] = X[4].
  const TransitionMetrics m = ComputeMetrics(TwoAgents(), 2.0);
  EXPECT_NEAR(m.formation_distortion_final, 0.795, 1e-12);
  EXPECT_NEAR(m.formation_distortion_peak, 0.8, 1e-12);
}

TEST(MetricsJson, EveryKeyAndNullsWhenNotSettled) {
  const TransitionMetrics settled = ComputeMetrics(TwoAgents(), 2.0);
  const std::string json = MetricsJson(2, 0.5, 0.25, 0.95, settled, {{"extra_key", "7"}});
  for (const char* key : {"n", "gamma_bar", "gamma", "beta", "settled", "settling_steps",
                          "settling_time", "delta", "delta_star", "delta_zd",
                          "formation_distortion_final", "formation_distortion_peak", "extra_key"})
    EXPECT_TRUE(Contains(json, "\"" + std::string(key) + "\": ")) << key;
  EXPECT_TRUE(Contains(json, "\"settled\": true"));
  EXPECT_TRUE(Contains(json, "\"settling_steps\": 3,"));
  EXPECT_TRUE(Contains(json, "\"extra_key\": 7\n}"));

  TransitionMetrics unsettled = settled;
  unsettled.settled = false;
  const std::string null_json = MetricsJson(2, 0.5, 0.25, 0.95, unsettled);
  for (const char* key : {"settling_steps", "settling_time", "delta_star"})
    EXPECT_TRUE(Contains(null_json, "\"" + std::string(key) + "\": null,")) << key;
  EXPECT_TRUE(Contains(null_json, "\"settled\": false"));
}

}  // namespace
}  // namespace dsr::test
