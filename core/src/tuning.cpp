#include "dsr/core/tuning.hpp"

#include <algorithm>
#include <cmath>

namespace dsr {

double DsrSpectralRadius(const std::vector<std::complex<double>>& eigenvalues_of_k, double gamma,
                         double beta) {
  double radius = 0.0;
  for (const std::complex<double>& lambda : eigenvalues_of_k) {
    const std::complex<double> p = 1.0 - gamma * lambda;  // 1 - mu
    const std::complex<double> b = (1.0 + beta) * p;     // z^2 - b z + c = 0
    const std::complex<double> c = beta * p;
    const std::complex<double> root = std::sqrt(b * b - 4.0 * c);
    radius = std::max({radius, std::abs((b + root) / 2.0), std::abs((b - root) / 2.0)});
  }
  return radius;
}

std::optional<long long> PredictedSettlingSteps(double radius, double band) {
  if (!(radius < 1.0)) return std::nullopt;
  if (radius <= 0.0) return 1;
  return static_cast<long long>(std::ceil(std::log(band) / std::log(radius)));
}

BetaTuning BestBeta(const std::vector<std::complex<double>>& eigenvalues_of_k, double gamma) {
  // The radius is not convex in beta (it has a kink where roots turn complex): scan, then refine
  // around the best grid point by golden-section search.
  const int grid = 2000;
  BetaTuning best{0.0, DsrSpectralRadius(eigenvalues_of_k, gamma, 0.0)};
  for (int i = 1; i < grid; ++i) {
    const double beta = static_cast<double>(i) / grid;
    const double r = DsrSpectralRadius(eigenvalues_of_k, gamma, beta);
    if (r < best.radius) best = {beta, r};
  }
  double lo = std::max(0.0, best.beta - 1.0 / grid), hi = std::min(1.0, best.beta + 1.0 / grid);
  const double golden = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    if (DsrSpectralRadius(eigenvalues_of_k, gamma, a) < DsrSpectralRadius(eigenvalues_of_k, gamma, b))
      hi = b;
    else
      lo = a;
  }
  const double refined = (lo + hi) / 2.0;
  const double r = DsrSpectralRadius(eigenvalues_of_k, gamma, refined);
  if (r < best.radius) best = {refined, r};
  return best;
}

namespace {

struct RealRange {
  double lmin = INFINITY, lmax = 0.0;
};

std::optional<RealRange> RealSpectrum(const std::vector<std::complex<double>>& eigenvalues) {
  RealRange range;
  for (const std::complex<double>& lambda : eigenvalues) {
    if (lambda.imag() != 0.0) return std::nullopt;
    range.lmin = std::min(range.lmin, lambda.real());
    range.lmax = std::max(range.lmax, lambda.real());
  }
  if (!(range.lmin > 0.0)) return std::nullopt;
  return range;
}

}  // namespace

std::optional<HeavyBallTuning> HeavyBallGains(
    const std::vector<std::complex<double>>& eigenvalues_of_k) {
  const auto range = RealSpectrum(eigenvalues_of_k);
  if (!range) return std::nullopt;
  const double lmin = range->lmin, lmax = range->lmax;
  const double root_k = std::sqrt(lmax / lmin);
  HeavyBallTuning t;
  t.gamma = 4.0 / std::pow(std::sqrt(lmax) + std::sqrt(lmin), 2);
  t.beta = std::pow((root_k - 1.0) / (root_k + 1.0), 2);
  t.dsr_radius = DsrSpectralRadius(eigenvalues_of_k, t.gamma, t.beta);
  return t;
}

std::optional<HeavyBallTuning> NesterovGains(
    const std::vector<std::complex<double>>& eigenvalues_of_k) {
  const auto range = RealSpectrum(eigenvalues_of_k);
  if (!range) return std::nullopt;
  const double root = std::sqrt(3.0 * range->lmax / range->lmin + 1.0);
  HeavyBallTuning t;
  t.gamma = 4.0 / (3.0 * range->lmax + range->lmin);
  t.beta = (root - 2.0) / (root + 2.0);
  t.dsr_radius = DsrSpectralRadius(eigenvalues_of_k, t.gamma, t.beta);
  return t;
}

}  // namespace dsr
