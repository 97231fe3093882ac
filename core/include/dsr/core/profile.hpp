#pragma once
// The source value Zs[k]: what the leader asks the network to reach.
#include <string>
#include <utility>
#include <vector>

namespace dsr {

class SourceProfile {
 public:
  enum class Kind { kStep, kRamp, kTable };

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

  /// Zs at step k, time t = k dt.
  double At(long long k, double dt) const;
  /// The value the network should settle to (the last value of the profile).
  double Final() const;
  Kind kind() const { return kind_; }
  const std::string& description() const { return description_; }

 private:
  Kind kind_ = Kind::kStep;
  double zd_ = 0.0;
  double ramp_time_ = 0.0;
  std::vector<std::pair<double, double>> points_;
  std::string description_;
};

}  // namespace dsr
