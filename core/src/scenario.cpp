#include "dsr/core/scenario.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/measured_delay.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/tuning.hpp"

namespace dsr {

namespace {

// --delay-dist FILE: a list of probabilities, or a real-time run's monitor JSON, whose measured
// staleness gives the delays and a loss (measured_delay.hpp), on top of any --loss.
void LoadDelays(const std::string& path, DeliveryModel& d) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open delay distribution file");
  std::ostringstream text;
  text << file.rdbuf();
  d.delay_source = path;
  if (!LooksLikeJson(text.str())) {
    d.delay_pmf = DeliveryModel::ParseDelayDistribution(text.str(), path);
    return;
  }
  const MeasuredDelivery measured = DeliveryFromStaleness(ParseStalenessHistogram(text.str(), path), path);
  d.delay_pmf = measured.delay_pmf;
  d.loss = 1.0 - (1.0 - d.loss) * (1.0 - measured.loss);
}

DeliveryModel DeliveryOf(const ScenarioOptions& o) {
  if (o.delay_steps < 0 || o.delay_steps > DeliveryModel::kMaxDelay)
    throw std::invalid_argument("--delay-steps: expected 0.." + std::to_string(DeliveryModel::kMaxDelay) +
                                ", got " + std::to_string(o.delay_steps));
  if (!(o.loss >= 0.0 && o.loss < 1.0))
    throw std::invalid_argument("--loss: must be a probability in [0, 1), got " + FormatShort(o.loss));
  DeliveryModel d;
  d.delay_steps = o.delay_steps;
  d.loss = o.loss;
  d.seed = o.seed;
  if (!o.delay_dist.empty()) {
    if (o.delay_steps != 0)
      throw std::invalid_argument("--delay-dist: a distribution of delays replaces --delay-steps " +
                                  std::to_string(o.delay_steps) + ": give one of them");
    LoadDelays(o.delay_dist, d);
  }
  return d;
}

// "--beta 0.95 with --delay-steps 1", as the user wrote it.
std::string GainsLabel(const ScenarioOptions& o, const Scenario& s) {
  std::string label = "--beta " + FormatShort(s.gains.beta);
  if (!o.gamma) label += " (gamma " + FormatShort(s.gains.gamma) + ")";
  else label += " with --gamma " + FormatShort(s.gains.gamma);
  if (!s.delivery.delay_pmf.empty()) return label + " with --delay-dist " + s.delivery.delay_source;
  if (s.delivery.delay_steps != 0) label += " with --delay-steps " + std::to_string(s.delivery.delay_steps);
  return label;
}

// Every delay the model may give must be stable on its own (necessary, not sufficient, for a
// random delay; a loss is a longer delay and is not checked).
void CheckStable(const ScenarioOptions& o, const Scenario& s, const Eigen::MatrixXd& k,
                 const std::vector<std::complex<double>>& eigenvalues) {
  std::optional<double> largest_stable;  // over the unstable delays
  int worst_delay = -1;
  double worst_radius = 0.0;
  bool none_stable = false;
  for (int delay : s.delivery.Support()) {
    const DelayedRecursion recursion(k, delay, eigenvalues);
    const double radius = recursion.SpectralRadius(s.gains.gamma, s.gains.beta);
    if (radius < 1.0) continue;  // NaN radii fall through: refused
    if (worst_delay < 0 || radius > worst_radius) worst_delay = delay, worst_radius = radius;
    const auto stable = LargestStableBeta(recursion, s.gains.gamma, s.gains.beta);
    if (!stable) none_stable = true;
    else if (!largest_stable || *stable < *largest_stable) largest_stable = stable;
  }
  if (worst_delay < 0) return;
  const std::string at = s.delivery.delay_pmf.empty() ? "" : " at a delay of " + std::to_string(worst_delay) + " steps";
  const std::string of = "gamma " + FormatShort(s.gains.gamma) +
                         (s.delivery.delay_pmf.empty() ? " and delay " + std::to_string(s.delivery.delay_steps)
                                                       : " and every delay of " + s.delivery.delay_source);
  const std::string advice =
      none_stable ? "beta = 0 is unstable too for " + of + ": lower --gamma"
                  : "the largest stable beta for " + of + " is " + FormatShort(*largest_stable);
  throw std::invalid_argument(GainsLabel(o, s) + ": the recursion's spectral radius" + at + " is " +
                              FormatShort(worst_radius) + " >= 1 (unstable); " + advice +
                              " (use --allow-unstable to run anyway)");
}

}  // namespace

