#pragma once
// Parameter sweeps: `--sweep NAME=LIST`, at most two (a grid, the first outer), each point a
// scenario simulated and measured. Pure: no I/O beyond the text it returns.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/swarm_metrics.hpp"
#include "dsr/core/vector_scenario.hpp"

namespace dsr::sweep {

/// One value of a swept parameter: as written (the CSV column, the option's value) and as a
/// number for numeric parameters. `tuned` is beta=tuned: the best beta of the point's recursion,
/// with its fixed delay (what dsr-sim --tune prints).
struct Value {
  std::string text;
  double number = 0.0;
  bool tuned = false;
};

enum class Kind { kNumber, kInteger, kText };

/// Which parameter an axis sweeps, compared as a value rather than by its option's name.
enum class ParameterId {
  kBeta, kGamma, kGraph, kZd, kRampTime, kSteps, kProfile, kDelaySteps, kLoss, kSeed, kTurnAngle
};

/// A parameter a sweep may vary: which, the option's name, its kind and how a value sets it.
struct Parameter {
  ParameterId id;
  const char* name;
  Kind kind;
  bool accepts_tuned;
  void (*apply)(ScenarioOptions& options, const Value& value);
};
/// Every sweepable parameter, one line each (sweep.cpp).
const std::vector<Parameter>& Parameters();

/// One --sweep: a parameter and its values in order.
struct Axis {
  const Parameter* parameter = nullptr;
  std::vector<Value> values;
  std::string name() const { return parameter->name; }
  ParameterId id() const { return parameter->id; }
};

/// At most this many sweeps (a grid of two).
inline constexpr int kMaxAxes = 2;
/// Parses NAME=LIST: LIST is from:to:step (numeric; round((to - from) / step) + 1 values
/// from + i step) or v1,v2,... (graph and profile take only this form, as specs contain ':').
/// Throws std::invalid_argument, one line naming --sweep and the expected form.
Axis ParseAxis(const std::string& spec);
/// Each text holds one NAME=LIST or several separated by blanks (so an INI file's one `sweep`
/// key can hold two); at most kMaxAxes, no parameter twice.
std::vector<Axis> ParseAxes(const std::vector<std::string>& specs);

/// A point of the grid: one value index per axis.
using Point = std::vector<size_t>;
/// Every point, the first axis outermost.
std::vector<Point> Points(const std::vector<Axis>& axes);

/// --sweep-steps auto: the horizon of a point from its spectral radius rho, at least `floor`:
/// 1.5 times the asymptotic 2% steps ceil(ln 0.02 / ln rho) plus 1000, so a size sweep need not
/// run every point as long as its slowest needs (at most 10^8; `floor` if rho >= 1).
long long AutoHorizon(const Scenario& scenario, long long floor);

/// The scenario of a point: `base` with each axis' value, beta=tuned resolved, the horizon
/// AutoHorizon's with `auto_steps`. Throws std::invalid_argument naming the option when the
/// point cannot run (an invalid graph, gamma above gamma_bar without --allow-unstable, ...).
Scenario BuildPoint(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
                    bool auto_steps = false);
/// A vector run's point (`base.dim` 2 or 3): as BuildPoint, every component with the tuned beta
/// and the horizon. BuildPoint of such a base is this point's component x.
VectorScenario BuildVectorPoint(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
                                bool auto_steps = false);
/// The command-line options that make a single run of the point: `--NAME VALUE` per axis, a tuned
/// beta as the exact number of `scenario` (so the run is bit-identical), and `--steps N` of
/// `scenario` with `auto_steps`.
std::vector<std::string> PointArguments(const std::vector<Axis>& axes, const Point& point,
                                        const Scenario* scenario, bool auto_steps = false);
/// `name=value` of each axis joined by blanks, for progress lines and labels.
std::string PointLabel(const std::vector<Axis>& axes, const Point& point);

/// One row of the sweep's table.
struct Row {
  Point point;
  std::string status = "ok";  ///< or why the point could not run
  int n = 0;
  long long steps = 0;  ///< the horizon it ran
  double gamma_bar = 0.0, gamma = 0.0, beta = 0.0;
  TransitionMetrics metrics;
  int dim = 1;  ///< a vector run's D: its metrics are `swarm`'s, `metrics` unset
  std::optional<SwarmMetrics> swarm;
  bool ok() const { return status == "ok"; }
};
/// Builds, simulates and measures one point; a point that cannot run is a row with its reason.
Row RunPoint(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
             bool auto_steps = false);
/// Every point in order; `progress(i, count, point)` is called before point i (1-based).
std::vector<Row> RunPoints(const ScenarioOptions& base, const std::vector<Axis>& axes,
                           const std::function<void(size_t, size_t, const Point&)>& progress = {},
                           bool auto_steps = false);

/// A column of the caller's after `status` (run.sh's bit_identical), one value per row.
struct Column {
  std::string name;
  std::vector<std::string> values;
};
/// The CSV: the swept columns by name, status, the extra columns, then MetricsJson's keys with
/// its number formatting (a vector sweep: SwarmMetricsFields'; empty for a point that did not
/// run). Fields quoted where needed.
std::string Csv(const std::vector<Axis>& axes, const std::vector<Row>& rows,
                const std::vector<Column>& extra = {});
/// A short aligned text table of the same rows: the swept values, status, n, beta, settling
/// steps and Delta* (a vector sweep: settling steps, heading lag and the largest distortion).
std::string Table(const std::vector<Axis>& axes, const std::vector<Row>& rows,
                  const std::vector<Column>& extra = {});

/// The shortest text that parses back to the same double ("0.92", not "0.92000000000000004").
std::string FormatRoundTrip(double value);

}  // namespace dsr::sweep
