#include "dsr/sweep/fit.hpp"

#include <cmath>

namespace dsr::sweep {

std::optional<PowerLawFit> FitPowerLaw(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    lx.push_back(std::log(x[i]));
    ly.push_back(std::log(y[i]));
  }
  const double count = static_cast<double>(lx.size());
  double mean_x = 0.0, mean_y = 0.0;
  for (size_t i = 0; i < lx.size(); ++i) {
    mean_x += lx[i];
    mean_y += ly[i];
  }
  mean_x /= count;
  mean_y /= count;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (size_t i = 0; i < lx.size(); ++i) {
    sxx += (lx[i] - mean_x) * (lx[i] - mean_x);
    sxy += (lx[i] - mean_x) * (ly[i] - mean_y);
    syy += (ly[i] - mean_y) * (ly[i] - mean_y);
  }
  if (lx.size() < 2 || !(sxx > 0.0)) return std::nullopt;
  PowerLawFit fit;
  fit.exponent = sxy / sxx;
  fit.prefactor = std::exp(mean_y - fit.exponent * mean_x);
  fit.r_squared = syy > 0.0 ? sxy * sxy / (sxx * syy) : 1.0;
  fit.points = static_cast<int>(lx.size());
  return fit;
}

}  // namespace dsr::sweep
