#pragma once
// The paper's measures of a transition (Section III-D) and the formation of Section IV-C.
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/trajectory.hpp"

namespace dsr {

struct TransitionMetrics {
  bool settled = false;
  long long settling_steps = 0;  ///< k_Ts: first k after which every agent stays within 2% of Zd
  double settling_time = 0.0;    ///< T_s = k_Ts dt
  /// Delta = (dt / Zd) sum_{k=1}^{k_Ts} |Z[k] - mean(Z[k])|_1 (to the horizon if not settled)
  double delta = 0.0;
  double delta_star = 0.0;  ///< Delta / T_s
  double delta_zd = 0.0;    ///< Zd Delta: the form the paper's printed values match
  /// Formation: X[k+1] = X[k] + dt Z[k] from the layout positions (spacing 1). The distortion is
  /// the largest distance of an agent from where a rigid translation of the formation puts it.
  double formation_distortion_final = 0.0;
  double formation_distortion_peak = 0.0;
};

/// `band` is the relative settling band (the paper's 2%).
TransitionMetrics ComputeMetrics(const Trajectory& trajectory, double zd, double band = 0.02);

/// ComputeMetrics fed one row Z[k] at a time (k = 0, 1, ...), so a long run need not be kept
/// whole: the same sums in the same order, so the same bits.
class MetricsAccumulator {
 public:
  MetricsAccumulator(double dt, double zd, double band = 0.02);
  void Add(const std::vector<double>& z);
  /// The metrics of the rows added so far (at least one).
  TransitionMetrics Result() const;

 private:
  double dt_, zd_, band_;
  long long rows_ = 0;
  long long first_inside_ = 0;  ///< every row from here on is inside the band
  double spread_sum_ = 0.0;     ///< sum_{k=1}^{rows-1} |Z[k] - mean|_1
  double spread_sum_at_first_inside_ = 0.0;
  std::vector<double> previous_;  ///< Z[rows-1]: it moves the formation once a next row exists
  std::vector<double> shift_;     ///< X_i[rows-1] - X_i[0]
  double distortion_peak_ = 0.0;
};

/// Extra keys appended to the JSON object, already formatted (`"key": value`).
struct JsonExtra {
  std::string key;
  std::string value;
};

/// `fields` as one JSON object, a key a line, in their order: the metrics files' layout.
std::string JsonObjectText(const std::vector<JsonExtra>& fields);

/// The JSON metrics object's keys and formatted values, in its order (CSV columns, say).
std::vector<JsonExtra> MetricsFields(int n, double gamma_bar, double gamma, double beta,
                                     const TransitionMetrics& m);

/// The JSON metrics object: n, gamma_bar, gamma, beta, settled, settling_steps, settling_time,
/// delta, delta_star, delta_zd (null where not settled), formation, then `extra`.
std::string MetricsJson(int n, double gamma_bar, double gamma, double beta,
                        const TransitionMetrics& m, const std::vector<JsonExtra>& extra = {});

}  // namespace dsr
