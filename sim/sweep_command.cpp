#include "sweep_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "dsr/core/number_format.hpp"
#include "dsr/core/trajectory.hpp"
#include "dsr/support/processes.hpp"
#include "dsr/sweep/plot.hpp"
#include "dsr/sweep/sweep.hpp"

namespace dsr {

namespace {

sweep::Column ReadColumn(const std::string& spec, size_t rows) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--sweep-column " + Printable(spec) + ": expected NAME=FILE");
  sweep::Column column{spec.substr(0, eq), {}};
  const std::string path = spec.substr(eq + 1);
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open --sweep-column file");
  for (std::string line; std::getline(file, line);) column.values.push_back(line);
  if (column.values.size() != rows)
    throw std::invalid_argument(path + ": " + std::to_string(column.values.size()) +
                                " lines for " + std::to_string(rows) + " sweep points");
  return column;
}

void PrintPoints(const ScenarioOptions& base, const std::vector<sweep::Axis>& axes, bool auto_steps) {
  const std::vector<sweep::Point> points = sweep::Points(axes);
  for (size_t i = 0; i < points.size(); ++i) {
    std::string status = "ok";
    std::optional<Scenario> scenario;
    try {
      scenario = sweep::BuildPoint(base, axes, points[i], auto_steps);
    } catch (const std::invalid_argument& e) {
      status = Printable(e.what());
    }
    std::cout << i + 1 << "\t" << status;
    for (const std::string& a :
         sweep::PointArguments(axes, points[i], scenario ? &*scenario : nullptr, auto_steps))
      std::cout << "\t" << a;
    std::cout << "\n";
  }
}

// gnuplot as the shell finds it: the first executable on PATH.
std::string GnuplotPath() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/gnuplot";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  throw std::invalid_argument("--sweep-plot: gnuplot is not installed (scripts/install-deps.sh)");
}

bool AutoSteps(cli::SweepSteps mode, const std::vector<sweep::Axis>& axes) {
  if (mode != cli::SweepSteps::kAuto) return false;
  for (const sweep::Axis& axis : axes)
    if (axis.id() == sweep::ParameterId::kSteps)
      throw std::invalid_argument("--sweep-steps auto: steps is swept (--sweep steps=...)");
  return true;
}

std::string WithoutExtension(const std::string& path) {
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash) ? path.substr(0, dot) : path;
}

// The tuned beta of a beta sweep, per value of the second sweep: printed and marked.
void PrintTuned(const std::vector<sweep::Axis>& axes, const std::vector<sweep::Row>& tuned) {
  for (const sweep::Row& row : tuned) {
    std::cout << "tuned beta (dsr::BestBeta, as --tune)";
    if (axes.size() > 1) std::cout << " at " << axes[1].name() << "=" << axes[1].values.at(row.point.at(1)).text;
    if (!row.ok()) {
      std::cout << ": " << row.status << "\n";
      continue;
    }
    std::cout << ": beta = " << sweep::FormatRoundTrip(row.beta) << ", "
              << (row.metrics.settled ? "settles at k = " + std::to_string(row.metrics.settling_steps)
                                      : std::string("not settled"))
              << "\n";
  }
}

