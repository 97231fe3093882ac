// The sweep library: lists and ranges, the grid of points, rows that could not run, the CSV in
// MetricsJson's names and formatting, the growth fit, the curves and the paper grid's beta sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/tuning.hpp"
#include "dsr/sweep/fit.hpp"
#include "dsr/sweep/plot.hpp"
#include "dsr/sweep/sweep.hpp"
#include "expect_text.hpp"

namespace dsr::sweep {
namespace {

using dsr::test::Contains;

std::vector<std::string> Texts(const Axis& axis) {
  std::vector<std::string> texts;
  for (const Value& v : axis.values) texts.push_back(v.text);
  return texts;
}

TEST(SweepRange, CountAndValuesWithoutDrift) {
  const Axis axis = ParseAxis("beta=0:1:0.02");
  ASSERT_EQ(axis.values.size(), 51u);
  // Value i is the decimal i * 0.02 itself: 0.94, where 0 + 47 * 0.02 is 0.9400000000000001.
  for (size_t i = 0; i < axis.values.size(); ++i)
    EXPECT_NEAR(axis.values[i].number, static_cast<double>(i) * 0.02, 1e-15) << i;
  EXPECT_EQ(axis.values.back().text, "1");
  EXPECT_EQ(axis.values[46].text, "0.92");
  EXPECT_EQ(axis.values[47].number, 0.94);
  EXPECT_EQ(axis.values[35].number, 0.7);
  // With an exponent in the range, the values are from + i step as computed.
  EXPECT_EQ(ParseAxis("zd=0:1e-1:2e-2").values[3].number, 3 * 2e-2);
  // Every text parses back to the value the point runs with.
  for (const Value& v : axis.values) EXPECT_EQ(std::stod(v.text), v.number) << v.text;
}

TEST(SweepRange, DownwardsAndSinglePoint) {
  EXPECT_EQ(Texts(ParseAxis("zd=1:0:-0.25")), (std::vector<std::string>{"1", "0.75", "0.5", "0.25", "0"}));
  EXPECT_EQ(Texts(ParseAxis("gamma=0.1:0.1:0.05")), (std::vector<std::string>{"0.1"}));
  EXPECT_EQ(Texts(ParseAxis("steps=1000:3000:1000")),
            (std::vector<std::string>{"1000", "2000", "3000"}));
}

TEST(SweepList, NumbersTextsAndTuned) {
  const Axis beta = ParseAxis("beta=0,0.5,tuned");
  ASSERT_EQ(beta.values.size(), 3u);
  EXPECT_EQ(beta.values[1].number, 0.5);
  EXPECT_TRUE(beta.values[2].tuned);
  // A graph spec has ':' in it: graph takes lists only.
  EXPECT_EQ(Texts(ParseAxis("graph=grid:3x3,grid:5x5")),
            (std::vector<std::string>{"grid:3x3", "grid:5x5"}));
  EXPECT_EQ(Texts(ParseAxis("profile=step,ramp")), (std::vector<std::string>{"step", "ramp"}));
}

TEST(SweepSpec, MalformedIsOneLineNamingSweepAndTheForm) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"colour=1,2"}, "unknown parameter 'colour'"},
      {{"beta"}, "no '='"},
      {{"beta="}, "no values"},
      {{"beta=0:1"}, "a range is from:to:step"},
      {{"beta=0:1:0"}, "the step is 0"},
      {{"beta=0:1:-0.1"}, "the step goes away from 'to'"},
      {{"beta=0,x"}, "'x' is not a number"},
      {{"beta=0,,1"}, "an empty value"},
      {{"gamma=tuned"}, "'tuned' is not a number"},
      {{"steps=100,150.5"}, "'150.5' is not a whole number"},
      {{"beta=0:1:1e-9"}, "more than 100000 points"},
      {{"beta=0,1", "beta=0.5"}, "beta is swept twice"},
      {{"beta=0,1 zd=1,2", "gamma=0.1"}, "too many sweeps"},
      {{"  "}, "empty"},
  };
  for (const auto& [specs, what] : cases) {
    try {
      ParseAxes(specs);
      ADD_FAILURE() << specs[0] << " was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("--sweep ", 0), 0u) << message;
      EXPECT_TRUE(Contains(message, what)) << message;
      EXPECT_TRUE(Contains(message, "expected --sweep NAME=from:to:step or NAME=v1,v2,...")) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

// A vector run's sweep (--dim 2): turn-angle and ramp-time axes, each row the swarm metrics of
// the point's VectorScenario (every component at the point's beta, tuned: the scalar law's), the
// CSV in SwarmMetricsFields' names.
TEST(SweepVector, RowsAreTheSwarmMetricsOfEachPoint) {
  ScenarioOptions base;
  base.graph = "grid:2x2";
  base.steps = 300;
  base.dim = 2;
  base.profile = "turn";
  const std::vector<Axis> axes = ParseAxes({"turn-angle=45,120", "beta=0,tuned"});
  const std::vector<Row> rows = RunPoints(base, axes);
  ASSERT_EQ(rows.size(), 4u);
  for (const Row& row : rows) {
    ASSERT_TRUE(row.ok()) << row.status;
    ASSERT_TRUE(row.swarm);
    EXPECT_EQ(row.dim, 2);
    ScenarioOptions by_hand = base;
    by_hand.turn_angle = row.point[0] == 0 ? 45.0 : 120.0;
    by_hand.beta = row.beta;
    const SwarmMetrics want = SimulateSwarmMetrics(VectorScenario::Build(by_hand));
    EXPECT_EQ(row.swarm->formation_distortion_max, want.formation_distortion_max);
    EXPECT_EQ(row.swarm->heading_lag_steps, want.heading_lag_steps);
    EXPECT_EQ(row.swarm->vector.settling_steps, want.vector.settling_steps);
  }
  const VectorScenario tuned = BuildVectorPoint(base, axes, {1, 1});
  EXPECT_EQ(tuned.components[1].gains.beta, rows[3].beta) << "every component at the tuned beta";
  EXPECT_EQ(tuned.components[1].gains.beta, BestBeta(Eigenvalues(PinnedLaplacian(tuned.shared().graph)),
                                                     tuned.shared().gains.gamma).beta);
  const std::string csv = Csv(axes, rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')).rfind("turn-angle,beta,status,n,dim,gamma_bar,gamma,beta,settled,", 0), 0u) << csv;
  EXPECT_TRUE(Contains(csv.substr(0, csv.find('\n')), ",heading_lag_steps,"));
  EXPECT_FALSE(Contains(csv, "[")) << "no per-agent array in the sweep's CSV";
  EXPECT_TRUE(Contains(Table(axes, rows), "heading_lag_steps"));
  EXPECT_EQ(PointArguments(axes, {0, 0}, nullptr), (std::vector<std::string>{"--turn-angle", "45", "--beta", "0"}));
}

TEST(SweepPoints, TwoSweepsAreAGridTheFirstOuter) {
  const std::vector<Axis> axes = ParseAxes({"zd=1,2 beta=0,0.5,0.9"});
  const std::vector<Point> points = Points(axes);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0], (Point{0, 0}));
  EXPECT_EQ(points[1], (Point{0, 1}));
  EXPECT_EQ(points[3], (Point{1, 0}));
  EXPECT_EQ(PointLabel(axes, points[4]), "zd=2 beta=0.5");
  EXPECT_EQ(PointArguments(axes, points[4], nullptr),
            (std::vector<std::string>{"--zd", "2", "--beta", "0.5"}));
}

TEST(SweepRun, APointThatCannotRunIsARowWithItsReason) {
  ScenarioOptions base;
  base.graph = "grid:3x3";
  base.steps = 50;
  const std::vector<Axis> axes = ParseAxes({"gamma=0.1,0.9", "graph=grid:2x2,grid:0x3"});
  const std::vector<Row> rows = RunPoints(base, axes);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_TRUE(rows[0].ok()) << rows[0].status;
  EXPECT_FALSE(rows[1].ok());
  EXPECT_TRUE(Contains(rows[1].status, "grid:0x3: need 2..")) << rows[1].status;
  EXPECT_TRUE(Contains(rows[2].status, "is not below the stability bound gamma_bar")) << rows[2].status;
  base.allow_unstable = true;
  EXPECT_TRUE(RunPoint(base, axes, {1, 0}).ok());
}

TEST(SweepRun, TunedBetaIsBestBetaOfThePoint) {
  ScenarioOptions base;
  base.graph = "grid:3x3";
  const std::vector<Axis> axes = ParseAxes({"beta=tuned"});
  const Scenario s = BuildPoint(base, axes, {0});
  const double best = BestBeta(Eigenvalues(PinnedLaplacian(s.graph)), s.gains.gamma).beta;
  EXPECT_EQ(s.gains.beta, best);
  EXPECT_EQ(PointArguments(axes, {0}, &s), (std::vector<std::string>{"--beta", FormatExact(best)}));
  EXPECT_EQ(RunPoint(base, axes, {0}).beta, best);
}

// --sweep-steps auto: a point's horizon from its spectral radius, at least the floor, and the
// arguments of its single run carry it.
TEST(SweepRun, AutoHorizonFromTheSpectralRadius) {
  ScenarioOptions base;
  base.beta = 0.0;
  base.steps = 100;
  const std::vector<Axis> axes = ParseAxes({"graph=grid:3x3,grid:6x6"});
  for (const Point& point : Points(axes)) {
    const Scenario fixed = BuildPoint(base, axes, point);
    const double radius = DsrSpectralRadius(Eigenvalues(PinnedLaplacian(fixed.graph)), fixed.gains.gamma, 0.0);
    const long long expected =
        static_cast<long long>(std::ceil(1.5 * static_cast<double>(*PredictedSettlingSteps(radius)))) + 1000;
    const Scenario automatic = BuildPoint(base, axes, point, true);
    EXPECT_EQ(automatic.steps, expected);
    EXPECT_EQ(AutoHorizon(fixed, expected + 5), expected + 5);  // never below the floor
    EXPECT_EQ(PointArguments(axes, point, &automatic, true).back(), std::to_string(expected));
    const Row row = RunPoint(base, axes, point, true);
    EXPECT_EQ(row.steps, expected);
    EXPECT_TRUE(row.metrics.settled);
    EXPECT_FALSE(RunPoint(base, axes, point).metrics.settled);  // 100 steps are too few
  }
}

// Each row's metrics as dsr-sim computes a single run: Simulate, ComputeMetrics, MetricsJson.
TEST(SweepCsv, MetricsColumnsAreMetricsJsonOfTheSingleRun) {
  ScenarioOptions base;
  base.graph = "grid:3x3";
  base.steps = 400;
  const std::vector<Axis> axes = ParseAxes({"beta=0,0.9", "profile=step,ramp"});
  const std::vector<Row> rows = RunPoints(base, axes);
  const std::string csv = Csv(axes, rows, {{"bit_identical", {"yes", "no", "yes", "-"}}});
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "beta,profile,status,bit_identical,n,gamma_bar,gamma,beta,settled,settling_steps,"
            "settling_time,delta,delta_star,delta_zd,formation_distortion_final,"
            "formation_distortion_peak");
  for (const Point& point : Points(axes)) {
    ASSERT_TRUE(std::getline(lines, line));
    const Scenario s = BuildPoint(base, axes, point);
    const TransitionMetrics m = ComputeMetrics(Simulate(s), s.zd());
    std::string expected = PointArguments(axes, point, &s)[1] + "," +
                           PointArguments(axes, point, &s)[3] + ",ok,";
    expected += (point == Point{0, 0} || point == Point{1, 0}) ? "yes" : (point == Point{0, 1} ? "no" : "-");
    for (const JsonExtra& f : MetricsFields(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, m))
      expected += "," + f.value;
    EXPECT_EQ(line, expected);
  }
}

