#include "dsr/sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/tuning.hpp"

namespace dsr::sweep {

namespace {

long long AsInteger(const Value& v) { return std::llround(v.number); }

}  // namespace

const std::vector<Parameter>& Parameters() {
  // One line per sweepable option: its name, its kind, whether beta=tuned applies, how it sets
  // the scenario.
  static const std::vector<Parameter> parameters = {
      {ParameterId::kBeta, "beta", Kind::kNumber, true, [](ScenarioOptions& o, const Value& v) { o.beta = v.number; }},
      {ParameterId::kGamma, "gamma", Kind::kNumber, false, [](ScenarioOptions& o, const Value& v) { o.gamma = v.number; }},
      {ParameterId::kGraph, "graph", Kind::kText, false, [](ScenarioOptions& o, const Value& v) { o.graph = v.text; }},
      {ParameterId::kZd, "zd", Kind::kNumber, false, [](ScenarioOptions& o, const Value& v) { o.zd = v.number; }},
      {ParameterId::kRampTime, "ramp-time", Kind::kNumber, false,
       [](ScenarioOptions& o, const Value& v) { o.ramp_time = v.number; }},
      {ParameterId::kSteps, "steps", Kind::kInteger, false,
       [](ScenarioOptions& o, const Value& v) { o.steps = AsInteger(v); }},
      {ParameterId::kProfile, "profile", Kind::kText, false, [](ScenarioOptions& o, const Value& v) { o.profile = v.text; }},
      {ParameterId::kDelaySteps, "delay-steps", Kind::kInteger, false,
       [](ScenarioOptions& o, const Value& v) { o.delay_steps = static_cast<int>(AsInteger(v)); }},
      {ParameterId::kLoss, "loss", Kind::kNumber, false, [](ScenarioOptions& o, const Value& v) { o.loss = v.number; }},
      {ParameterId::kSeed, "seed", Kind::kInteger, false,
       [](ScenarioOptions& o, const Value& v) { o.seed = static_cast<unsigned long long>(AsInteger(v)); }},
      {ParameterId::kTurnAngle, "turn-angle", Kind::kNumber, false,
       [](ScenarioOptions& o, const Value& v) { o.turn_angle = v.number; }},
  };
  return parameters;
}

std::string FormatRoundTrip(double value) {
  char text[32];
  int digits = 1;
  for (; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  // 2000, not 2e+03: as many digits as the integer part has, where %g would switch to exponents.
  const int exponent = value == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(std::abs(value))));
  if (std::strchr(text, 'e') != nullptr && exponent >= 0 && exponent < 17)
    std::snprintf(text, sizeof text, "%.*g", std::max(digits, exponent + 1), value);
  return text;
}

