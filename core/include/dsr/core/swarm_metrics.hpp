#pragma once
// The measures of a flock whose states are velocities (a vector run, D = 2 or 3): settling per
// component and of the vector, the heading lag after a turn, each agent's turn radius and the
// formation's distortion. Fed one row at a time, so a long run need not be kept whole, and the
// same rows in the same order give the same bits wherever they are computed.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dsr/core/graph.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/vector_scenario.hpp"

namespace dsr {

struct SwarmSettling {
  bool settled = false;
  long long settling_steps = 0;  ///< the first k after which every agent stays inside the band
};

struct SwarmMetrics {
  int dim = 0;
  /// Per component c: every agent's |Z_i,c - Zd_c| within band |Zd| (the vector's magnitude,
  /// so a component whose Zd is 0, the x of a 90-degree turn, has a band too).
  std::vector<SwarmSettling> component;
  /// Of the vector: every agent's |Z_i - Zd| (Euclidean) within band |Zd|.
  SwarmSettling vector;
  double settling_time = 0.0;  ///< vector.settling_steps dt
  /// The heading (the angle of the x-y velocity from the x axis). Aligned from the first step
  /// k >= the profile's end after which every agent's heading stays within the tolerance (2
  /// degrees) of the source's; the lag is k minus the profile's end.
  long long profile_end_step = 0;
  bool aligned = false;
  long long heading_lag_steps = 0;
  double heading_lag_time = 0.0;
  /// Turn radius: the mean over the run of each step's radius dt |Z[k-1]| / |dtheta_k| (its
  /// path over its heading change), weighted by |dtheta_k|^2, i.e. sum |dtheta| s / sum
  /// dtheta^2: the radius where the heading turns, not diluted by the straight runs before and
  /// after (a path over the whole heading change would be); infinite if the heading never changed.
  double source_turn_radius = 0.0;
  std::vector<double> turn_radius;  ///< agent i at [i - 1]
  /// Formation: X_i[k+1] = X_i[k] + dt Z_i[k]. A neighbour pair's deviation at k is
  /// |(X_j[k] - X_i[k]) - (X_j[0] - X_i[0])| over every pair linked in either direction; the
  /// largest over the pairs and the run, and the mean over the pairs and the rows k = 0..N.
  double formation_distortion_max = 0.0;
  double formation_distortion_mean = 0.0;
};

class SwarmMetricsAccumulator {
 public:
  /// `zd` has D values (each component's final source value); `profile_end_step` is
  /// VectorScenario::ProfileEndStep.
  SwarmMetricsAccumulator(const Graph& graph, int dim, double dt, std::vector<double> zd,
                          long long profile_end_step, double band = 0.02, double heading_tolerance_degrees = 2.0);
  /// Row k (k = 0, 1, ...): `zs` D values, `z` n x D agent-major (z[(i - 1) D + c]).
  void Add(const double* zs, const double* z);
  /// The metrics of the rows added so far (at least one).
  SwarmMetrics Result() const;
  /// The largest pair deviation of the last row added (distortion against time).
  double row_distortion() const { return row_distortion_; }
  /// Headings of the last row added (radians): the source's, then agent i's at [i].
  const std::vector<double>& headings() const { return heading_; }
  /// X_i[k] - X_i[0] of the last row added, agent-major like `z`.
  const std::vector<double>& shifts() const { return shift_; }
  /// X_i[k] of the last row added: the graph's position (x, y, then 0) plus its shift.
  double Position(int agent, int component) const;
  /// The header `step,t,distortion,heading_s,heading_1..n,x1,y1[,z1],...` of SwarmCsvRow.
  std::string SwarmCsvHeader() const;
  /// Row k (the last added) at time k dt: distortion, headings in degrees, positions.
  std::string SwarmCsvRow(long long k) const;

 private:
  bool Aligned() const;
  int n_, dim_;
  double dt_;
  std::vector<double> zd_;
  double tolerance_;  // band |Zd|
  long long profile_end_;
  double heading_tolerance_;  // radians
  std::vector<std::pair<int, int>> pairs_;  // 0-based (i, j), i < j, ascending
  std::vector<double> initial_position_;    // agent-major, n x D

  long long rows_ = 0;
  std::vector<long long> component_first_inside_;
  long long vector_first_inside_ = 0;
  long long first_aligned_ = 0;
  std::vector<double> previous_z_;     // Z[rows-1]
  std::vector<double> previous_zs_;
  std::vector<double> shift_;          // X[rows-1] - X[0]
  std::vector<double> heading_;        // [0] the source, [i] agent i, of row rows-1
  std::vector<double> next_heading_;   // the row being added: each heading computed once
  std::vector<double> turned_path_;     // [0] the source, [i] agent i: sum |dtheta_k| dt |Z[k-1]|
  std::vector<double> turned_squared_;  // sum dtheta_k^2
  double row_distortion_ = 0.0;
  double distortion_max_ = 0.0;
  double distortion_sum_ = 0.0;
};

/// The swarm metrics of the lockstep run of `scenario` (dsr-sim's), every row of Simulate added
/// in order.
SwarmMetrics SimulateSwarmMetrics(const VectorScenario& scenario);

/// The fields of SwarmMetricsJson but the per-agent turn_radius array, in its order (a sweep's
/// CSV columns).
std::vector<JsonExtra> SwarmMetricsFields(int n, double gamma_bar, double gamma, double beta, const SwarmMetrics& m);

/// The vector run's JSON metrics object: n, dim, gamma_bar, gamma, beta, settled,
/// settling_steps, settling_time, settled_x, settling_steps_x, ..., profile_end_step, aligned,
/// heading_lag_steps, heading_lag_time, source_turn_radius, turn_radius_min, _mean, _max,
/// formation_distortion_max, formation_distortion_mean, turn_radius (per agent), then `extra`.
std::string SwarmMetricsJson(int n, double gamma_bar, double gamma, double beta, const SwarmMetrics& m,
                             const std::vector<JsonExtra>& extra = {});

}  // namespace dsr
