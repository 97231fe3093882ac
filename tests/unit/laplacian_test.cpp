// The pinned Laplacian K, the source vector B, and Lemma 1's bound gamma_bar.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/metrics.hpp"
#include "reference.hpp"

namespace dsr::test {
namespace {

void ExpectInverseKTimesBIsOnes(const Graph& g) {
  const Eigen::VectorXd x = PinnedLaplacian(g).fullPivLu().solve(SourceVector(g));
  EXPECT_LE((x - Eigen::VectorXd::Ones(g.size())).lpNorm<Eigen::Infinity>(), 1e-12)
      << g.name() << ": K^-1 B = " << x.transpose();
}

TEST(PinnedLaplacian, InverseKTimesBIsOnesOnGrid) { ExpectInverseKTimesBIsOnes(Graph::Grid(5, 5)); }

TEST(PinnedLaplacian, InverseKTimesBIsOnesOnDirectedWeightedGraph) {
  ExpectInverseKTimesBIsOnes(DirectedGraph());
}

// The directed test network is what the law tests need it to be.
TEST(PinnedLaplacian, DirectedGraphHasComplexEigenvaluesAndInitialStates) {
  const Graph g = DirectedGraph();
  const auto eigenvalues = Eigenvalues(PinnedLaplacian(g));
  EXPECT_TRUE(std::any_of(eigenvalues.begin(), eigenvalues.end(),
                          [](const std::complex<double>& l) { return std::abs(l.imag()) > 0.1; }));
  EXPECT_TRUE(std::all_of(g.initial().begin(), g.initial().end(), [](double z) { return z != 0.0; }));
}

TEST(PinnedLaplacian, EntriesOfTheCycle) {
  const Eigen::MatrixXd k = PinnedLaplacian(CycleGraph());
  Eigen::MatrixXd expected(3, 3);
  expected << kCycleC + kCycleSource, 0.0, -kCycleC,  //
      -kCycleA, kCycleA, 0.0,                         //
      0.0, -kCycleB, kCycleB;
  EXPECT_EQ(k, expected) << k;
  EXPECT_EQ(SourceVector(CycleGraph()), Eigen::Vector3d(kCycleSource, 0.0, 0.0));
}

TEST(LemmaOne, GammaBarOfTheFiveByFiveGrid) {
  const auto eigenvalues = Eigenvalues(PinnedLaplacian(Graph::Grid(5, 5)));
  for (const std::complex<double>& lambda : eigenvalues) EXPECT_EQ(lambda.imag(), 0.0);
  EXPECT_NEAR(GammaBar(eigenvalues), 0.2763, 5e-5);  // the paper's value
}

// det(K - l I) of the cycle, expanded by hand along the first row.
std::complex<double> CycleCharacteristic(std::complex<double> l) {
  return (kCycleC + kCycleSource - l) * (kCycleA - l) * (kCycleB - l) - kCycleA * kCycleB * kCycleC;
}

TEST(LemmaOne, DirectedCycleHasComplexEigenvaluesAndTheirBound) {
  const auto eigenvalues = Eigenvalues(PinnedLaplacian(CycleGraph()));
  ASSERT_EQ(eigenvalues.size(), 3u);
  std::complex<double> sum = 0.0, product = 1.0;
  double by_hand = std::numeric_limits<double>::infinity();
  int complex_count = 0;
  for (const std::complex<double>& l : eigenvalues) {
    EXPECT_LT(std::abs(CycleCharacteristic(l)), 1e-12) << "not a root: " << l;
    if (std::abs(l.imag()) > 1e-3) ++complex_count;
    sum += l;
    product *= l;
    by_hand = std::min(by_hand, 2.0 * l.real() / (l.real() * l.real() + l.imag() * l.imag()));
  }
  EXPECT_EQ(complex_count, 2) << "expected a complex-conjugate pair";
  EXPECT_NEAR(sum.real(), kCycleA + kCycleB + kCycleC + kCycleSource, 1e-12);  // trace
  EXPECT_NEAR(product.real(), kCycleA * kCycleB * kCycleSource, 1e-12);      // det K
  EXPECT_NEAR(GammaBar(eigenvalues), by_hand, 1e-15);
  // The bound comes from the complex pair, not from 2 / (the real eigenvalue).
  for (const std::complex<double>& l : eigenvalues) {
    if (l.imag() == 0.0) {
      EXPECT_GT(2.0 / l.real(), GammaBar(eigenvalues) * 1.5);
    }
  }
}

// Below the bound the step response settles; just above it (beta = 0) the error grows.
TEST(LemmaOne, BoundIsSharpOnTheDirectedCycle) {
  const Graph g = CycleGraph();
  const double zd = 0.02;
  const Trajectory stable = Simulate(MakeScenarioAtFraction(g, 0.9, 0.0, SourceProfile::Step(zd), 500));
  const TransitionMetrics m = ComputeMetrics(stable, zd);
  EXPECT_TRUE(m.settled);
  EXPECT_LT(ErrorNorm(stable.z.back(), zd), 1e-10);

  const Trajectory unstable =
      Simulate(MakeScenarioAtFraction(g, 1.02, 0.0, SourceProfile::Step(zd), 500));
  EXPECT_FALSE(ComputeMetrics(unstable, zd).settled);
  EXPECT_GT(ErrorNorm(unstable.z.back(), zd), 1e3 * ErrorNorm(unstable.z.front(), zd));
}

}  // namespace
}  // namespace dsr::test
