// DsrAgentLaw and the reference simulator against independent matrix forms of the paper's laws.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "dsr/core/dsr_law.hpp"
#include "reference.hpp"

namespace dsr::test {
namespace {

constexpr double kRelative = 1e-12;
constexpr double kZd = 0.02;

struct LawCase {
  std::string name;
  std::function<Graph()> graph;
  std::function<SourceProfile()> profile;
  long long steps;
};

std::vector<LawCase> LawCases() {
  const auto grid = [] { return Graph::Grid(5, 5); };
  const auto step = [] { return SourceProfile::Step(kZd); };
  return {
      {"GridStep", grid, step, 2000},
      {"GridRamp", grid, [] { return SourceProfile::Ramp(kZd, 0.25); }, 2000},
      {"DirectedWeighted", DirectedGraph, step, 2000},
      {"RandomTwelveAgents", [] { return RandomReachableGraph(20240611u, 12); }, step, 2000},
  };
}

void PrintTo(const LawCase& c, std::ostream* out) { *out << c.name; }
std::string LawCaseName(const ::testing::TestParamInfo<LawCase>& param) { return param.param.name; }

class LawTest : public ::testing::TestWithParam<LawCase> {
 protected:
  Scenario MakeCase(double beta) const {
    const LawCase& c = GetParam();
    return MakeScenarioAtFraction(c.graph(), 0.5, beta, c.profile(), c.steps);
  }
};

TEST_P(LawTest, BetaZeroIsTheStandardLaw) {
  const Scenario s = MakeCase(0.0);
  EXPECT_TRUE(MatchesReference(Simulate(s), StandardLawReference(s), kRelative));
}

TEST_P(LawTest, SimulateFollowsTheDsrMatrixRecursion) {
  const Scenario s = MakeCase(0.95);
  const Trajectory t = Simulate(s);
  EXPECT_TRUE(MatchesReference(t, DsrReference(s), kRelative));
  ASSERT_EQ(t.zs.size(), static_cast<size_t>(s.steps + 1));
  for (long long k = 0; k <= s.steps; ++k)
    ASSERT_EQ(t.zs[static_cast<size_t>(k)], s.profile.At(k, s.dt)) << "k = " << k;
}

INSTANTIATE_TEST_SUITE_P(Networks, LawTest, ::testing::ValuesIn(LawCases()), LawCaseName);

TEST(RandomGraph, IsSeededAndNotTrivial) {
  const Graph a = RandomReachableGraph(20240611u, 12), b = RandomReachableGraph(20240611u, 12);
  ASSERT_EQ(a.size(), 12);
  size_t links = 0;
  for (int id = 1; id <= a.size(); ++id) {
    ASSERT_EQ(a.row(id).in.size(), b.row(id).in.size());
    links += a.row(id).in.size();
  }
  EXPECT_GT(links, 11u);  // more than the spanning tree
  EXPECT_EQ(a.initial(), b.initial());
}

// Steps every law once from the common state `z`, as the reference simulator does.
std::vector<double> StepAll(std::vector<DsrAgentLaw>& laws, const std::vector<double>& z,
                            double zs) {
  std::vector<double> next(z.size());
  for (DsrAgentLaw& law : laws) {
    std::vector<double> neighbours;
    for (const InLink& link : law.row().in) neighbours.push_back(z[static_cast<size_t>(link.from - 1)]);
    next[static_cast<size_t>(law.row().id - 1)] = law.Step(neighbours, zs);
  }
  return next;
}

std::vector<std::uint64_t> Bits(const std::vector<double>& values) {
  std::vector<std::uint64_t> bits(values.size());
  std::memcpy(bits.data(), values.data(), values.size() * sizeof(double));
  return bits;
}

TEST(DsrAgentLaw, ResumedFromStateContinuesBitIdentically) {
  const Graph g = DirectedGraph();
  const DsrGains gains{0.3, 0.95};
  const SourceProfile profile = SourceProfile::Ramp(kZd, 0.05);
  const long long resume_at = 37, horizon = 200;

  std::vector<DsrAgentLaw> original;
  for (const AgentRow& r : g.rows()) original.emplace_back(r, gains, g.initial()[static_cast<size_t>(r.id - 1)]);
  std::vector<double> z = g.initial();
  for (long long k = 0; k < resume_at; ++k) z = StepAll(original, z, profile.At(k, kPaperDt));

  std::vector<DsrAgentLaw> resumed;
  for (const DsrAgentLaw& law : original) {
    ASSERT_EQ(law.state().k, resume_at);
    ASSERT_NE(law.state().z, law.state().z_prev);  // the history matters at this point
    resumed.emplace_back(law.row(), gains, law.state());
  }
  std::vector<double> z_resumed = z;
  for (long long k = resume_at; k < horizon; ++k) {
    z = StepAll(original, z, profile.At(k, kPaperDt));
    z_resumed = StepAll(resumed, z_resumed, profile.At(k, kPaperDt));
    ASSERT_EQ(Bits(z_resumed), Bits(z)) << "k = " << k + 1;
  }
  for (size_t i = 0; i < original.size(); ++i) {
    EXPECT_EQ(resumed[i].state().k, horizon);
    EXPECT_EQ(Bits({resumed[i].state().v_prev}), Bits({original[i].state().v_prev}));
  }
}

// At k = 0, v[-1] = v[0] and Z[-1] = Z[0]: the first step is the standard law's, worked by hand.
// Agent 1 of grid:2x2 listens to agents 2 and 3 (K_11 = 2) and not to the source.
TEST(DsrAgentLaw, FirstStepHasNoReinforcement) {
  DsrAgentLaw law(Graph::Grid(2, 2).row(1), DsrGains{0.2, 0.9}, 0.6);
  EXPECT_NEAR(law.Step(std::vector<double>{0.5, 0.5}, 7.0), 0.6 - 0.2 * (2.0 * 0.6 - 1.0), 1e-15);
  // k = 1 (neighbours unchanged): v[1] - v[0] = 2 gamma (Z[1] - Z[0]) and Z[1] - Z[0] = -0.04.
  const double dz = -0.04, v1 = 0.2 * (2.0 * 0.56 - 1.0);
  EXPECT_NEAR(law.Step(std::vector<double>{0.5, 0.5}, 7.0),
              0.56 - (v1 + 0.9 * 0.2 * 2.0 * dz) + 0.9 * dz, 1e-15);
}

}  // namespace
}  // namespace dsr::test
