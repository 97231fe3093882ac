// Vector runs (--dim 2 or 3): each component equals the scalar run of that component's source
// to the last bit, the turn profile, D-column profile files, the CSV contract and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "dsr/core/profile.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/vector_scenario.hpp"
#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameBits(const Trajectory& a, const Trajectory& b) {
  ASSERT_EQ(a.steps(), b.steps());
  ASSERT_EQ(a.agents(), b.agents());
  for (long long k = 0; k <= a.steps(); ++k) {
    const auto row = static_cast<size_t>(k);
    ASSERT_TRUE(SameBits(a.zs[row], b.zs[row])) << "Zs at k = " << k;
    for (size_t i = 0; i < a.z[row].size(); ++i)
      ASSERT_TRUE(SameBits(a.z[row][i], b.z[row][i])) << "agent " << i + 1 << " at k = " << k;
  }
}

ScenarioOptions Vector(const std::string& graph, int dim, std::vector<double> zd) {
  ScenarioOptions o;
  o.graph = graph;
  o.dim = dim;
  o.zd = zd.front();
  o.zd_components = std::move(zd);
  o.steps = 400;
  return o;
}

// Every component of a step or ramp run against the scalar run whose --zd is that component.
void ExpectComponentsAreScalarRuns(const ScenarioOptions& o) {
  const VectorScenario v = VectorScenario::Build(o);
  const VectorTrajectory t = Simulate(v);
  ASSERT_EQ(t.dim(), o.dim);
  for (int c = 0; c < o.dim; ++c) {
    ScenarioOptions scalar = o;
    scalar.dim = 1;
    scalar.zd_components.clear();
    scalar.zd = o.zd_components[static_cast<size_t>(c)];
    SCOPED_TRACE(std::string("component ") + ComponentName(c));
    ExpectSameBits(t.components[static_cast<size_t>(c)], Simulate(Scenario::Build(scalar)));
  }
}

TEST(VectorScenario, EachComponentIsTheScalarRunOfItsSource) {
  for (const std::string& graph : std::vector<std::string>{"grid:3x3", "grid:5x5", std::string(DSR_TEST_DATA) + "/directed6.txt"})
    for (int delay : {0, 2}) {
      SCOPED_TRACE(graph + " delay " + std::to_string(delay));
      ScenarioOptions two = Vector(graph, 2, {0.02, -0.015});
      two.delay_steps = delay;
      two.beta = delay == 0 ? kPaperBeta : 0.4;  // stable with the delay on every graph here
      ExpectComponentsAreScalarRuns(two);
      ScenarioOptions three = Vector(graph, 3, {0.02, 0.5, -3.0});
      three.delay_steps = delay;
      three.beta = two.beta;
      three.profile = "ramp";
      ExpectComponentsAreScalarRuns(three);
    }
}

TEST(VectorScenario, LossDrawsAreTheScalarRunsToo) {
  ScenarioOptions o = Vector("grid:3x3", 2, {0.02, 0.01});
  o.loss = 0.2;
  o.seed = 7;
  ExpectComponentsAreScalarRuns(o);
}

TEST(VectorScenario, TurnStartsTheFlockAtTheSourceVelocity) {
  ScenarioOptions o = Vector("grid:3x3", 2, {0.03, 0.04});  // speed 0.05
  o.profile = "turn";
  o.turn_angle = 90.0;
  o.ramp_time = 0.1;
  const VectorScenario v = VectorScenario::Build(o);
  ASSERT_TRUE(v.turn);
  const VectorTrajectory t = Simulate(v);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(t.components[0].z[0][static_cast<size_t>(i)], 0.05);
    EXPECT_EQ(t.components[1].z[0][static_cast<size_t>(i)], 0.0);
  }
  EXPECT_EQ(t.components[0].zs[0], 0.05);
  EXPECT_EQ(v.ProfileEndStep(), static_cast<long long>(std::ceil(0.1 / kPaperDt)));
  EXPECT_NEAR(v.Zd()[0], 0.0, 1e-15);
  EXPECT_NEAR(v.Zd()[1], 0.05, 1e-15);
  // The x component is the scalar run of its own source from the same start.
  ScenarioOptions scalar = o;
  scalar.dim = 1, scalar.zd_components.clear(), scalar.profile = "step", scalar.zd = 1.0;
  Scenario x = Scenario::Build(scalar);
  x.profile = SourceProfile::TurnComponent(0.05, 90.0, 0.1, 0);
  x.graph = x.graph.WithInitialStates(std::vector<double>(9, 0.05));
  ExpectSameBits(t.components[0], Simulate(x));
}