Scenario Scenario::Build(const ScenarioOptions& o,
                         const std::function<std::vector<std::complex<double>>(const Eigen::MatrixXd&)>& eigenvalues_of) {
  if (!(o.dt > 0.0) || !std::isfinite(o.dt))
    throw std::invalid_argument("--dt: must be a positive number of seconds, got " +
                                FormatShort(o.dt));
  if (o.steps < 1 || o.steps > 100000000)
    throw std::invalid_argument("--steps: must be in 1..100000000, got " + std::to_string(o.steps));
  if (!std::isfinite(o.beta) || o.beta < 0.0)
    throw std::invalid_argument("--beta: must be a finite value >= 0, got " + FormatShort(o.beta));
  // Vector states are simulated by dsr-sim (VectorScenario); a program that reaches this point
  // with them runs scalar states only, and says so rather than run one component.
  if (o.dim != 1)
    throw std::invalid_argument("--dim " + std::to_string(o.dim) +
                                ": vector states are simulated by dsr-sim only; this program runs --dim 1");
  if (!o.zd_components.empty())
    throw std::invalid_argument("--zd: " + std::to_string(o.zd_components.size()) +
                                " components given for --dim 1 (give one value)");
  if (o.profile == "turn") throw std::invalid_argument("--profile turn: needs --dim 2 or 3");
  Scenario s{Graph::Load(o.graph), 0.0, {}, SourceProfile::FromSpec(o.profile, o.zd, o.ramp_time),
             o.dt, o.steps, DeliveryOf(o)};
  const Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  const std::vector<std::complex<double>> eigenvalues = eigenvalues_of(k);
  s.gamma_bar = GammaBar(eigenvalues);
  const double gamma = o.gamma.value_or(s.gamma_bar / 2.0);
  if (!(gamma > 0.0) || !std::isfinite(gamma))
    throw std::invalid_argument("--gamma: must be positive, got " + FormatShort(gamma));
  if (gamma >= s.gamma_bar && !o.allow_unstable)
    throw std::invalid_argument("--gamma " + FormatShort(gamma) +
                                " is not below the stability bound gamma_bar = " +
                                FormatExact(s.gamma_bar) +
                                " of Lemma 1 (use --allow-unstable to run anyway)");
  s.gains = DsrGains{gamma, o.beta};
  if (!o.allow_unstable) CheckStable(o, s, k, eigenvalues);
  return s;
}

