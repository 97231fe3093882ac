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

MetricsAccumulator::MetricsAccumulator(double dt, double zd, double band)
    : dt_(dt), zd_(zd), band_(band) {}

void MetricsAccumulator::Add(const std::vector<double>& z) {
  const long long k = rows_++;
  if (k > 0) {
    spread_sum_ += SpreadL1(z);
    // The formation moves by dt Z[k-1] up to the horizon: only once Z[k] exists is k-1 before it.
    for (size_t i = 0; i < shift_.size(); ++i) shift_[i] += dt_ * previous_[i];
    distortion_peak_ = std::max(distortion_peak_, Distortion(shift_));
  } else {
    shift_.assign(z.size(), 0.0);
  }
  // k_Ts: the step after the last row outside the band; Delta sums the spreads up to it.
  if (!AllWithinBand(z, zd_, band_)) first_inside_ = k + 1;
  if (first_inside_ == k) spread_sum_at_first_inside_ = spread_sum_;
  previous_ = z;
}

TransitionMetrics MetricsAccumulator::Result() const {
  TransitionMetrics m;
  const long long steps = rows_ - 1;
  m.settled = first_inside_ <= steps;
  m.settling_steps = m.settled ? first_inside_ : 0;
  m.settling_time = static_cast<double>(m.settling_steps) * dt_;
  m.delta = dt_ / zd_ * (m.settled ? spread_sum_at_first_inside_ : spread_sum_);
  m.delta_star = m.settled && m.settling_time > 0 ? m.delta / m.settling_time : 0.0;
  m.delta_zd = zd_ * m.delta;
  m.formation_distortion_peak = distortion_peak_;
  m.formation_distortion_final = Distortion(shift_);
  return m;
}

TransitionMetrics ComputeMetrics(const Trajectory& t, double zd, double band) {
  MetricsAccumulator accumulator(t.dt, zd, band);
  for (const std::vector<double>& row : t.z) accumulator.Add(row);
  return accumulator.Result();
}

std::vector<JsonExtra> MetricsFields(int n, double gamma_bar, double gamma, double beta,
                                     const TransitionMetrics& m) {
  auto settled_or_null = [&](double value) { return m.settled ? JsonNumber(value) : "null"; };
  return {{"n", std::to_string(n)},
          {"gamma_bar", JsonNumber(gamma_bar)},
          {"gamma", JsonNumber(gamma)},
          {"beta", JsonNumber(beta)},
          {"settled", m.settled ? "true" : "false"},
          {"settling_steps", m.settled ? std::to_string(m.settling_steps) : "null"},
          {"settling_time", settled_or_null(m.settling_time)},
          {"delta", JsonNumber(m.delta)},
          {"delta_star", settled_or_null(m.delta_star)},
          {"delta_zd", JsonNumber(m.delta_zd)},
          {"formation_distortion_final", JsonNumber(m.formation_distortion_final)},
          {"formation_distortion_peak", JsonNumber(m.formation_distortion_peak)}};
}

std::string MetricsJson(int n, double gamma_bar, double gamma, double beta,
                        const TransitionMetrics& m, const std::vector<JsonExtra>& extra) {
  std::vector<JsonExtra> fields = MetricsFields(n, gamma_bar, gamma, beta, m);
  fields.insert(fields.end(), extra.begin(), extra.end());
  return JsonObjectText(fields);
}

std::string JsonObjectText(const std::vector<JsonExtra>& fields) {
  std::ostringstream json;
  json << "{";
  for (size_t i = 0; i < fields.size(); ++i)
    json << (i == 0 ? "\n" : ",\n") << "  \"" << fields[i].key << "\": " << fields[i].value;
  json << "\n}\n";
  return json.str();
}

}  // namespace dsr
