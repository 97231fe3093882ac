#pragma once
// Growth laws of a sweep: settling steps against the number of agents as a power of n.
#include <optional>
#include <vector>

namespace dsr::sweep {

/// y ~ prefactor * x^exponent, fitted by least squares of log y against log x.
struct PowerLawFit {
  double exponent = 0.0;
  double prefactor = 0.0;
  double r_squared = 0.0;  ///< of the log-log line
  int points = 0;
};
/// Empty unless there are two distinct x; every x and y must be positive (others are skipped).
std::optional<PowerLawFit> FitPowerLaw(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace dsr::sweep
