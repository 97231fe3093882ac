#include "dsr/core/vector_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

const char* ComponentName(int component) {
  static const char* const kNames[] = {"x", "y", "z"};
  if (component < 0 || component >= kMaxDim) throw std::logic_error("ComponentName: out of 0..2");
  return kNames[component];
}

namespace {

std::string ComponentUsage(int dim) { return dim == 2 ? "X,Y" : "X,Y,Z"; }

double Norm(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return std::sqrt(sum);
}

// The components of --zd a profile of `dim` components takes, checked.
std::vector<double> ZdComponents(const ScenarioOptions& o, bool turn, bool table) {
  const int dim = o.dim;
  const std::vector<double> zd = o.zd_components.empty() ? std::vector<double>{o.zd} : o.zd_components;
  const bool one = zd.size() == 1;
  if (zd.size() != static_cast<size_t>(dim) && !(one && (turn || table)))
    throw std::invalid_argument("--zd: --dim " + std::to_string(dim) + " needs " + std::to_string(dim) +
                                " components " + ComponentUsage(dim) + (turn ? " (or one speed)" : "") + ", got " +
                                std::to_string(zd.size()));
  for (double z : zd)
    if (!std::isfinite(z)) throw std::invalid_argument("--zd: components must be finite, got " + FormatShort(z));
  if (!table && Norm(zd) == 0.0)
    throw std::invalid_argument(std::string("--zd: ") + (turn ? "a turn needs a non-zero speed |zd|" : "|zd| must be non-zero"));
  return zd;
}

}  // namespace

VectorScenario VectorScenario::Build(
    const ScenarioOptions& o,
    const std::function<std::vector<std::complex<double>>(const Eigen::MatrixXd&)>& eigenvalues_of) {
  if (o.dim < 2 || o.dim > kMaxDim)
    throw std::invalid_argument("--dim: expected 1.." + std::to_string(kMaxDim) + ", got " + std::to_string(o.dim));
  const int dim = o.dim;
  // One schedule steers one law; the per-component laws would need the rule's staleness per
  // component, which a vector sample's components share: not built.
  if (o.adaptive_beta) throw std::invalid_argument("--beta adaptive: runs --dim 1 only");
  const bool turn = o.profile == "turn";
  const bool table = o.profile.rfind("csv:", 0) == 0 && o.profile.size() > 4;
  if (!turn && !table && o.profile != "step" && o.profile != "ramp")
    throw std::invalid_argument("--profile: unknown profile '" + o.profile + "' (expected step, ramp, turn or csv:FILE)");
  const std::vector<double> zd = ZdComponents(o, turn, table);

  std::vector<SourceProfile> profiles;
  if (table) {
    profiles = SourceProfile::LoadCsvColumns(o.profile.substr(4), dim);
  } else {
    for (int c = 0; c < dim; ++c) {
      // A turn may be given one speed (zd has one value then): only step and ramp read zd[c].
      if (turn) {
        profiles.push_back(SourceProfile::TurnComponent(Norm(zd), o.turn_angle, o.ramp_time, c));
        continue;
      }
      const double zd_c = zd.at(static_cast<size_t>(c));
      if (o.profile == "ramp") profiles.push_back(SourceProfile::Ramp(zd_c, o.ramp_time));
      else profiles.push_back(SourceProfile::Step(zd_c));
    }
  }

  // Everything but the profile is the scalar scenario's: validated, the stability checked, once.
  ScenarioOptions scalar = o;
  scalar.dim = 1;
  scalar.zd_components.clear();
  scalar.profile = "step";
  scalar.zd = 1.0;  // replaced below by each component's own profile
  const Scenario shared = Scenario::Build(scalar, eigenvalues_of);

  VectorScenario v;
  v.turn = turn;
  for (int c = 0; c < dim; ++c) {
    Scenario component = shared;
    component.profile = profiles[static_cast<size_t>(c)];
    // The turning flock is already moving together: every agent starts at the source's velocity.
    if (turn)
      component.graph = shared.graph.WithInitialStates(
          std::vector<double>(static_cast<size_t>(shared.graph.size()), component.profile.At(0, shared.dt)));
    v.components.push_back(std::move(component));
  }
  return v;
}

std::vector<double> VectorScenario::Zd() const {
  std::vector<double> zd;
  for (const Scenario& c : components) zd.push_back(c.zd());
  return zd;
}

long long VectorScenario::ProfileEndStep() const {
  long long end = 0;
  for (const Scenario& c : components) end = std::max(end, c.profile.EndStep(c.dt));
  return end;
}

std::string VectorScenario::Description() const {
  std::string text;
  for (int c = 0; c < dim(); ++c)
    text += std::string(c == 0 ? "" : "; ") + ComponentName(c) + ": " + components[static_cast<size_t>(c)].profile.description();
  return text;
}

void VectorTrajectory::Row(long long k, std::vector<double>& zs, std::vector<double>& z) const {
  const int d = dim(), n = agents();
  const auto row = static_cast<size_t>(k);
  zs.resize(static_cast<size_t>(d));
  z.resize(static_cast<size_t>(n) * static_cast<size_t>(d));
  for (int c = 0; c < d; ++c) {
    const Trajectory& t = components[static_cast<size_t>(c)];
    zs[static_cast<size_t>(c)] = t.zs[row];
    for (int i = 0; i < n; ++i) z[static_cast<size_t>(i * d + c)] = t.z[row][static_cast<size_t>(i)];
  }
}

VectorTrajectory Simulate(const VectorScenario& scenario) {
  VectorTrajectory t;
  for (const Scenario& c : scenario.components) t.components.push_back(Simulate(c));
  return t;
}

std::string VectorCsvHeader(int agents, int dim) {
  std::string header = "step,t";
  for (int c = 0; c < dim; ++c) header += std::string(",zs_") + ComponentName(c);
  for (int i = 1; i <= agents; ++i)
    for (int c = 0; c < dim; ++c) header += ",z" + std::to_string(i) + "_" + ComponentName(c);
  return header;
}

std::string VectorCsvRow(long long k, double dt, const double* zs, const double* z, int agents, int dim) {
  std::string row = std::to_string(k);
  row += ',';
  AppendExact(row, static_cast<double>(k) * dt);
  for (int c = 0; c < dim; ++c) {
    row += ',';
    AppendExact(row, zs[c]);
  }
  for (int j = 0; j < agents * dim; ++j) {
    row += ',';
    AppendExact(row, z[j]);
  }
  return row;
}

void WriteCsv(const VectorTrajectory& t, std::ostream& out) {
  const int n = t.agents(), d = t.dim();
  out << VectorCsvHeader(n, d) << '\n';
  std::vector<double> zs, z;
  for (long long k = 0; k <= t.steps(); ++k) {
    t.Row(k, zs, z);
    out << VectorCsvRow(k, t.dt(), zs.data(), z.data(), n, d) << '\n';
  }
}

}  // namespace dsr
