#pragma once
// Independent references for the unit tests: the paper's matrix recursions written with Eigen
// (not through DsrAgentLaw), the test networks, and scenario construction.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "dsr/core/graph.hpp"
#include "dsr/core/profile.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/trajectory.hpp"

namespace dsr::test {

/// Five agents, weighted and directed; the cycle 1 -> 2 -> 3 -> 1 gives K a complex pair.
/// Non-zero initial states.
extern const char* const kDirectedGraphText;
/// The directed 3-cycle 1 -> 2 -> 3 -> 1 with the source on agent 1. An arrow j -> i means agent i
/// listens to j: a_21 = kCycleA, a_32 = kCycleB, a_13 = kCycleC, B_1 = kCycleSource.
extern const char* const kCycleGraphText;
inline constexpr double kCycleA = 1.5, kCycleB = 0.7, kCycleC = 1.2, kCycleSource = 0.8;

Graph DirectedGraph();
Graph CycleGraph();
/// `n` agents with seeded random weights, links and initial states; every agent reachable from
/// the source through a random spanning tree, ids shuffled.
Graph RandomReachableGraph(unsigned seed, int n);

/// A scenario on `graph` with gamma_bar filled in from the core's Lemma 1.
Scenario MakeScenario(const Graph& graph, double gamma, double beta, const SourceProfile& profile,
                      long long steps, double dt = kPaperDt);
/// The same with gamma = fraction * gamma_bar.
Scenario MakeScenarioAtFraction(const Graph& graph, double fraction, double beta,
                                const SourceProfile& profile, long long steps);

/// Z[k], k = 0..steps, of the standard law Z[k+1] = Z[k] - gamma K Z[k] + gamma B Zs[k].
std::vector<Eigen::VectorXd> StandardLawReference(const Scenario& s);
/// Z[k] of the paper's DSR recursion, Z[-1] = Z[0]:
/// Z[k+1] = Z[k] - gamma K (Z[k] + beta (Z[k] - Z[k-1])) + beta (Z[k] - Z[k-1]) + gamma B Zs[k].
std::vector<Eigen::VectorXd> DsrReference(const Scenario& s);

/// Every row k of `t` within `relative` of reference[k] in the max norm, scaled by the
/// reference's own max norm.
::testing::AssertionResult MatchesReference(const Trajectory& t,
                                            const std::vector<Eigen::VectorXd>& reference,
                                            double relative);

/// ||Z[k] - zd 1||_2.
double ErrorNorm(const std::vector<double>& z, double zd);

}  // namespace dsr::test
