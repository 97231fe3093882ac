#include "dsr/core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dsr/core/number_format.hpp"

namespace dsr {

namespace {

bool AllWithinBand(const std::vector<double>& z, double zd, double band) {
  const double tolerance = band * std::abs(zd);
  return std::all_of(z.begin(), z.end(), [&](double zi) { return std::abs(zi - zd) <= tolerance; });
}

double SpreadL1(const std::vector<double>& z) {
  double mean = 0.0;
  for (double zi : z) mean += zi;
  mean /= static_cast<double>(z.size());
  double spread = 0.0;
  for (double zi : z) spread += std::abs(zi - mean);
  return spread;
}

// Largest distance of an agent from the rigid translation of the formation (its mean shift).
double Distortion(const std::vector<double>& shift) {
  double mean = 0.0;
  for (double s : shift) mean += s;
  mean /= static_cast<double>(shift.size());
  double worst = 0.0;
  for (double s : shift) worst = std::max(worst, std::abs(s - mean));
  return std::isfinite(mean) ? worst : mean;  // a diverged run says so
}

}  // namespace

TransitionMetrics ComputeMetrics(const Trajectory& t, double zd, double band) {
  TransitionMetrics m;
  const long long steps = t.steps();
  // k_Ts: walk back from the horizon while the whole network stays in the band.
  long long first_inside = steps + 1;
  while (first_inside > 0 && AllWithinBand(t.z[static_cast<size_t>(first_inside - 1)], zd, band))
    --first_inside;
  m.settled = first_inside <= steps;
  m.settling_steps = m.settled ? first_inside : 0;
  m.settling_time = static_cast<double>(m.settling_steps) * t.dt;
  const long long last = m.settled ? m.settling_steps : steps;
  double sum = 0.0;
  for (long long k = 1; k <= last; ++k) sum += SpreadL1(t.z[static_cast<size_t>(k)]);
  m.delta = t.dt / zd * sum;
  m.delta_star = m.settled && m.settling_time > 0 ? m.delta / m.settling_time : 0.0;
  m.delta_zd = zd * m.delta;

  std::vector<double> shift(static_cast<size_t>(t.agents()), 0.0);  // X_i[k] - X_i[0]
  for (long long k = 0; k < steps; ++k) {
    for (size_t i = 0; i < shift.size(); ++i) shift[i] += t.dt * t.z[static_cast<size_t>(k)][i];
    m.formation_distortion_peak = std::max(m.formation_distortion_peak, Distortion(shift));
  }
  m.formation_distortion_final = Distortion(shift);
  return m;
}

std::string MetricsJson(int n, double gamma_bar, double gamma, double beta,
                        const TransitionMetrics& m, const std::vector<JsonExtra>& extra) {
  auto settled_or_null = [&](double value) { return m.settled ? JsonNumber(value) : "null"; };
  std::ostringstream json;
  json << "{\n"
       << "  \"n\": " << n << ",\n"
       << "  \"gamma_bar\": " << JsonNumber(gamma_bar) << ",\n"
       << "  \"gamma\": " << JsonNumber(gamma) << ",\n"
       << "  \"beta\": " << JsonNumber(beta) << ",\n"
       << "  \"settled\": " << (m.settled ? "true" : "false") << ",\n"
       << "  \"settling_steps\": " << (m.settled ? std::to_string(m.settling_steps) : "null")
       << ",\n"
       << "  \"settling_time\": " << settled_or_null(m.settling_time) << ",\n"
       << "  \"delta\": " << JsonNumber(m.delta) << ",\n"
       << "  \"delta_star\": " << settled_or_null(m.delta_star) << ",\n"
       << "  \"delta_zd\": " << JsonNumber(m.delta_zd) << ",\n"
       << "  \"formation_distortion_final\": " << JsonNumber(m.formation_distortion_final)
       << ",\n"
       << "  \"formation_distortion_peak\": " << JsonNumber(m.formation_distortion_peak);
  for (const JsonExtra& e : extra) json << ",\n  \"" << e.key << "\": " << e.value;
  json << "\n}\n";
  return json.str();
}

}  // namespace dsr