namespace {

// FNV-1a over the bytes of each value, in a fixed order.
class Fnv1a {
 public:
  template <typename T>
  void Add(const T& value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (unsigned char byte : bytes) hash_ = (hash_ ^ byte) * 1099511628211ull;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

}  // namespace

std::uint64_t Scenario::Fingerprint() const {
  Fnv1a h;
  h.Add(graph.size());
  for (const AgentRow& r : graph.rows()) {
    h.Add(r.id);
    h.Add(r.source_weight);
    h.Add(r.in.size());
    for (const InLink& link : r.in) {
      h.Add(link.from);
      h.Add(link.weight);
    }
  }
  for (double z0 : graph.initial()) h.Add(z0);
  h.Add(gains.gamma);
  h.Add(gains.beta);
  h.Add(dt);
  h.Add(steps);
  for (long long k = 0; k <= steps; ++k) h.Add(profile.At(k, dt));
  // An immediate delivery adds nothing: the fingerprint of a run without delays is unchanged.
  if (!delivery.Immediate()) {
    h.Add(delivery.delay_steps);
    h.Add(delivery.delay_pmf.size());
    for (double p : delivery.delay_pmf) h.Add(p);
    h.Add(delivery.loss);
    h.Add(delivery.seed);
  }
  return h.value();
}

namespace {

using EachStep = std::function<void(long long k, double zs, const std::vector<double>& z)>;

// Steps every agent through DsrAgentLaw from the same Z[k], handing each step to `each_step`.
// inputs(i, row, k, Z[k], Zs[k], neighbour_z) fills what agent i uses of its in-neighbours at
// step k (row order) and returns the Zs it uses.
template <typename Inputs>
void StepAll(const Scenario& s, const EachStep& each_step, Inputs inputs) {
  const int n = s.graph.size();
  std::vector<DsrAgentLaw> agents;
  agents.reserve(static_cast<size_t>(n));
  for (const AgentRow& r : s.graph.rows())
    agents.emplace_back(r, s.gains, s.graph.initial()[static_cast<size_t>(r.id - 1)]);
  std::vector<double> current = s.graph.initial();
  std::vector<double> next(static_cast<size_t>(n));
  double zs = s.profile.At(0, s.dt);
  each_step(0, zs, current);
  std::vector<double> neighbour_z;
  for (long long k = 0; k < s.steps; ++k) {
    for (DsrAgentLaw& agent : agents) {
      const auto i = static_cast<size_t>(agent.row().id - 1);
      neighbour_z.clear();
      const double used_zs = inputs(i, agent.row(), k, current, zs, neighbour_z);
      next[i] = agent.Step(neighbour_z, used_zs);
    }
    current.swap(next);
    zs = s.profile.At(k + 1, s.dt);
    each_step(k + 1, zs, current);
  }
}

// What every agent has received of its in-neighbours and of the source (DelayLine).
void SimulateDelivered(const Scenario& s, const EachStep& each_step) {
  const int n = s.graph.size();
  std::vector<std::vector<DelayLine>> lanes(static_cast<size_t>(n));
  std::vector<DelayLine> source;
  source.reserve(static_cast<size_t>(n));
  for (const AgentRow& r : s.graph.rows()) {
    for (const InLink& link : r.in) lanes[static_cast<size_t>(r.id - 1)].emplace_back(s.delivery, r.id, link.from);
    source.emplace_back(s.delivery, r.id, 0);
  }
  StepAll(s, each_step,
          [&](size_t i, const AgentRow& row, long long k, const std::vector<double>& current, double zs,
              std::vector<double>& neighbour_z) {
            for (size_t m = 0; m < row.in.size(); ++m) {
              DelayLine& lane = lanes[i][m];
              lane.Push(k, current[static_cast<size_t>(row.in[m].from - 1)]);
              neighbour_z.push_back(lane.At(k));
            }
            source[i].Push(k, zs);
            return source[i].At(k);
          });
}

}  // namespace

void Simulate(const Scenario& s, const EachStep& each_step) {
  if (!s.delivery.Immediate()) return SimulateDelivered(s, each_step);
  StepAll(s, each_step,
          [](size_t, const AgentRow& row, long long, const std::vector<double>& current, double zs,
             std::vector<double>& neighbour_z) {
            for (const InLink& link : row.in) neighbour_z.push_back(current[static_cast<size_t>(link.from - 1)]);
            return zs;
          });
}

Trajectory Simulate(const Scenario& s) {
  Trajectory t;
  t.dt = s.dt;
  t.zs.reserve(static_cast<size_t>(s.steps + 1));
  t.z.reserve(static_cast<size_t>(s.steps + 1));
  Simulate(s, [&](long long, double zs, const std::vector<double>& z) {
    t.zs.push_back(zs);
    t.z.push_back(z);
  });
  return t;
}

TransitionMetrics SimulateMetrics(const Scenario& s) {
  MetricsAccumulator metrics(s.dt, s.zd());
  Simulate(s, [&](long long, double, const std::vector<double>& z) { metrics.Add(z); });
  return metrics.Result();
}

}  // namespace dsr
