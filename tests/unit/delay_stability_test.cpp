// The delayed recursion's spectral radius (the companion matrix), the stability check of
// Scenario::Build, and the delay-aware tuning against simulated settling.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/tuning.hpp"
#include "expect_text.hpp"
#include "reference.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

constexpr double kZd = 0.02;

Graph Directed6() { return Graph::LoadFile(DSR_TEST_DATA "/directed6.txt"); }

TEST(DelayedRecursion, AtZeroDelayTheCompanionHasThePerModeRadius) {
  for (const Graph& g : {Graph::Grid(5, 5), Directed6()}) {
    const Eigen::MatrixXd k = PinnedLaplacian(g);
    const double gamma = GammaBar(Eigenvalues(k)) / 2.0;
    const DelayedRecursion recursion(k, 0);
    for (double beta : {0.0, 0.5, 0.95, 1.2}) {
      const Eigen::EigenSolver<Eigen::MatrixXd> solver(recursion.Companion(gamma, beta), false);
      EXPECT_NEAR(solver.eigenvalues().cwiseAbs().maxCoeff(), recursion.SpectralRadius(gamma, beta), 1e-9)
          << g.name() << ", beta " << beta;
    }
  }
}

// The per-step decay of ||Z[k] - Zd 1|| between the first and last local maxima of [from, to]
// (a damped oscillation peaks at the same phase), or between the end points without any.
double MeasuredRate(const Trajectory& t, long long from, long long to) {
  auto error = [&](long long k) { return ErrorNorm(t.z[static_cast<size_t>(k)], kZd); };
  std::vector<long long> peaks;
  for (long long k = from + 1; k < to; ++k)
    if (error(k) > error(k - 1) && error(k) >= error(k + 1)) peaks.push_back(k);
  if (peaks.size() >= 2) from = peaks.front(), to = peaks.back();
  EXPECT_GE(to - from, 200) << "window too short to measure a rate";
  EXPECT_GT(error(to), 1e-9 * kZd) << "window too late: rounding noise would dominate";
  return std::pow(error(to) / error(from), 1.0 / static_cast<double>(to - from));
}

TEST(DelayedRecursion, ItsRadiusIsTheSimulatedDecay) {
  const struct {
    int delay;
    double beta;
    long long from, to;
  } cases[] = {{1, 0.0, 2000, 3500}, {2, 0.0, 2000, 3500}, {1, 0.6, 1500, 3000}, {2, 0.4, 2000, 3500}};
  const Graph g = Graph::Grid(5, 5);
  for (const auto& c : cases) {
    Scenario s = MakeScenarioAtFraction(g, 0.5, c.beta, SourceProfile::Step(kZd), c.to);
    s.delivery.delay_steps = c.delay;
    const double radius = DelayedRecursion(PinnedLaplacian(g), c.delay).SpectralRadius(s.gains.gamma, c.beta);
    EXPECT_NEAR(MeasuredRate(Simulate(s), c.from, c.to), radius, 1e-3) << "D = " << c.delay << ", beta " << c.beta;
  }
}

ScenarioOptions Options(double beta, int delay) {
  ScenarioOptions o;
  o.beta = beta;
  o.delay_steps = delay;
  return o;
}

// `message` names `beta` as the largest stable one, and it is: stable, and 1e-4 more is not.
void ExpectLargestStableBetaNamed(const std::string& message, const Graph& g, double gamma, int delay, double given) {
  const DelayedRecursion recursion(PinnedLaplacian(g), delay);
  const auto largest = LargestStableBeta(recursion, gamma, given);
  ASSERT_TRUE(largest.has_value());
  EXPECT_LT(recursion.SpectralRadius(gamma, *largest), 1.0);
  EXPECT_GE(recursion.SpectralRadius(gamma, *largest + 1e-4), 1.0);
  EXPECT_TRUE(Contains(message, "the largest stable beta for gamma " + FormatShort(gamma) + " and delay " +
                                    std::to_string(delay) + " is " + FormatShort(*largest)));
}

TEST(StabilityCheck, RefusesABetaThatDiverges) {
  const Scenario plain = Scenario::Build(ScenarioOptions{});
  const std::string message = InvalidArgumentMessage([] { Scenario::Build(Options(1.5, 0)); });
  const double radius = DelayedRecursion(PinnedLaplacian(plain.graph), 0).SpectralRadius(plain.gains.gamma, 1.5);
  EXPECT_TRUE(Contains(message, "--beta 1.5 (gamma " + FormatShort(plain.gains.gamma) +
                                    "): the recursion's spectral radius is " + FormatShort(radius) + " >= 1 (unstable)"));
  EXPECT_TRUE(Contains(message, "(use --allow-unstable to run anyway)"));
  EXPECT_EQ(message.find('\n'), std::string::npos);
  ExpectLargestStableBetaNamed(message, plain.graph, plain.gains.gamma, 0, 1.5);
}