TEST(VectorScenario, ProfileFileWithDColumns) {
  const TempDir dir;
  const std::string path = dir.Write("v.csv", "time,x,y\n0,0,0\n0.1,1,-1\n");
  ScenarioOptions o = Vector("grid:3x3", 2, {0.02});
  o.zd_components.clear();
  o.profile = "csv:" + path;
  const VectorScenario v = VectorScenario::Build(o);
  EXPECT_EQ(v.Zd(), (std::vector<double>{1.0, -1.0}));
  EXPECT_EQ(v.components[1].profile.At(static_cast<long long>(std::round(0.05 / kPaperDt)), kPaperDt),
            SourceProfile::Table({{0.0, 0.0}, {0.1, -1.0}}, "y").At(static_cast<long long>(std::round(0.05 / kPaperDt)),
                                                                      kPaperDt));
  const std::string bad = dir.Write("bad.csv", "time,x,y\n0,0,0\n0.1,1\n");
  o.profile = "csv:" + bad;
  EXPECT_EQ(InvalidArgumentMessage([&] { VectorScenario::Build(o); }),
            bad + ":3: expected 'time,x,y' (3 columns for --dim 2), got 2");
  o.dim = 3;
  o.profile = "csv:" + path;
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { VectorScenario::Build(o); }),
                       path + ":1: expected 'time,x,y,z' (4 columns for --dim 3)"));
}

TEST(VectorScenario, BadInputNamesTheOption) {
  ScenarioOptions o = Vector("grid:3x3", 2, {0.02, 0.01, 0.0});
  EXPECT_EQ(InvalidArgumentMessage([&] { VectorScenario::Build(o); }), "--zd: --dim 2 needs 2 components X,Y, got 3");
  o = Vector("grid:3x3", 3, {0.02});
  o.zd_components.clear();
  EXPECT_EQ(InvalidArgumentMessage([&] { VectorScenario::Build(o); }),
            "--zd: --dim 3 needs 3 components X,Y,Z, got 1");
  o = Vector("grid:3x3", 4, {0.02, 0.0, 0.0});
  EXPECT_EQ(InvalidArgumentMessage([&] { VectorScenario::Build(o); }), "--dim: expected 1..3, got 4");
  o = Vector("grid:3x3", 2, {0.0, 0.0});
  o.profile = "turn";
  EXPECT_EQ(InvalidArgumentMessage([&] { VectorScenario::Build(o); }), "--zd: a turn needs a non-zero speed |zd|");
  o = Vector("grid:3x3", 2, {0.02, 0.0});
  o.profile = "turn";
  o.turn_angle = 400.0;
  EXPECT_EQ(InvalidArgumentMessage([&] { VectorScenario::Build(o); }), "--turn-angle: expected degrees in [-360, 360], got 400");
  o.profile = "spiral";
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { VectorScenario::Build(o); }), "--profile: unknown profile 'spiral'"));
}

TEST(VectorScenario, ScalarBuildRefusesWhatOnlyVectorsHave) {
  ScenarioOptions o;
  o.dim = 2;
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Scenario::Build(o); }), "--dim 2: vector states run in dsr-sim and the lockstep network, not here"));
  o.dim = 1;
  o.zd_components = {0.02, 0.01};
  EXPECT_EQ(InvalidArgumentMessage([&] { Scenario::Build(o); }), "--zd: 2 components given for --dim 1 (give one value)");
  o.zd_components.clear();
  o.profile = "turn";
  EXPECT_EQ(InvalidArgumentMessage([&] { Scenario::Build(o); }), "--profile turn: needs --dim 2 or 3");
}

