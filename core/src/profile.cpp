#include "dsr/core/profile.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

SourceProfile SourceProfile::Step(double zd) {
  SourceProfile p;
  p.kind_ = Kind::kStep;
  p.zd_ = zd;
  p.description_ = "step to " + FormatShort(zd);
  return p;
}

SourceProfile SourceProfile::Ramp(double zd, double ramp_time) {
  if (!(ramp_time > 0.0) || !std::isfinite(ramp_time))
    throw std::invalid_argument("--ramp-time: must be a positive number of seconds, got " +
                                FormatShort(ramp_time));
  SourceProfile p;
  p.kind_ = Kind::kRamp;
  p.zd_ = zd;
  p.ramp_time_ = ramp_time;
  p.description_ = "sinusoidal-acceleration ramp to " + FormatShort(zd) + " in " +
                   FormatShort(ramp_time) + " s";
  return p;
}

SourceProfile SourceProfile::Table(std::vector<std::pair<double, double>> points,
                                   std::string name) {
  if (points.empty()) throw std::invalid_argument(name + ": no (time,value) rows");
  SourceProfile p;
  p.kind_ = Kind::kTable;
  p.points_ = std::move(points);
  p.zd_ = p.points_.back().second;
  p.description_ = "table " + name;
  return p;
}

std::vector<SourceProfile> SourceProfile::ParseCsvColumns(const std::string& text, const std::string& path,
                                                          int dim) {
  if (dim == 1) return {ParseCsv(text, path)};
  static const char* const kNames[] = {"x", "y", "z"};
  std::string usage = "time";
  for (int c = 0; c < dim; ++c) usage += std::string(",") + kNames[c];
  std::istringstream file(text);
  std::vector<std::vector<std::pair<double, double>>> columns(static_cast<size_t>(dim));
  std::string raw;
  int line = 0;
  bool first_row = true;
  while (std::getline(file, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    raw.erase(std::remove_if(raw.begin(), raw.end(), [](char c) { return std::isspace(c); }), raw.end());
    if (raw.empty()) continue;
    const std::string where = path + ":" + std::to_string(line);
    std::vector<std::string> cells;
    std::stringstream fields(raw);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    if (!raw.empty() && raw.back() == ',') cells.push_back("");
    if (cells.size() != static_cast<size_t>(dim) + 1)
      throw std::invalid_argument(where + ": expected '" + usage + "' (" + std::to_string(dim + 1) +
                                  " columns for --dim " + std::to_string(dim) + "), got " +
                                  std::to_string(cells.size()));
    const bool header = first_row && !cells[0].empty() && std::isalpha(static_cast<unsigned char>(cells[0][0]));
    first_row = false;
    if (header) continue;
    const double t = ParseDouble(cells[0], where);
    for (int c = 0; c < dim; ++c) {
      auto& points = columns[static_cast<size_t>(c)];
      points.emplace_back(t, ParseDouble(cells[static_cast<size_t>(c) + 1], where));
      if (points.size() > 1 && !(points.back().first > points[points.size() - 2].first))
        throw std::invalid_argument(where + ": times must increase");
    }
  }
  if (columns.front().empty()) throw std::invalid_argument(path + ": no (" + usage + ") rows");
  std::vector<SourceProfile> profiles;
  for (int c = 0; c < dim; ++c)
    profiles.push_back(Table(std::move(columns[static_cast<size_t>(c)]), path + " (" + kNames[c] + ")"));
  return profiles;
}

std::vector<SourceProfile> SourceProfile::LoadCsvColumns(const std::string& path, int dim) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open profile file");
  std::ostringstream text;
  text << file.rdbuf();
  return ParseCsvColumns(text.str(), path, dim);
}

SourceProfile SourceProfile::TurnComponent(double speed, double angle_degrees, double ramp_time, int component) {
  if (!std::isfinite(speed) || speed == 0.0)
    throw std::invalid_argument("--zd: a turn needs a finite non-zero speed |zd|, got " + FormatShort(speed));
  if (!std::isfinite(angle_degrees) || std::abs(angle_degrees) > 360.0)
    throw std::invalid_argument("--turn-angle: expected degrees in [-360, 360], got " + FormatShort(angle_degrees));
  if (!(ramp_time > 0.0) || !std::isfinite(ramp_time))
    throw std::invalid_argument("--ramp-time: must be a positive number of seconds, got " +
                                FormatShort(ramp_time));
  if (component < 0 || component > 2) throw std::logic_error("TurnComponent: component out of 0..2");
  SourceProfile p;
  p.kind_ = Kind::kTurn;
  p.ramp_time_ = ramp_time;
  p.turn_radians_ = angle_degrees * M_PI / 180.0;
  p.component_ = component;
  p.zd_ = speed;  // the turn's speed; Final() is the component at the turn's end
  static const char* const kNames[] = {"x", "y", "z"};
  p.description_ = std::string("turn (") + kNames[component] + ") of " + FormatShort(angle_degrees) +
                   " degrees at speed " + FormatShort(std::abs(speed)) + " in " + FormatShort(ramp_time) + " s";
  return p;
}

