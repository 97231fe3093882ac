#pragma once
// Beyond the paper: the gains that make the DSR recursion converge fastest.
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

}  // namespace dsr
