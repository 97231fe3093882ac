#pragma once
// The source value Zs[k]: what the leader asks the network to reach.
#include <string>
#include <utility>
#include <vector>

namespace dsr {

class SourceProfile {
 public:
  enum class Kind { kStep, kRamp, kTable, kTurn };

  /// Zs[0] = 0, Zs[k] = zd for k >= 1 (the paper's step).
  static SourceProfile Step(double zd);
  /// Sinusoidal acceleration from 0 to zd in ramp_time seconds:
  /// Zs(t) = zd (tau - sin(2 pi tau) / (2 pi)), tau = min(t / ramp_time, 1).
  static SourceProfile Ramp(double zd, double ramp_time);
  /// (time, value) points, linearly interpolated, held constant outside their range.
  static SourceProfile Table(std::vector<std::pair<double, double>> points, std::string name);
  /// Parses "time,value" rows (an optional header, '#' comments);
  /// errors are std::invalid_argument("FILE:LINE: ...").
  static SourceProfile ParseCsv(const std::string& text, const std::string& file_name);
  /// ParseCsv of the file at `path`.
  static SourceProfile LoadCsv(const std::string& path);
  /// "step", "ramp" or "csv:FILE".
  static SourceProfile FromSpec(const std::string& spec, double zd, double ramp_time);

  /// One component of a turning velocity (the swarm turn): speed |zd|, heading from the x axis
  /// theta(t) = angle (tau - sin(2 pi tau) / (2 pi)), tau = min(t / ramp_time, 1), the ramp's
  /// shape. Component 0 is speed cos(theta), 1 is speed sin(theta), 2 is 0 (the turn is in the
  /// x-y plane). `angle_degrees` is signed: positive turns towards +y.
  static SourceProfile TurnComponent(double speed, double angle_degrees, double ramp_time, int component);
  /// Parses "time,x,y[,z]" rows (`dim` value columns; an optional header, '#' comments), one
  /// table per component; errors are std::invalid_argument("FILE:LINE: ..."). dim 1 is ParseCsv.
  static std::vector<SourceProfile> ParseCsvColumns(const std::string& text, const std::string& file_name,
                                                    int dim);
  /// ParseCsvColumns of the file at `path`.
  static std::vector<SourceProfile> LoadCsvColumns(const std::string& path, int dim);

  /// Zs at step k, time t = k dt.
  double At(long long k, double dt) const;
  /// The value the network should settle to (the last value of the profile; the turn's
  /// component after the turn).
  double Final() const;
  Kind kind() const { return kind_; }
  /// The first step from which the profile is constant: 1 for the step, ceil(ramp_time / dt)
  /// for the ramp and the turn, the last row's time for a table (the turn's end, for the
  /// heading lag).
  long long EndStep(double dt) const;
  const std::string& description() const { return description_; }

 private:
  double TurnAt(double tau) const;  // kTurn: the component at ramp fraction tau
  Kind kind_ = Kind::kStep;
  double zd_ = 0.0;
  double ramp_time_ = 0.0;
  double turn_radians_ = 0.0;  // kTurn: the heading's total change
  int component_ = 0;          // kTurn: which component of the velocity
  std::vector<std::pair<double, double>> points_;
  std::string description_;
};

}  // namespace dsr
