#include "dsr/core/scenario.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/number_format.hpp"

namespace dsr {

Scenario Scenario::Build(const ScenarioOptions& o) {
  if (!(o.dt > 0.0) || !std::isfinite(o.dt))
    throw std::invalid_argument("--dt: must be a positive number of seconds, got " +
                                FormatShort(o.dt));
  if (o.steps < 1 || o.steps > 100000000)
    throw std::invalid_argument("--steps: must be in 1..100000000, got " + std::to_string(o.steps));
  if (!std::isfinite(o.beta) || o.beta < 0.0)
    throw std::invalid_argument("--beta: must be a finite value >= 0, got " + FormatShort(o.beta));
  Scenario s{Graph::Load(o.graph), 0.0, {}, SourceProfile::FromSpec(o.profile, o.zd, o.ramp_time),
             o.dt, o.steps};
  s.gamma_bar = GammaBar(Eigenvalues(PinnedLaplacian(s.graph)));
  const double gamma = o.gamma.value_or(s.gamma_bar / 2.0);
  if (!(gamma > 0.0) || !std::isfinite(gamma))
    throw std::invalid_argument("--gamma: must be positive, got " + FormatShort(gamma));
  if (gamma >= s.gamma_bar && !o.allow_unstable)
    throw std::invalid_argument("--gamma " + FormatShort(gamma) +
                                " is not below the stability bound gamma_bar = " +
                                FormatExact(s.gamma_bar) +
                                " of Lemma 1 (use --allow-unstable to run anyway)");
  s.gains = DsrGains{gamma, o.beta};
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
  return h.value();
}

void Simulate(const Scenario& s,
              const std::function<void(long long k, double zs, const std::vector<double>& z)>& each_step) {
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
      neighbour_z.clear();
      for (const InLink& link : agent.row().in)
        neighbour_z.push_back(current[static_cast<size_t>(link.from - 1)]);
      next[static_cast<size_t>(agent.row().id - 1)] = agent.Step(neighbour_z, zs);
    }
    current.swap(next);
    zs = s.profile.At(k + 1, s.dt);
    each_step(k + 1, zs, current);
  }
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