TEST(VectorCsv, HeaderAndRowsFollowTheContract) {
  EXPECT_EQ(VectorCsvHeader(2, 2), "step,t,zs_x,zs_y,z1_x,z1_y,z2_x,z2_y");
  EXPECT_EQ(VectorCsvHeader(1, 3), "step,t,zs_x,zs_y,zs_z,z1_x,z1_y,z1_z");
  const double zs[] = {1.0, 2.0};
  const double z[] = {0.5, -0.25, 3.0, 0.1};
  EXPECT_EQ(VectorCsvRow(2, 0.5, zs, z, 2, 2), "2,1,1,2,0.5,-0.25,3,0.10000000000000001");
  ScenarioOptions o = Vector("grid:3x3", 2, {0.02, 0.01});
  o.steps = 3;
  std::ostringstream csv;
  WriteCsv(Simulate(VectorScenario::Build(o)), csv);
  std::istringstream lines(csv.str());
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, VectorCsvHeader(9, 2));
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 4);
}

TEST(TurnProfile, HeadingFollowsTheRampShapeAtConstantSpeed) {
  const double dt = 0.125, ramp_time = 1.0;  // tau = k / 8
  const SourceProfile x = SourceProfile::TurnComponent(2.0, 90.0, ramp_time, 0);
  const SourceProfile y = SourceProfile::TurnComponent(2.0, 90.0, ramp_time, 1);
  const SourceProfile z = SourceProfile::TurnComponent(2.0, 90.0, ramp_time, 2);
  EXPECT_EQ(x.kind(), SourceProfile::Kind::kTurn);
  EXPECT_EQ(x.At(0, dt), 2.0);
  EXPECT_EQ(y.At(0, dt), 0.0);
  // Halfway the heading is 45 degrees (the ramp's shape is 1/2 at tau = 1/2).
  EXPECT_NEAR(x.At(4, dt), 2.0 * std::cos(M_PI / 4), 1e-15);
  EXPECT_NEAR(y.At(4, dt), 2.0 * std::sin(M_PI / 4), 1e-15);
  for (long long k = 0; k <= 10; ++k) {
    EXPECT_NEAR(std::hypot(x.At(k, dt), y.At(k, dt)), 2.0, 1e-15);
    EXPECT_EQ(z.At(k, dt), 0.0);
  }
  EXPECT_EQ(x.Final(), x.At(8, dt));
  EXPECT_EQ(y.Final(), y.At(100, dt));
  EXPECT_NEAR(y.Final(), 2.0, 1e-15);
  EXPECT_EQ(x.EndStep(dt), 8);
  EXPECT_EQ(SourceProfile::Step(1.0).EndStep(dt), 1);
}

}  // namespace
}  // namespace dsr::test

namespace dsr::test {
namespace {

TEST(GraphPositions, AFileMayPlaceEveryAgent) {
  const Graph g = Graph::Parse("agents 2\nlink 1 2\nsource 2\nposition 1 0.5 -1\nposition 2 3 4\n", "g.txt");
  EXPECT_EQ(g.PositionX(1), 0.5);
  EXPECT_EQ(g.PositionY(1), -1.0);
  EXPECT_EQ(g.PositionX(2), 3.0);
  EXPECT_EQ(g.PositionY(2), 4.0);
  EXPECT_EQ(InvalidArgumentMessage([] { Graph::Parse("agents 2\nlink 1 2\nsource 2\nposition 2 3 4\n", "g.txt"); }),
            "g.txt:4: agent 1 has no position (once one 'position' is given, every agent needs one)");
  EXPECT_EQ(InvalidArgumentMessage([] { Graph::Parse("agents 2\nlink 1 2\nsource 2\nposition 2 3\n", "g.txt"); }),
            "g.txt:4: expected 'position I X Y'");
}

}  // namespace
}  // namespace dsr::test
