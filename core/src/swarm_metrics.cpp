#include "dsr/core/swarm_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

namespace {

// An angle difference in [-pi, pi] (remainder is exact, so every user gets the same bits).
double Wrapped(double radians) { return std::remainder(radians, 2.0 * M_PI); }

double Heading(const double* v) { return std::atan2(v[1], v[0]); }

double Norm(const double* v, int dim) {
  double sum = 0.0;
  for (int c = 0; c < dim; ++c) sum += v[c] * v[c];
  return std::sqrt(sum);
}

}  // namespace

SwarmMetricsAccumulator::SwarmMetricsAccumulator(const Graph& graph, int dim, double dt, std::vector<double> zd,
                                                 long long profile_end_step, double band,
                                                 double heading_tolerance_degrees)
    : n_(graph.size()),
      dim_(dim),
      dt_(dt),
      zd_(std::move(zd)),
      tolerance_(band * Norm(zd_.data(), dim)),
      profile_end_(profile_end_step),
      heading_tolerance_(heading_tolerance_degrees * M_PI / 180.0),
      component_first_inside_(static_cast<size_t>(dim), 0),
      shift_(static_cast<size_t>(n_ * dim), 0.0),
      heading_(static_cast<size_t>(n_ + 1), 0.0),
      next_heading_(heading_),
      turned_path_(static_cast<size_t>(n_ + 1), 0.0),
      turned_squared_(static_cast<size_t>(n_ + 1), 0.0) {
  if (dim < 2 || dim > 3 || zd_.size() != static_cast<size_t>(dim))
    throw std::logic_error("SwarmMetricsAccumulator: dim 2 or 3 and one Zd per component expected");
  std::set<std::pair<int, int>> pairs;
  for (const AgentRow& r : graph.rows())
    for (const InLink& link : r.in) pairs.emplace(std::min(r.id, link.from) - 1, std::max(r.id, link.from) - 1);
  pairs_.assign(pairs.begin(), pairs.end());
  for (int id = 1; id <= n_; ++id)
    for (int c = 0; c < dim; ++c)
      initial_position_.push_back(c == 0 ? graph.PositionX(id) : c == 1 ? graph.PositionY(id) : 0.0);
}

double SwarmMetricsAccumulator::Position(int agent, int component) const {
  const auto j = static_cast<size_t>((agent - 1) * dim_ + component);
  return initial_position_.at(j) + shift_.at(j);
}

std::string SwarmMetricsAccumulator::SwarmCsvHeader() const {
  static const char* const kNames[] = {"x", "y", "z"};
  std::string header = "step,t,distortion,heading_s";
  for (int i = 1; i <= n_; ++i) header += ",heading_" + std::to_string(i);
  for (int i = 1; i <= n_; ++i)
    for (int c = 0; c < dim_; ++c) header += std::string(",") + kNames[c] + std::to_string(i);
  return header;
}

std::string SwarmMetricsAccumulator::SwarmCsvRow(long long k) const {
  std::string row = std::to_string(k) + "," + FormatExact(static_cast<double>(k) * dt_) + "," + FormatExact(row_distortion_);
  for (double heading : heading_) row += "," + FormatExact(heading * 180.0 / M_PI);
  for (int i = 1; i <= n_; ++i)
    for (int c = 0; c < dim_; ++c) row += "," + FormatExact(Position(i, c));
  return row;
}

bool SwarmMetricsAccumulator::Aligned() const {
  for (int i = 1; i <= n_; ++i)
    if (!(std::abs(Wrapped(heading_[static_cast<size_t>(i)] - heading_[0])) <= heading_tolerance_)) return false;
  return true;
}

void SwarmMetricsAccumulator::Add(const double* zs, const double* z) {
  const long long k = rows_++;
  const auto d = static_cast<size_t>(dim_);
  next_heading_[0] = Heading(zs);
  for (int i = 0; i < n_; ++i) next_heading_[static_cast<size_t>(i + 1)] = Heading(z + static_cast<size_t>(i) * d);
  if (k > 0) {
    // The positions move by dt Z[k-1]: only once Z[k] exists is k-1 a step before the horizon.
    for (size_t j = 0; j < shift_.size(); ++j) shift_[j] += dt_ * previous_z_[j];
    // The step's path dt |Z[k-1]| and its heading change, weighted by that change.
    auto turn = [&](size_t who, const double* previous_velocity) {
      const double turned = std::abs(Wrapped(next_heading_[who] - heading_[who]));
      turned_path_[who] += turned * (dt_ * Norm(previous_velocity, dim_));
      turned_squared_[who] += turned * turned;
    };
    turn(0, previous_zs_.data());
    for (int i = 0; i < n_; ++i) turn(static_cast<size_t>(i + 1), previous_z_.data() + static_cast<size_t>(i) * d);
  }
  heading_.swap(next_heading_);

  // Settling: the step after the last row outside the band.
  for (size_t c = 0; c < d; ++c) {
    bool inside = true;
    for (int i = 0; i < n_ && inside; ++i)
      inside = std::abs(z[static_cast<size_t>(i) * d + c] - zd_[c]) <= tolerance_;
    if (!inside) component_first_inside_[c] = k + 1;
  }
  bool inside = true;
  for (int i = 0; i < n_ && inside; ++i) {
    double sum = 0.0;
    for (size_t c = 0; c < d; ++c) {
      const double e = z[static_cast<size_t>(i) * d + c] - zd_[c];
      sum += e * e;
    }
    inside = std::sqrt(sum) <= tolerance_;
  }
  if (!inside) vector_first_inside_ = k + 1;

  // Alignment counts only from the profile's end.
  if (k < profile_end_ || !Aligned()) first_aligned_ = k + 1;

  row_distortion_ = 0.0;
  for (const auto& [i, j] : pairs_) {
    double sum = 0.0;
    for (size_t c = 0; c < d; ++c) {
      const double e = shift_[static_cast<size_t>(j) * d + c] - shift_[static_cast<size_t>(i) * d + c];
      sum += e * e;
    }
    const double deviation = std::sqrt(sum);
    // NaN of a diverged run wins, as in the scalar formation.
    if (!(deviation <= row_distortion_)) row_distortion_ = deviation;
    distortion_sum_ += deviation;
  }
  if (!(row_distortion_ <= distortion_max_)) distortion_max_ = row_distortion_;

  previous_z_.assign(z, z + static_cast<size_t>(n_) * d);
  previous_zs_.assign(zs, zs + d);
}