void Plot(const ScenarioOptions& base, const std::vector<sweep::Axis>& axes,
          const std::vector<sweep::Row>& rows, const std::vector<sweep::Curve>& curves,
          const std::vector<std::optional<sweep::PowerLawFit>>& fits,
          const std::vector<sweep::Row>& tuned, const std::string& png) {
  const std::string stem = WithoutExtension(png);
  bool graph_swept = false, profile_swept = false;
  for (const sweep::Axis& axis : axes) {
    graph_swept = graph_swept || axis.id() == sweep::ParameterId::kGraph;
    profile_swept = profile_swept || axis.id() == sweep::ParameterId::kProfile;
  }
  std::string scenario = graph_swept ? "" : base.graph;
  if (!profile_swept) scenario += (scenario.empty() ? "" : ", ") + base.profile;
  const std::string title = (scenario.empty() ? "" : scenario + ": ") +
                            "settling steps and Delta* against " + sweep::XLabel(axes) + " (" +
                            std::to_string(rows.size()) + " points)";
  const sweep::PlotFiles files =
      sweep::MakePlot(axes, curves, fits, tuned, title, stem + ".dat", png);
  WriteFileAtomically(stem + ".dat", [&](std::ostream& o) { o << files.data; });
  WriteFileAtomically(stem + ".gp", [&](std::ostream& o) { o << files.script; });
  support::ProcessGroup gnuplot;
  const support::Child& child = gnuplot.Spawn("gnuplot", {GnuplotPath(), stem + ".gp"}, stem + ".gnuplot.log");
  if (!gnuplot.WaitAll(std::chrono::seconds(60)) || child.status != 0)
    throw std::runtime_error("--sweep-plot: gnuplot failed (status " + std::to_string(child.status) +
                             "), see " + stem + ".gnuplot.log");
  if (support::ReadFile(child.log).empty()) std::remove(child.log.c_str());
}

}  // namespace

int RunSweep(const ScenarioOptions& base, const cli::SweepOptions& options) {
  const std::vector<sweep::Axis> axes = sweep::ParseAxes(options.specs);
  const bool auto_steps = AutoSteps(options.steps, axes);
  if (options.points) {
    PrintPoints(base, axes, auto_steps);
    return 0;
  }
  if (options.plot) GnuplotPath();  // before the sweep, not after it
  const size_t count = sweep::Points(axes).size();
  std::vector<sweep::Column> extra;
  if (options.column) extra.push_back(ReadColumn(*options.column, count));

  const std::vector<sweep::Row> rows =
      sweep::RunPoints(base, axes, [&](size_t i, size_t n, const sweep::Point& point) {
        std::cerr << "\rdsr-sim: sweep point " << i << " of " << n << ": "
                  << sweep::PointLabel(axes, point) << "\033[K" << std::flush;
      }, auto_steps);
  if (auto_steps) {  // each point's horizon, first of the extra columns
    sweep::Column horizon{"steps", {}};
    for (const sweep::Row& row : rows) horizon.values.push_back(row.ok() ? std::to_string(row.steps) : "");
    extra.insert(extra.begin(), horizon);
  }
  std::cerr << "\rdsr-sim: sweep of " << count << " points done\033[K\n";
  std::cout << sweep::Table(axes, rows, extra);

  if (base.dim != 1) {  // a vector sweep: the swarm's table, no growth fit nor tuned row of the scalar law
    if (options.csv) {
      const std::string csv = sweep::Csv(axes, rows, extra);
      WriteFileAtomically(*options.csv, [&](std::ostream& o) { o << csv; });
    }
    return 0;
  }
  const std::vector<sweep::Curve> curves = sweep::Curves(axes, rows);
  const auto fits = sweep::GrowthFits(axes, curves);
  for (size_t i = 0; i < fits.size(); ++i)
    if (fits[i])
      std::cout << "growth: " << (curves[i].label.empty() ? "settling steps" : curves[i].label)
                << ": settling steps ~ " << FormatShort(fits[i]->prefactor) << " n^"
                << FormatShort(fits[i]->exponent) << " (least squares of log steps on log n, "
                << fits[i]->points << " points, R^2 " << FormatShort(fits[i]->r_squared) << ")\n";
  if (options.csv) {
    const std::string csv = sweep::Csv(axes, rows, extra);
    WriteFileAtomically(*options.csv, [&](std::ostream& o) { o << csv; });
  }
  const std::vector<sweep::Row> tuned = sweep::TunedBetaRows(base, axes, auto_steps);
  PrintTuned(axes, tuned);
  if (options.plot) Plot(base, axes, rows, curves, fits, tuned, *options.plot);
  return 0;
}

}  // namespace dsr
