// The spectral radius of the DSR recursion against simulated decay, and the best beta.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/tuning.hpp"
#include "reference.hpp"

namespace dsr::test {
namespace {

struct DecayCase {
  double beta;
  long long from, to;  ///< the window: late enough for one mode, radius^to far above rounding
};

void PrintTo(const DecayCase& c, std::ostream* out) { *out << "beta " << c.beta; }

// The measured per-step decay of ||Z[k] - Zd 1|| over [from, to]. With beta = 0.95 the dominant
// roots are complex and the norm oscillates (a period of about 130 steps); a damped oscillation
// peaks at the same phase every half period, so the rate is taken between its first and last
// local maxima in the window. Without oscillation it is the ratio of the end points.
double MeasuredRate(const Trajectory& t, long long from, long long to, double zd) {
  auto error = [&](long long k) { return ErrorNorm(t.z[static_cast<size_t>(k)], zd); };
  std::vector<long long> peaks;
  for (long long k = from + 1; k < to; ++k)
    if (error(k) > error(k - 1) && error(k) >= error(k + 1)) peaks.push_back(k);
  if (peaks.size() >= 2) {
    from = peaks.front();
    to = peaks.back();
  }
  EXPECT_GE(to - from, 200) << "window too short to measure a rate";
  EXPECT_GT(error(to), 1e-9 * zd) << "window too late: rounding noise would dominate";
  return std::pow(error(to) / error(from), 1.0 / static_cast<double>(to - from));
}

std::string DecayCaseName(const ::testing::TestParamInfo<DecayCase>& param) {
  return "Beta" + std::to_string(std::lround(param.param.beta * 100));
}

class SpectralDecayTest : public ::testing::TestWithParam<DecayCase> {};

TEST_P(SpectralDecayTest, SimulatedRateMatchesSpectralRadius) {
  const DecayCase c = GetParam();
  const double zd = 0.02;
  const Graph g = Graph::Grid(5, 5);
  const Scenario s = MakeScenarioAtFraction(g, 0.5, c.beta, SourceProfile::Step(zd), c.to);
  const double radius = DsrSpectralRadius(Eigenvalues(PinnedLaplacian(g)), s.gains.gamma, c.beta);
  EXPECT_NEAR(MeasuredRate(Simulate(s), c.from, c.to, zd), radius, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(GridAtHalfGammaBar, SpectralDecayTest,
                         ::testing::Values(DecayCase{0.0, 1500, 2500}, DecayCase{0.5, 1500, 2500},
                                           DecayCase{0.95, 300, 700}),
                         DecayCaseName);

TEST(BestBeta, GridAtThePapersGamma) {
  const auto eigenvalues = Eigenvalues(PinnedLaplacian(Graph::Grid(5, 5)));
  const double gamma = 0.1382;
  const BetaTuning best = BestBeta(eigenvalues, gamma);
  EXPECT_NEAR(best.beta, 0.8975, 0.002);
  EXPECT_DOUBLE_EQ(best.radius, DsrSpectralRadius(eigenvalues, gamma, best.beta));
  EXPECT_LT(best.radius, DsrSpectralRadius(eigenvalues, gamma, 0.95));
  EXPECT_LT(best.radius, DsrSpectralRadius(eigenvalues, gamma, 0.0));
  for (double offset : {-0.01, 0.01})
    EXPECT_LT(best.radius, DsrSpectralRadius(eigenvalues, gamma, best.beta + offset));
}

TEST(SpectralRadius, SingleModeByHand) {
  // One eigenvalue 2, gamma 0.25: mu = 0.5. beta = 0: the root 1 - mu. beta = 1: the roots of
  // z^2 - z + 0.5, |z| = sqrt(0.5).
  EXPECT_DOUBLE_EQ(DsrSpectralRadius({{2.0, 0.0}}, 0.25, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(DsrSpectralRadius({{2.0, 0.0}}, 0.25, 1.0), std::sqrt(0.5));
  // Complex lambda = 1 + i, gamma = 0.5, beta = 0: |1 - 0.5 - 0.5 i| = sqrt(0.5).
  EXPECT_DOUBLE_EQ(DsrSpectralRadius({{1.0, 1.0}}, 0.5, 0.0), std::sqrt(0.5));
}

TEST(PredictedSettlingSteps, CeilOfLogRatio) {
  EXPECT_EQ(PredictedSettlingSteps(0.5), 6);  // 0.5^6 = 0.0156 <= 0.02 < 0.5^5
  EXPECT_EQ(PredictedSettlingSteps(0.9, 0.1), 22);
  EXPECT_FALSE(PredictedSettlingSteps(1.0).has_value());
  EXPECT_FALSE(PredictedSettlingSteps(1.5).has_value());
}

TEST(HeavyBallGains, RealSpectrumOnlyAndTextbookFormula) {
  const auto gains = HeavyBallGains({{1.0, 0.0}, {4.0, 0.0}, {9.0, 0.0}});
  ASSERT_TRUE(gains.has_value());
  EXPECT_DOUBLE_EQ(gains->gamma, 4.0 / 16.0);  // 4 / (sqrt 9 + sqrt 1)^2
  EXPECT_DOUBLE_EQ(gains->beta, 0.25);        // ((3 - 1) / (3 + 1))^2
  EXPECT_FALSE(HeavyBallGains(Eigenvalues(PinnedLaplacian(CycleGraph()))).has_value());
}

}  // namespace
}  // namespace dsr::test
