#include "dsr/core/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "dsr/core/laplacian.hpp"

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

namespace dsr {

DelayedRecursion::DelayedRecursion(const Eigen::MatrixXd& k, int delay)
    : DelayedRecursion(k, delay, delay == 0 ? Eigenvalues(k) : std::vector<std::complex<double>>{}) {}

DelayedRecursion::DelayedRecursion(const Eigen::MatrixXd& k, int delay,
                                   std::vector<std::complex<double>> eigenvalues_of_k)
    : k_(k), eigenvalues_(std::move(eigenvalues_of_k)), delay_(delay) {}

Eigen::MatrixXd DelayedRecursion::Companion(double gamma, double beta) const {
  const Eigen::Index n = k_.rows(), blocks = delay_ + 2;
  const Eigen::MatrixXd self = Eigen::MatrixXd(k_.diagonal().asDiagonal());  // Kd: undelayed
  const Eigen::MatrixXd others = k_ - self;                                   // Ko: delayed
  const Eigen::MatrixXd own = Eigen::MatrixXd::Identity(n, n) - gamma * self;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n * blocks, n * blocks);
  m.block(0, 0, n, n) += (1.0 + beta) * own;
  m.block(0, n, n, n) += -beta * own;
  m.block(0, n * delay_, n, n) += -(1.0 + beta) * gamma * others;
  m.block(0, n * (delay_ + 1), n, n) += beta * gamma * others;
  for (Eigen::Index b = 1; b < blocks; ++b) m.block(n * b, n * (b - 1), n, n).setIdentity();
  return m;
}

double DelayedRecursion::SpectralRadius(double gamma, double beta) const {
  if (delay_ == 0) return DsrSpectralRadius(eigenvalues_, gamma, beta);
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(Companion(gamma, beta), false);
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

std::optional<double> LargestStableBeta(const DelayedRecursion& recursion, double gamma, double unstable_beta) {
  if (!(recursion.SpectralRadius(gamma, 0.0) < 1.0)) return std::nullopt;
  double stable = 0.0, unstable = unstable_beta;
  while (unstable - stable > 1e-6) {
    const double mid = (stable + unstable) / 2.0;
    (recursion.SpectralRadius(gamma, mid) < 1.0 ? stable : unstable) = mid;
  }
  return stable;
}

namespace {

// The minimum of f over [lo, hi]: a scan of `points` cells (f is not convex: it has kinks where
// roots turn complex), then golden-section search in the cells beside the best point.
template <typename F>
std::pair<double, double> MinimiseScanned(const F& f, double lo, double hi, int points, int refinements) {
  const double cell = (hi - lo) / points;
  double best_x = lo, best_f = f(lo);
  for (int i = 1; i < points; ++i) {
    const double x = lo + cell * i;
    const double fx = f(x);
    if (fx < best_f) best_x = x, best_f = fx;
  }
  double a = std::max(lo, best_x - cell), b = std::min(hi, best_x + cell);
  const double golden = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int i = 0; i < refinements; ++i) {
    const double x1 = b - golden * (b - a), x2 = a + golden * (b - a);
    if (f(x1) < f(x2))
      b = x2;
    else
      a = x1;
  }
  const double refined = (a + b) / 2.0, f_refined = f(refined);
  if (f_refined < best_f) best_x = refined, best_f = f_refined;
  return {best_x, best_f};
}

}  // namespace

BetaTuning BestDelayedBeta(const DelayedRecursion& recursion, double gamma) {
  const auto [beta, radius] = MinimiseScanned(
      [&](double b) { return recursion.SpectralRadius(gamma, b); }, 0.0, 1.0, 100, 30);
  return BetaTuning{beta, radius};
}

GainTuning BestDelayedGains(const DelayedRecursion& recursion, double gamma_bar) {
  // With a delay the best pairs range from beta ~ 0.5 at gamma ~ gamma_bar / 2 to beta within
  // 1e-4 of 1 at gamma ~ gamma_bar / 30 (a small step barely excites the delayed modes and a
  // heavy momentum makes up for it). So both are searched on log scales, beta as
  // u = -log10(1 - beta) in [0, 5], gamma as gamma_bar 10^-w, w in [0.02, 3]. Each radius is an
  // eigenvalue problem of n (D+2): a coarse scan of w, each with a scanned best u, then rounds
  // of refining w and u in turn near the best pair.
  const auto beta_of = [](double u) { return 1.0 - std::pow(10.0, -u); };
  const auto gamma_of = [&](double w) { return gamma_bar * std::pow(10.0, -w); };
  const auto radius = [&](double w, double u) { return recursion.SpectralRadius(gamma_of(w), beta_of(u)); };
  double best_w = 0.0, best_u = 0.0, best_radius = INFINITY;
  for (int i = 0; i < 20; ++i) {
    const double w = 0.02 + 0.15 * i;
    const auto [u, r] = MinimiseScanned([&](double x) { return radius(w, x); }, 0.0, 5.0, 30, 16);
    if (r < best_radius) best_w = w, best_u = u, best_radius = r;
  }
  double w_span = 0.15, u_span = 5.0 / 30.0;
  for (int round = 0; round < 4; ++round) {
    const double u = best_u;
    const auto [w, r_w] = MinimiseScanned([&](double x) { return radius(x, u); }, std::max(best_w - w_span, 1e-3),
                                          best_w + w_span, 8, 12);
    if (r_w < best_radius) best_w = w, best_radius = r_w;
    const double w_now = best_w;
    const auto [u_new, r_u] = MinimiseScanned([&](double x) { return radius(w_now, x); },
                                              std::max(best_u - u_span, 0.0), best_u + u_span, 8, 12);
    if (r_u < best_radius) best_u = u_new, best_radius = r_u;
    w_span /= 4.0;
    u_span /= 4.0;
  }
  return GainTuning{gamma_of(best_w), beta_of(best_u), best_radius};
}

}  // namespace dsr
