#pragma once
// A run whose states are vectors of D = 2 or 3 components (velocities in the plane or in space):
// the paper's law applied per component with the same K, B, gamma and beta. A vector run is D
// scalar scenarios, one per component, each stepped by the unchanged scalar law and simulator,
// so each component of a vector run equals the scalar run of that component's source to the last
// bit by construction, and D = 1 never reaches this code (docs/design.md, "Vector states").
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "dsr/core/scenario.hpp"

namespace dsr {

inline constexpr int kMaxDim = 3;

/// The component names of the CSV contract and the messages: x, y, z.
const char* ComponentName(int component);

struct VectorScenario {
  /// x, y[, z]: one graph, gains, dt, horizon and delivery; each its own profile and Z[0].
  std::vector<Scenario> components;
  bool turn = false;  ///< --profile turn

  /// Validates the options as Scenario::Build does, and --dim, --zd X,Y[,Z], --profile turn,
  /// --turn-angle and D-column profile files; throws std::invalid_argument naming the option
  /// or file and line. `options.dim` must be 2 or 3.
  static VectorScenario Build(const ScenarioOptions& options,
                              const std::function<std::vector<std::complex<double>>(const Eigen::MatrixXd&)>&
                                  eigenvalues_of = Eigenvalues);

  int dim() const { return static_cast<int>(components.size()); }
  /// The graph, gains, dt, horizon, delivery: the components share them.
  const Scenario& shared() const { return components.front(); }
  /// Zd: each component's final source value.
  std::vector<double> Zd() const;
  /// The step the source's profile ends (the latest over the components): the heading lag
  /// counts from it.
  long long ProfileEndStep() const;
  /// "turn of 90 degrees at speed 0.02 in 0.25 s", or the components' descriptions.
  std::string Description() const;
};

/// Every component's trajectory (each a scalar Trajectory), as Simulate gives them.
struct VectorTrajectory {
  std::vector<Trajectory> components;
  int dim() const { return static_cast<int>(components.size()); }
  int agents() const { return components.front().agents(); }
  long long steps() const { return components.front().steps(); }
  double dt() const { return components.front().dt; }
  /// Zs[k] into `zs` (D values) and Z[k] into `z` (n x D, agent-major: z[(i - 1) D + c]).
  void Row(long long k, std::vector<double>& zs, std::vector<double>& z) const;
};

/// Simulate of each component.
VectorTrajectory Simulate(const VectorScenario& scenario);

/// The header `step,t,zs_x,zs_y[,zs_z],z1_x,z1_y[,z1_z],...`: agents in order, components x, y, z.
std::string VectorCsvHeader(int agents, int dim);
/// One row of that header, every double with 17 significant digits; `zs` has D values, `z`
/// n x D agent-major.
std::string VectorCsvRow(long long k, double dt, const double* zs, const double* z, int agents, int dim);
void WriteCsv(const VectorTrajectory& trajectory, std::ostream& out);

}  // namespace dsr