TEST(SweepCsv, AReasonWithCommasIsQuotedAndMetricsLeftEmpty) {
  Row row;
  row.point = {0};
  row.status = "a \"bad\" graph, line 3";
  const std::string csv = Csv(ParseAxes({"graph=x.txt"}), {row});
  const std::string second = csv.substr(csv.find('\n') + 1);
  EXPECT_EQ(second, "x.txt,\"a \"\"bad\"\" graph, line 3\",,,,,,,,,,,,\n");
}

TEST(SimulateMetrics, SameBitsAsComputeMetricsOfTheTrajectory) {
  for (const char* graph : {"grid:3x3", "grid:4x6"})
    for (double beta : {0.0, 0.9})
      for (const char* profile : {"step", "ramp"}) {
        ScenarioOptions o;
        o.graph = graph;
        o.beta = beta;
        o.profile = profile;
        o.steps = 700;
        const Scenario s = Scenario::Build(o);
        const TransitionMetrics a = SimulateMetrics(s);
        const TransitionMetrics b = ComputeMetrics(Simulate(s), s.zd());
        EXPECT_EQ(MetricsJson(9, 1, 1, 1, a), MetricsJson(9, 1, 1, 1, b)) << graph << beta << profile;
      }
}

TEST(FormatRoundTrip, ShortestTextOfTheSameDouble) {
  EXPECT_EQ(FormatRoundTrip(0.92), "0.92");
  EXPECT_EQ(FormatRoundTrip(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatRoundTrip(2000), "2000");
  EXPECT_EQ(FormatRoundTrip(1.5e20), "1.5e+20");
  EXPECT_EQ(FormatRoundTrip(-0.5), "-0.5");
  EXPECT_EQ(FormatRoundTrip(7.5131e-4), "0.00075131");
}

TEST(PowerLawFit, RecoversTheExponentOfSyntheticData) {
  std::vector<double> n, steps;
  for (double x : {9.0, 25.0, 64.0, 144.0, 400.0}) {
    n.push_back(x);
    steps.push_back(3.5 * std::pow(x, 1.5));
  }
  const auto exact = FitPowerLaw(n, steps);
  ASSERT_TRUE(exact);
  EXPECT_NEAR(exact->exponent, 1.5, 1e-12);
  EXPECT_NEAR(exact->prefactor, 3.5, 1e-10);
  EXPECT_NEAR(exact->r_squared, 1.0, 1e-12);
  EXPECT_EQ(exact->points, 5);
  // A fixed +-5% wobble moves the slope by little; a point that did not settle (0) is left out.
  const double wobble[] = {1.05, 0.95, 1.05, 0.95, 1.05};
  for (size_t i = 0; i < steps.size(); ++i) steps[i] *= wobble[i];
  n.push_back(900.0);
  steps.push_back(0.0);
  const auto noisy = FitPowerLaw(n, steps);
  ASSERT_TRUE(noisy);
  EXPECT_NEAR(noisy->exponent, 1.5, 0.05);
  EXPECT_EQ(noisy->points, 5);
  EXPECT_LT(noisy->r_squared, 1.0);
  EXPECT_FALSE(FitPowerLaw({10.0, 10.0}, {1.0, 2.0}));
  EXPECT_FALSE(FitPowerLaw({10.0}, {1.0}));
}

TEST(SweepCurves, AGraphSweepIsOneCurvePerFamilyAndSecondValue) {
  ScenarioOptions base;
  base.steps = 3000;
  const std::vector<Axis> axes = ParseAxes({"graph=grid:2x2,grid:3x3,grid:4x4", "beta=0,0.9"});
  const std::vector<Row> rows = RunPoints(base, axes);
  const std::vector<Curve> curves = Curves(axes, rows);
  ASSERT_EQ(curves.size(), 2u);
  EXPECT_EQ(curves[0].label, "grid, beta 0");
  EXPECT_EQ(curves[1].x, (std::vector<double>{4, 9, 16}));
  const auto fits = GrowthFits(axes, curves);
  ASSERT_EQ(fits.size(), 2u);
  ASSERT_TRUE(fits[0] && fits[1]);
  // The standard law's settling grows faster with n than DSR's.
  EXPECT_GT(fits[0]->exponent, fits[1]->exponent);
  const PlotFiles plot = MakePlot(axes, curves, fits, {}, "t", "d.dat", "p.png");
  EXPECT_TRUE(Contains(plot.script, "set logscale xy"));
  EXPECT_TRUE(Contains(plot.script, "\"d.dat\" index 1 using 1:2"));
  EXPECT_TRUE(Contains(plot.script, "set output \"p.png\""));
  EXPECT_EQ(std::count(plot.data.begin(), plot.data.end(), '#'), 2);
}

// The paper's grid with a step, the default gamma: the standard law (beta = 0) settles at 1366
// steps, the 0.02 grid of beta is fastest at 0.92 (about 101 steps), and dsr::BestBeta, which
// minimises the spectral radius rather than the simulated settling, lies beside that minimum.
TEST(SweepPaperGrid, SettlingAgainstBeta) {
  ScenarioOptions base;  // grid:5x5, step, 2000 steps
  const std::vector<Axis> axes = ParseAxes({"beta=0:0.98:0.02"});
  const std::vector<Row> rows = RunPoints(base, axes);
  ASSERT_EQ(rows.size(), 50u);
  ASSERT_TRUE(rows[0].ok() && rows[0].metrics.settled);
  EXPECT_EQ(rows[0].metrics.settling_steps, 1366);
  const auto fastest = std::min_element(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.metrics.settling_steps < b.metrics.settling_steps;
  });
  EXPECT_EQ(axes[0].values[fastest->point[0]].text, "0.92");
  EXPECT_NEAR(static_cast<double>(fastest->metrics.settling_steps), 101.0, 2.0);
  const std::vector<Row> tuned = TunedBetaRows(base, axes);
  ASSERT_EQ(tuned.size(), 1u);
  EXPECT_NEAR(tuned[0].beta, 0.92, 0.03);
}

}  // namespace
}  // namespace dsr::sweep