SwarmMetrics SwarmMetricsAccumulator::Result() const {
  SwarmMetrics m;
  const long long steps = rows_ - 1;
  m.dim = dim_;
  auto settling = [&](long long first_inside) {
    SwarmSettling s;
    s.settled = first_inside <= steps;
    s.settling_steps = s.settled ? first_inside : 0;
    return s;
  };
  for (long long first : component_first_inside_) m.component.push_back(settling(first));
  m.vector = settling(vector_first_inside_);
  m.settling_time = static_cast<double>(m.vector.settling_steps) * dt_;
  m.profile_end_step = profile_end_;
  m.aligned = first_aligned_ <= steps;
  m.heading_lag_steps = m.aligned ? first_aligned_ - profile_end_ : 0;
  m.heading_lag_time = static_cast<double>(m.heading_lag_steps) * dt_;
  auto radius = [&](size_t i) {
    return turned_squared_[i] > 0.0 ? turned_path_[i] / turned_squared_[i] : std::numeric_limits<double>::infinity();
  };
  m.source_turn_radius = radius(0);
  for (int i = 1; i <= n_; ++i) m.turn_radius.push_back(radius(static_cast<size_t>(i)));
  m.formation_distortion_max = distortion_max_;
  const double terms = static_cast<double>(pairs_.size()) * static_cast<double>(rows_);
  m.formation_distortion_mean = terms > 0.0 ? distortion_sum_ / terms : 0.0;
  return m;
}

namespace {

double MeanOf(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

}  // namespace

std::vector<JsonExtra> SwarmMetricsFields(int n, double gamma_bar, double gamma, double beta, const SwarmMetrics& m) {
  static const char* const kNames[] = {"x", "y", "z"};
  auto steps_or_null = [](const SwarmSettling& s) { return s.settled ? std::to_string(s.settling_steps) : "null"; };
  std::vector<JsonExtra> fields = {
      {"n", std::to_string(n)},
      {"dim", std::to_string(m.dim)},
      {"gamma_bar", JsonNumber(gamma_bar)},
      {"gamma", JsonNumber(gamma)},
      {"beta", JsonNumber(beta)},
      {"settled", m.vector.settled ? "true" : "false"},
      {"settling_steps", steps_or_null(m.vector)},
      {"settling_time", m.vector.settled ? JsonNumber(m.settling_time) : "null"}};
  for (size_t c = 0; c < m.component.size(); ++c) {
    fields.push_back({std::string("settled_") + kNames[c], m.component[c].settled ? "true" : "false"});
    fields.push_back({std::string("settling_steps_") + kNames[c], steps_or_null(m.component[c])});
  }
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const double r : m.turn_radius) low = std::min(low, r), high = std::max(high, r);
  const double mean = MeanOf(m.turn_radius);
  fields.insert(fields.end(),
                {{"profile_end_step", std::to_string(m.profile_end_step)},
                 {"aligned", m.aligned ? "true" : "false"},
                 {"heading_lag_steps", m.aligned ? std::to_string(m.heading_lag_steps) : "null"},
                 {"heading_lag_time", m.aligned ? JsonNumber(m.heading_lag_time) : "null"},
                 {"source_turn_radius", JsonNumber(m.source_turn_radius)},
                 {"turn_radius_min", JsonNumber(low)},
                 {"turn_radius_mean", JsonNumber(mean)},
                 {"turn_radius_max", JsonNumber(high)},
                 {"formation_distortion_max", JsonNumber(m.formation_distortion_max)},
                 {"formation_distortion_mean", JsonNumber(m.formation_distortion_mean)}});
  return fields;
}

std::string SwarmMetricsJson(int n, double gamma_bar, double gamma, double beta, const SwarmMetrics& m,
                             const std::vector<JsonExtra>& extra) {
  std::vector<JsonExtra> fields = SwarmMetricsFields(n, gamma_bar, gamma, beta, m);
  std::string radii = "[";
  for (size_t i = 0; i < m.turn_radius.size(); ++i) radii += (i == 0 ? "" : ", ") + JsonNumber(m.turn_radius[i]);
  fields.push_back({"turn_radius", radii + "]"});
  fields.insert(fields.end(), extra.begin(), extra.end());
  return JsonObjectText(fields);
}

SwarmMetrics SimulateSwarmMetrics(const VectorScenario& scenario) {
  const Scenario& s = scenario.shared();
  const VectorTrajectory t = Simulate(scenario);
  SwarmMetricsAccumulator accumulator(s.graph, scenario.dim(), s.dt, scenario.Zd(), scenario.ProfileEndStep());
  std::vector<double> zs, z;
  for (long long k = 0; k <= t.steps(); ++k) {
    t.Row(k, zs, z);
    accumulator.Add(zs.data(), z.data());
  }
  return accumulator.Result();
}

}  // namespace dsr