namespace {

std::string ExpectedForm() {
  std::string names;
  for (const Parameter& p : Parameters()) names += (names.empty() ? "" : ", ") + std::string(p.name);
  return "expected --sweep NAME=from:to:step or NAME=v1,v2,... with NAME one of " + names +
         ", at most " + std::to_string(kMaxAxes) + " sweeps";
}

[[noreturn]] void Malformed(const std::string& spec, const std::string& what) {
  throw std::invalid_argument("--sweep " + Printable(spec) + ": " + what + " (" + ExpectedForm() + ")");
}

const Parameter* FindParameter(const std::string& name) {
  for (const Parameter& p : Parameters())
    if (name == p.name) return &p;
  return nullptr;
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  size_t begin = 0;
  for (;;) {
    const size_t end = text.find(separator, begin);
    parts.push_back(text.substr(begin, end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

double Number(const std::string& spec, const std::string& token) {
  try {
    return ParseDouble(token, "value");
  } catch (const std::invalid_argument&) {
    Malformed(spec, "'" + token + "' is not a number");
  }
}

// The most points one range may make: a sweep is a grid of simulations, not a plot sample.
constexpr long long kMaxRangePoints = 100000;

// Digits after the decimal point of a plain decimal ("0.02": 2), or -1 with an exponent.
int Decimals(const std::string& token) {
  if (token.find_first_of("eE") != std::string::npos) return -1;
  const size_t point = token.find('.');
  return point == std::string::npos ? 0 : static_cast<int>(token.size() - point - 1);
}

std::vector<Value> Range(const std::string& spec, const std::vector<std::string>& parts) {
  const double from = Number(spec, parts[0]);
  const double to = Number(spec, parts[1]);
  const double step = Number(spec, parts[2]);
  if (step == 0.0) Malformed(spec, "the step is 0");
  if ((to - from) * step < 0.0) Malformed(spec, "the step goes away from 'to'");
  const double intervals = std::round((to - from) / step);
  if (!(intervals < static_cast<double>(kMaxRangePoints)))
    Malformed(spec, "more than " + std::to_string(kMaxRangePoints) + " points");
  // from + i step, not a running sum: no drift, and exactly the count asked for. With plain
  // decimals it is the decimal itself (0.94, not 0.9400000000000001 = 0 + 47 * 0.02).
  int decimals = 0;
  for (const std::string& part : parts) decimals = Decimals(part) < 0 || decimals < 0 ? -1 : std::max(decimals, Decimals(part));
  std::vector<Value> values;
  for (long long i = 0; i <= static_cast<long long>(intervals); ++i) {
    double v = from + static_cast<double>(i) * step;
    if (decimals >= 0 && decimals <= 15) {
      char text[64];
      std::snprintf(text, sizeof text, "%.*f", decimals, v);
      v = std::strtod(text, nullptr);
    }
    values.push_back({FormatRoundTrip(v), v, false});
  }
  return values;
}

std::vector<Value> List(const std::string& spec, const Parameter& p, const std::string& list) {
  std::vector<Value> values;
  for (const std::string& item : Split(list, ',')) {
    if (item.empty()) Malformed(spec, "an empty value in the list");
    if (item == "tuned" && p.accepts_tuned)
      values.push_back({item, 0.0, true});
    else if (p.kind == Kind::kText)
      values.push_back({item, 0.0, false});
    else
      values.push_back({item, Number(spec, item), false});
  }
  return values;
}

}  // namespace

Axis ParseAxis(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos) Malformed(spec, "no '='");
  const std::string name = spec.substr(0, eq);
  const std::string list = spec.substr(eq + 1);
  const Parameter* p = FindParameter(name);
  if (p == nullptr) Malformed(spec, "unknown parameter '" + name + "'");
  if (list.empty()) Malformed(spec, "no values");
  Axis axis{p, {}};
  const std::vector<std::string> parts = Split(list, ':');
  if (p->kind != Kind::kText && list.find(',') == std::string::npos && parts.size() > 1) {
    if (parts.size() != 3) Malformed(spec, "a range is from:to:step");
    axis.values = Range(spec, parts);
  } else {
    axis.values = List(spec, *p, list);
  }
  if (p->kind == Kind::kInteger)
    for (const Value& v : axis.values)
      if (!v.tuned && (v.number != std::round(v.number) || std::abs(v.number) > 9e15))
        Malformed(spec, "'" + v.text + "' is not a whole number");
  return axis;
}

std::vector<Axis> ParseAxes(const std::vector<std::string>& specs) {
  std::vector<Axis> axes;
  for (const std::string& text : specs) {
    std::istringstream words(text);
    std::string spec;
    bool any = false;
    while (words >> spec) {
      any = true;
      Axis axis = ParseAxis(spec);
      for (const Axis& earlier : axes)
        if (earlier.parameter == axis.parameter) Malformed(spec, axis.name() + " is swept twice");
      axes.push_back(std::move(axis));
      if (axes.size() > static_cast<size_t>(kMaxAxes)) Malformed(spec, "too many sweeps");
    }
    if (!any) Malformed(text, "empty");
  }
  return axes;
}

std::vector<Point> Points(const std::vector<Axis>& axes) {
  std::vector<Point> points{Point{}};
  for (const Axis& axis : axes) {
    std::vector<Point> longer;
    for (const Point& outer : points)
      for (size_t i = 0; i < axis.values.size(); ++i) {
        Point p = outer;
        p.push_back(i);
        longer.push_back(std::move(p));
      }
    points = std::move(longer);
  }
  return axes.empty() ? std::vector<Point>{} : points;
}

// The recursion of the point's fixed delay (D = 0: per mode of K, cheap).
DelayedRecursion RecursionOf(const Scenario& s) {
  const Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  return DelayedRecursion(k, s.delivery.delay_steps, Eigenvalues(k));
}

// What dsr-sim --tune prints as the best beta for the point's gamma (and fixed delay).
double TunedBeta(const Scenario& s) {
  if (s.delivery.delay_steps == 0) return BestBeta(Eigenvalues(PinnedLaplacian(s.graph)), s.gains.gamma).beta;
  return BestDelayedBeta(RecursionOf(s), s.gains.gamma).beta;
}

long long AutoHorizon(const Scenario& s, long long floor) {
  const double radius = RecursionOf(s).SpectralRadius(s.gains.gamma, s.gains.beta);
  const std::optional<long long> asymptotic = PredictedSettlingSteps(radius);
  if (!asymptotic) return floor;
  const double horizon = std::ceil(1.5 * static_cast<double>(*asymptotic)) + 1000.0;
  return std::max(floor, static_cast<long long>(std::min(horizon, 1e8)));
}

namespace {

// `base` with each axis' value; `tuned`: beta=tuned is among them (the options then at beta 0).
ScenarioOptions PointOptions(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
                             bool& tuned) {
  ScenarioOptions options = base;
  tuned = false;
  for (size_t a = 0; a < axes.size(); ++a) {
    const Value& v = axes[a].values.at(point.at(a));
    axes[a].parameter->apply(options, v);
    tuned = tuned || v.tuned;
  }
  // Built at beta 0, stable at every delay, when beta=tuned replaces it: the best beta of the
  // point's recursion (its fixed delay's; losses and delay distributions are not modelled there).
  if (tuned) options.beta = 0.0;
  return options;
}

}  // namespace

VectorScenario BuildVectorPoint(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
                                bool auto_steps) {
  bool tuned = false;
  ScenarioOptions options = PointOptions(base, axes, point, tuned);
  VectorScenario v = VectorScenario::Build(options);
  // The same law per component: the scalar law's tuned beta and horizon, set on every component.
  Scenario x = v.shared();
  if (tuned) x.gains.beta = options.beta = TunedBeta(x);
  if (auto_steps) options.steps = AutoHorizon(x, options.steps);
  if (tuned || auto_steps) v = VectorScenario::Build(options);
  return v;
}

Scenario BuildPoint(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
                    bool auto_steps) {
  if (base.dim != 1) return BuildVectorPoint(base, axes, point, auto_steps).shared();
  bool tuned = false;
  const ScenarioOptions options = PointOptions(base, axes, point, tuned);
  Scenario s = Scenario::Build(options);
  if (tuned) s.gains.beta = TunedBeta(s);
  if (auto_steps) s.steps = AutoHorizon(s, options.steps);
  return s;
}

std::vector<std::string> PointArguments(const std::vector<Axis>& axes, const Point& point,
                                        const Scenario* scenario, bool auto_steps) {
  std::vector<std::string> arguments;
  for (size_t a = 0; a < axes.size(); ++a) {
    const Value& v = axes[a].values.at(point.at(a));
    arguments.push_back("--" + axes[a].name());
    arguments.push_back(v.tuned && scenario != nullptr ? FormatExact(scenario->gains.beta) : v.text);
  }
  if (auto_steps && scenario != nullptr) {
    arguments.push_back("--steps");
    arguments.push_back(std::to_string(scenario->steps));
  }
  return arguments;
}

std::string PointLabel(const std::vector<Axis>& axes, const Point& point) {
  std::string label;
  for (size_t a = 0; a < axes.size(); ++a)
    label += (a == 0 ? "" : " ") + axes[a].name() + "=" + axes[a].values.at(point.at(a)).text;
  return label;
}

Row RunPoint(const ScenarioOptions& base, const std::vector<Axis>& axes, const Point& point,
             bool auto_steps) {
  Row row;
  row.point = point;
  row.dim = base.dim;
  try {
    std::optional<VectorScenario> vector;
    if (base.dim != 1) vector = BuildVectorPoint(base, axes, point, auto_steps);
    const Scenario s = vector ? vector->shared() : BuildPoint(base, axes, point, auto_steps);
    row.n = s.graph.size();
    row.steps = s.steps;
    row.gamma_bar = s.gamma_bar;
    row.gamma = s.gains.gamma;
    row.beta = s.gains.beta;
    if (vector)
      row.swarm = SimulateSwarmMetrics(*vector);
    else
      row.metrics = SimulateMetrics(s);
  } catch (const std::invalid_argument& e) {
    row.status = Printable(e.what());
  }
  return row;
}

std::vector<Row> RunPoints(const ScenarioOptions& base, const std::vector<Axis>& axes,
                           const std::function<void(size_t, size_t, const Point&)>& progress,
                           bool auto_steps) {
  const std::vector<Point> points = Points(axes);
  std::vector<Row> rows;
  rows.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (progress) progress(i + 1, points.size(), points[i]);
    rows.push_back(RunPoint(base, axes, points[i], auto_steps));
  }
  return rows;
}

namespace {

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// The swept values, the status and the extra columns of row `r`.
std::vector<std::string> LeadingFields(const std::vector<Axis>& axes, const std::vector<Row>& rows,
                                       size_t r, const std::vector<Column>& extra) {
  std::vector<std::string> fields;
  for (size_t a = 0; a < axes.size(); ++a) fields.push_back(axes[a].values.at(rows[r].point.at(a)).text);
  fields.push_back(rows[r].status);
  for (const Column& c : extra) fields.push_back(r < c.values.size() ? c.values[r] : "");
  return fields;
}

std::vector<JsonExtra> Fields(const Row& row) {
  if (row.dim != 1) {
    SwarmMetrics none;  // a header's, or a point that did not run: the fields of D components
    none.dim = row.dim;
    none.component.resize(static_cast<size_t>(row.dim));
    return SwarmMetricsFields(row.n, row.gamma_bar, row.gamma, row.beta, row.swarm ? *row.swarm : none);
  }
  return MetricsFields(row.n, row.gamma_bar, row.gamma, row.beta, row.metrics);
}

// The rows' D (a sweep's points share it): its header is that D's.
Row HeaderRow(const std::vector<Row>& rows) {
  Row header;
  header.dim = rows.empty() ? 1 : rows.front().dim;
  return header;
}

}  // namespace

std::string Csv(const std::vector<Axis>& axes, const std::vector<Row>& rows,
                const std::vector<Column>& extra) {
  std::ostringstream csv;
  std::vector<std::string> header;
  for (const Axis& axis : axes) header.push_back(axis.name());
  header.push_back("status");
  for (const Column& c : extra) header.push_back(c.name);
  for (const JsonExtra& f : Fields(HeaderRow(rows))) header.push_back(f.key);
  const size_t metric_columns = header.size() - axes.size() - 1 - extra.size();
  auto write = [&](const std::vector<std::string>& fields) {
    for (size_t i = 0; i < fields.size(); ++i) csv << (i == 0 ? "" : ",") << CsvField(fields[i]);
    csv << "\n";
  };
  write(header);
  for (size_t r = 0; r < rows.size(); ++r) {
    std::vector<std::string> fields = LeadingFields(axes, rows, r, extra);
    if (rows[r].ok())
      for (const JsonExtra& f : Fields(rows[r])) fields.push_back(f.value);
    else
      fields.insert(fields.end(), metric_columns, "");
    write(fields);
  }
  return csv.str();
}

std::string Table(const std::vector<Axis>& axes, const std::vector<Row>& rows,
                  const std::vector<Column>& extra) {
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> header;
  for (const Axis& axis : axes) header.push_back(axis.name());
  header.push_back("status");
  for (const Column& c : extra) header.push_back(c.name);
  const bool vector = HeaderRow(rows).dim != 1;
  if (vector)
    for (const char* name : {"n", "beta", "settling_steps", "heading_lag_steps", "formation_distortion_max"})
      header.push_back(name);
  else
    for (const char* name : {"n", "beta", "settling_steps", "delta_star"}) header.push_back(name);
  cells.push_back(header);
  for (size_t r = 0; r < rows.size(); ++r) {
    const Row& row = rows[r];
    std::vector<std::string> line = LeadingFields(axes, rows, r, extra);
    if (row.ok() && row.swarm) {
      const SwarmMetrics& m = *row.swarm;
      line.push_back(std::to_string(row.n));
      line.push_back(FormatShort(row.beta));
      line.push_back(m.vector.settled ? std::to_string(m.vector.settling_steps) : "not settled");
      line.push_back(m.aligned ? std::to_string(m.heading_lag_steps) : "not aligned");
      line.push_back(FormatShort(m.formation_distortion_max));
    } else if (row.ok()) {
      line.push_back(std::to_string(row.n));
      line.push_back(FormatShort(row.beta));
      line.push_back(row.metrics.settled ? std::to_string(row.metrics.settling_steps) : "not settled");
      line.push_back(row.metrics.settled ? FormatShort(row.metrics.delta_star) : "-");
    } else {  // the reason, of any length, last
      line[axes.size()] = "not run";
      line.push_back(row.status);
    }
    cells.push_back(line);
  }
  std::vector<size_t> width(header.size(), 0);
  for (const auto& line : cells) {
    const size_t padded = line.size() == header.size() ? line.size() : line.size() - 1;  // not a reason
    for (size_t c = 0; c < padded; ++c) width[c] = std::max(width[c], line[c].size());
  }
  std::ostringstream table;
  for (const auto& line : cells) {
    for (size_t c = 0; c < line.size(); ++c) {
      table << line[c];
      if (c + 1 < line.size()) table << std::string(width[c] + 2 - std::min(width[c], line[c].size()), ' ');
    }
    table << "\n";
  }
  return table.str();
}

}  // namespace dsr::sweep
