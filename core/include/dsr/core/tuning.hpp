#pragma once
// Beyond the paper: the gains that make the DSR recursion converge fastest.
#include <Eigen/Dense>
#include <complex>
#include <optional>
#include <vector>

namespace dsr {

/// Spectral radius of the DSR recursion for the eigenvalues lambda of K: per mode mu = gamma
/// lambda, the roots of z^2 - (1+beta)(1-mu) z + beta(1-mu) = 0.
double DsrSpectralRadius(const std::vector<std::complex<double>>& eigenvalues_of_k, double gamma,
                         double beta);
/// Steps for a mode decaying at `radius` to fall to `band` (2%): ceil(ln band / ln radius).
std::optional<long long> PredictedSettlingSteps(double radius, double band = 0.02);

struct BetaTuning {
  double beta = 0.0;
  double radius = 0.0;
};
/// The beta in [0, 1) that minimises the DSR spectral radius for fixed gamma.
BetaTuning BestBeta(const std::vector<std::complex<double>>& eigenvalues_of_k, double gamma);

struct HeavyBallTuning {
  double gamma = 0.0;
  double beta = 0.0;
  double dsr_radius = 0.0;  ///< what the DSR recursion reaches with these gains
};
/// Heavy-ball optimum: gamma* = 4/(sqrt(lmax)+sqrt(lmin))^2, beta* = ((sqrt(k)-1)/(sqrt(k)+1))^2 with k = lmax/lmin:
/// only for real (symmetric K) spectra, empty otherwise.
std::optional<HeavyBallTuning> HeavyBallGains(
    const std::vector<std::complex<double>>& eigenvalues_of_k);
/// The DSR recursion is Nesterov's method on the quadratic potential; its optimum for a real
/// spectrum in [lmin, lmax] is gamma = 4/(3 lmax + lmin), beta = (sqrt(3k+1)-2)/(sqrt(3k+1)+2).
std::optional<HeavyBallTuning> NesterovGains(
    const std::vector<std::complex<double>>& eigenvalues_of_k);

/// The DSR recursion with the neighbours' states and Zs D steps late (DeliveryModel): agent i
/// uses its own Z_i[k] (K_ii, undelayed) and its in-neighbours' Z_j[k-D] (-a_ij, delayed), so
/// with Kd = diag(K), Ko = K - Kd
///   Z[k+1] = (1+beta)(I - gamma Kd) Z[k] - beta (I - gamma Kd) Z[k-1]
///            - (1+beta) gamma Ko Z[k-D] + beta gamma Ko Z[k-1-D] + ...Zs.
/// Kd and Ko do not commute in general, so its modes are not those of K: the spectral radius is
/// that of the companion matrix on [Z[k], Z[k-1], ..., Z[k-D-1]], n (D+2) square.
class DelayedRecursion {
 public:
  DelayedRecursion(const Eigen::MatrixXd& k, int delay);
  /// The same with K's eigenvalues known already (D = 0 uses only them).
  DelayedRecursion(const Eigen::MatrixXd& k, int delay, std::vector<std::complex<double>> eigenvalues_of_k);
  /// The spectral radius for (gamma, beta): per mode of K at D = 0 (exact and cheap there), else
  /// the eigenvalues of the companion (dense: O((n (D+2))^3)).
  double SpectralRadius(double gamma, double beta) const;
  /// The companion matrix itself (tests; D = 0 included).
  Eigen::MatrixXd Companion(double gamma, double beta) const;
  int delay() const { return delay_; }
  int agents() const { return static_cast<int>(k_.rows()); }

 private:
  Eigen::MatrixXd k_;
  std::vector<std::complex<double>> eigenvalues_;  // of K
  int delay_;
};

/// The largest beta >= 0 with a spectral radius below 1 for this gamma (bisection to 1e-6 below
/// `unstable_beta`, which must be unstable; the stable betas are taken to be an interval from
/// 0), or none when beta = 0 is unstable already.
std::optional<double> LargestStableBeta(const DelayedRecursion& recursion, double gamma, double unstable_beta);

/// The beta in [0, 1) that minimises the delayed recursion's spectral radius for fixed gamma.
BetaTuning BestDelayedBeta(const DelayedRecursion& recursion, double gamma);

struct GainTuning {
  double gamma = 0.0;
  double beta = 0.0;
  double radius = 0.0;
};
/// The (gamma, beta), gamma in (0, gamma_bar), beta in [0, 1), minimising the delayed
/// recursion's spectral radius: scans of both on log scales (the best beta comes within 1e-4
/// of 1 at small gamma), then rounds of refining each in turn near the best pair (the radius
/// has kinks: a good pair, not a proven optimum).
GainTuning BestDelayedGains(const DelayedRecursion& recursion, double gamma_bar);

}  // namespace dsr