long long SourceProfile::EndStep(double dt) const {
  switch (kind_) {
    case Kind::kStep:
      return 1;
    case Kind::kRamp:
    case Kind::kTurn:
      return static_cast<long long>(std::ceil(ramp_time_ / dt));
    case Kind::kTable:
      return std::max(0LL, static_cast<long long>(std::ceil(points_.back().first / dt)));
  }
  return 0;
}

SourceProfile SourceProfile::ParseCsv(const std::string& text, const std::string& path) {
  std::istringstream file(text);
  std::vector<std::pair<double, double>> points;
  std::string raw;
  int line = 0;
  while (std::getline(file, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    raw.erase(std::remove_if(raw.begin(), raw.end(), [](char c) { return std::isspace(c); }),
              raw.end());
    if (raw.empty()) continue;
    const std::string where = path + ":" + std::to_string(line);
    const size_t comma = raw.find(',');
    if (comma == std::string::npos || raw.find(',', comma + 1) != std::string::npos)
      throw std::invalid_argument(where + ": expected 'time,value'");
    const std::string t = raw.substr(0, comma), v = raw.substr(comma + 1);
    if (points.empty() && !t.empty() && std::isalpha(static_cast<unsigned char>(t[0])))
      continue;  // a header row
    points.emplace_back(ParseDouble(t, where), ParseDouble(v, where));
    if (points.size() > 1 && !(points.back().first > points[points.size() - 2].first))
      throw std::invalid_argument(where + ": times must increase");
  }
  return Table(std::move(points), path);
}

SourceProfile SourceProfile::LoadCsv(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open profile file");
  std::ostringstream text;
  text << file.rdbuf();
  return ParseCsv(text.str(), path);
}

SourceProfile SourceProfile::FromSpec(const std::string& spec, double zd, double ramp_time) {
  if (!std::isfinite(zd) || zd == 0.0)
    throw std::invalid_argument("--zd: must be a finite non-zero value, got " + FormatShort(zd));
  if (spec == "step") return Step(zd);
  if (spec == "ramp") return Ramp(zd, ramp_time);
  if (spec.rfind("csv:", 0) == 0 && spec.size() > 4) return LoadCsv(spec.substr(4));
  throw std::invalid_argument("--profile: unknown profile '" + spec +
                              "' (expected step, ramp or csv:FILE)");
}

double SourceProfile::At(long long k, double dt) const {
  const double t = static_cast<double>(k) * dt;
  switch (kind_) {
    case Kind::kStep:
      return k >= 1 ? zd_ : 0.0;
    case Kind::kRamp: {
      const double tau = std::min(t / ramp_time_, 1.0);
      const double two_pi = 2.0 * M_PI;
      return zd_ * (tau - std::sin(two_pi * tau) / two_pi);
    }
    case Kind::kTurn:
      return TurnAt(std::min(t / ramp_time_, 1.0));
    case Kind::kTable: {
      if (t <= points_.front().first) return points_.front().second;
      if (t >= points_.back().first) return points_.back().second;
      const auto upper = std::upper_bound(
          points_.begin(), points_.end(), t,
          [](double time, const std::pair<double, double>& p) { return time < p.first; });
      const auto lower = upper - 1;
      const double f = (t - lower->first) / (upper->first - lower->first);
      const double rise = upper->second - lower->second;
      // Values of opposite signs near the largest double overflow `rise`: blend them instead.
      if (!std::isfinite(rise)) return (1.0 - f) * lower->second + f * upper->second;
      return lower->second + f * rise;
    }
  }
  return 0.0;
}

double SourceProfile::Final() const {
  // The turn keeps its speed in zd_: its final value is the velocity's component after the turn.
  if (kind_ == Kind::kTurn) return TurnAt(1.0);  // what At gives once tau is clamped at 1
  return zd_;
}

double SourceProfile::TurnAt(double tau) const {
  const double two_pi = 2.0 * M_PI;
  const double heading = turn_radians_ * (tau - std::sin(two_pi * tau) / two_pi);
  const double speed = std::abs(zd_);
  if (component_ == 0) return speed * std::cos(heading);
  if (component_ == 1) return speed * std::sin(heading);
  return 0.0;
}

}  // namespace dsr