TEST(StabilityCheck, RefusesTheBetaADelayMakesDiverge) {
  const Scenario plain = Scenario::Build(ScenarioOptions{});
  const std::string message = InvalidArgumentMessage([] { Scenario::Build(Options(0.95, 1)); });
  EXPECT_TRUE(Contains(message, "--beta 0.95 (gamma " + FormatShort(plain.gains.gamma) + ") with --delay-steps 1"));
  ExpectLargestStableBetaNamed(message, plain.graph, plain.gains.gamma, 1, 0.95);
  ScenarioOptions anyway = Options(0.95, 1);
  anyway.allow_unstable = true;
  EXPECT_EQ(Scenario::Build(anyway).gains.beta, 0.95);
  EXPECT_EQ(Scenario::Build(Options(0.0, 4)).delivery.delay_steps, 4);  // the standard law stays stable
}

// Five agents, all linked and all pinned: K = 6 I - ones (K_ii = 5), gamma_bar = 2/6. At gamma =
// 0.3 the undelayed standard law is stable (1 - gamma lambda = 0.7 and -0.8), but one step late
// its mode of all agents alike is Z[k+1] = (1 - 5 gamma) Z[k] + 4 gamma Z[k-1], that is
// z^2 + 0.5 z - 1.2 = 0, with a root at -1.37: beta = 0 is unstable.
TEST(StabilityCheck, SaysSoWhenEvenTheStandardLawIsUnstable) {
  std::string text = "agents 5\n";
  for (int i = 1; i <= 5; ++i) {
    text += "source " + std::to_string(i) + " 1\n";
    for (int j = 1; j <= 5; ++j)
      if (i != j) text += "edge " + std::to_string(i) + " " + std::to_string(j) + " 1\n";
  }
  TempDir dir;
  ScenarioOptions o = Options(0.0, 1);
  o.graph = dir.Write("complete5.txt", text);
  o.gamma = 0.3;
  const std::string message = InvalidArgumentMessage([&] { Scenario::Build(o); });
  EXPECT_TRUE(Contains(message, "beta = 0 is unstable too for gamma 0.3 and delay 1: lower --gamma"));
  o.delay_steps = 0;
  EXPECT_EQ(Scenario::Build(o).gains.gamma, 0.3);
}

TEST(StabilityCheck, ChecksEveryDelayOfADistribution) {
  TempDir dir;
  ScenarioOptions o = Options(0.95, 0);
  o.delay_dist = dir.Write("delays.txt", "0.5\n0.5\n");
  const std::string message = InvalidArgumentMessage([&] { Scenario::Build(o); });
  EXPECT_TRUE(Contains(message, "with --delay-dist " + o.delay_dist + ": the recursion's spectral radius at a delay of 1 steps is"));
  EXPECT_TRUE(Contains(message, "and every delay of " + o.delay_dist + " is"));
  o.beta = 0.5;
  EXPECT_EQ(Scenario::Build(o).delivery.delay_pmf, (std::vector<double>{0.5, 0.5}));
}

// The settling steps of grid:5x5's step response at gamma_bar / 2 with `beta`, D steps late; a
// horizon past it counts as not settled.
long long Settling(int delay, double beta, long long horizon) {
  ScenarioOptions o = Options(beta, delay);
  o.steps = horizon;
  o.allow_unstable = true;
  const Scenario s = Scenario::Build(o);
  const TransitionMetrics m = ComputeMetrics(Simulate(s), s.zd());
  return m.settled ? m.settling_steps : horizon + 1;
}

TEST(DelayedTuning, TheTunedBetaSettlesNearTheBestOfAFineSweep) {
  const Scenario plain = Scenario::Build(ScenarioOptions{});
  const long long horizon = 3000;
  for (int delay : {1, 2}) {
    long long best = horizon + 1;
    double best_beta = 0.0;
    for (int i = 0; i < 100; ++i) {
      const long long steps = Settling(delay, i / 100.0, horizon);
      if (steps < best) best = steps, best_beta = i / 100.0;
    }
    ASSERT_LE(best, horizon) << "nothing settles at D = " << delay;
    const BetaTuning tuned = BestDelayedBeta(DelayedRecursion(PinnedLaplacian(plain.graph), delay), plain.gains.gamma);
    const long long steps = Settling(delay, tuned.beta, horizon);
    EXPECT_LE(static_cast<double>(steps), 1.1 * static_cast<double>(best)) << "D = " << delay << ": tuned beta " << tuned.beta << " settles in " << steps
                                 << ", the sweep's best beta " << best_beta << " in " << best;
  }
}

TEST(DelayedTuning, FreeGammaDoesNoWorseThanTheFixedOne) {
  const Scenario plain = Scenario::Build(ScenarioOptions{});
  const DelayedRecursion recursion(PinnedLaplacian(plain.graph), 1);
  const GainTuning free = BestDelayedGains(recursion, plain.gamma_bar);
  EXPECT_GT(free.gamma, 0.0);
  EXPECT_LT(free.gamma, plain.gamma_bar);
  EXPECT_NEAR(recursion.SpectralRadius(free.gamma, free.beta), free.radius, 1e-12);
  EXPECT_LE(free.radius, BestDelayedBeta(recursion, plain.gains.gamma).radius + 1e-12);
}

}  // namespace
}  // namespace dsr::test
