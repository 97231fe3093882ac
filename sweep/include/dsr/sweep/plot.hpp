#pragma once
// The sweep's figure: settling steps (and Delta*) against the first swept parameter, one curve
// per value of the second; drawn by gnuplot from the data and script made here.
#include <optional>
#include <string>
#include <vector>

#include "dsr/sweep/fit.hpp"
#include "dsr/sweep/sweep.hpp"

namespace dsr::sweep {

/// One curve: its settled points, x against settling steps and Delta*.
struct Curve {
  std::string label;   ///< the second sweep's value and, for a graph sweep, the family ("" alone)
  size_t family = 0;   ///< colour: the graph family (grid, line, ...) of a graph sweep
  size_t variant = 0;  ///< dash and point type: the second sweep's value index
  std::vector<double> x, settling_steps, delta_star;
};

/// The x of a row: n for a graph sweep, the beta it ran with for beta (tuned too), the number
/// for other numeric parameters, the value's position (1, 2, ...) for text.
double XOf(const std::vector<Axis>& axes, const Row& row);
/// The x axis' title: "agents n" for a graph sweep, else the parameter's name.
std::string XLabel(const std::vector<Axis>& axes);
/// The rows as curves: one per value of the second sweep and, when the first sweeps graph, per
/// graph family (the spec before ':', "file" for a file), so line:9..line:400 is one curve.
/// Points that did not run or did not settle are left out.
std::vector<Curve> Curves(const std::vector<Axis>& axes, const std::vector<Row>& rows);

/// Settling steps against n of each curve as a power law; only for a graph sweep (else empty).
std::vector<std::optional<PowerLawFit>> GrowthFits(const std::vector<Axis>& axes,
                                                   const std::vector<Curve>& curves);

/// The tuned beta of a beta sweep, run for each value of the second sweep: the rows at
/// beta = dsr::BestBeta, for the figure's marks. Empty unless the first sweep is beta.
std::vector<Row> TunedBetaRows(const ScenarioOptions& base, const std::vector<Axis>& axes,
                               bool auto_steps = false);

struct PlotFiles {
  std::string data;    ///< a gnuplot block per curve ("x steps delta_star"), then the marks
  std::string script;  ///< reads `data_path`, writes `png_path` (pngcairo)
};
PlotFiles MakePlot(const std::vector<Axis>& axes, const std::vector<Curve>& curves,
                   const std::vector<std::optional<PowerLawFit>>& fits,
                   const std::vector<Row>& tuned, const std::string& title,
                   const std::string& data_path, const std::string& png_path);

}  // namespace dsr::sweep
