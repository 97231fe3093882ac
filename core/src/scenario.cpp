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
  // Vector states are built by VectorScenario; a program that reaches this point
  // with them runs scalar states only, and says so rather than run one component.
  if (o.dim != 1)
    throw std::invalid_argument("--dim " + std::to_string(o.dim) +
                                ": vector states run in dsr-sim and the lockstep network, not here; this program runs --dim 1");
  if (!o.zd_components.empty())
    throw std::invalid_argument("--zd: " + std::to_string(o.zd_components.size()) +
                                " components given for --dim 1 (give one value)");
  if (o.profile == "turn") throw std::invalid_argument("--profile turn: needs --dim 2 or 3");
  Scenario s{Graph::Load(o.graph), 0.0, {}, SourceProfile::FromSpec(o.profile, o.zd, o.ramp_time),
             o.dt, o.steps, DeliveryOf(o), std::nullopt, {}};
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
  // --beta adaptive starts at the standard law: stable wherever any beta is (the check below
  // refuses the rest), and safe before anything is measured (docs/delay.md, "Adaptive beta").
  s.gains = DsrGains{gamma, o.adaptive_beta ? 0.0 : o.beta};
  if (o.adaptive_beta) {
    if (o.adaptive.window_steps < 1 || o.adaptive.window_steps > 100000)
      throw std::invalid_argument("--beta-window: expected 1..100000 steps, got " +
                                  std::to_string(o.adaptive.window_steps));
    if (o.adaptive.lead_steps < 1 || o.adaptive.lead_steps > 100000)
      throw std::invalid_argument("--beta-lead: expected 1..100000 steps, got " + std::to_string(o.adaptive.lead_steps));
    s.adaptive_beta = o.adaptive;
  }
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
  // Likewise a fixed beta: only --beta adaptive adds its rule's settings.
  if (adaptive_beta) {
    h.Add(std::uint64_t{0xada9b7a});
    h.Add(adaptive_beta->window_steps);
    h.Add(adaptive_beta->lead_steps);
  }
  for (const BetaSwitch& b : beta_schedule) {
    h.Add(b.from_step);
    h.Add(b.beta);
  }
  return h.value();
}

namespace {

using EachStep = std::function<void(long long k, double zs, const std::vector<double>& z)>;

// Steps every agent through DsrAgentLaw from the same Z[k], handing each step to `each_step`.
// inputs(i, row, k, Z[k], Zs[k], neighbour_z) fills what agent i uses of its in-neighbours at
// step k (row order) and returns the Zs it uses.
struct NoBetaChange {
  void operator()(long long, std::vector<DsrAgentLaw>&) const {}
};

template <typename Inputs, typename BeforeStep = NoBetaChange>
void StepAll(const Scenario& s, const EachStep& each_step, Inputs inputs, BeforeStep before_step = {}) {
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
    before_step(k, agents);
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

// A beta schedule (given, or chosen as the run goes by the adaptive rule) applied to every agent
// at the step it takes effect, and the staleness each agent counts for the rule.
class BetaSteering {
 public:
  BetaSteering(const Scenario& s, BetaSchedule* out) : out_(out) {
    if (s.adaptive_beta) {
      rule_.emplace(MakeAdaptiveBetaRule(s));
      counts_.resize(static_cast<size_t>(s.graph.size()));
      Reset();
    } else {
      schedule_ = s.beta_schedule;
    }
  }
  bool active() const { return rule_.has_value() || !schedule_.empty(); }
  bool counting() const { return rule_.has_value(); }
  // Agent i + 1 used an input of step `used` at update k.
  void Count(size_t i, long long k, long long used) {
    const long long stale = k - used;
    StalenessCounts& c = counts_[i].counts;
    if (stale < 0) ++c.newer;
    else if (stale >= c.cap) ++c.capped;
    else ++c.steps[static_cast<size_t>(stale)];
  }
  void operator()(long long k, std::vector<DsrAgentLaw>& agents) {
    if (rule_ && rule_->EndsWindow(k)) {
      std::vector<std::optional<StalenessSummary>> summaries(counts_.begin(), counts_.end());
      const WindowVerdict verdict = rule_->Decide(rule_->WindowOf(k) - 1, summaries);
      if (verdict.announced) schedule_.push_back(*verdict.announced);
      Reset();
    }
    while (next_ < schedule_.size() && schedule_[next_].from_step <= k) {
      for (DsrAgentLaw& agent : agents) agent.set_beta(schedule_[next_].beta);
      ++next_;
    }
  }
  void Finish(long long steps) {
    if (out_ == nullptr) return;
    *out_ = rule_ ? rule_->schedule() : schedule_;
    // The rows that take effect within the run (a switch announced near the end may not).
    while (out_->size() > 1 && out_->back().from_step > steps) out_->pop_back();
  }

 private:
  void Reset() {
    const long long window = rule_->WindowOf(next_window_start_);
    for (size_t i = 0; i < counts_.size(); ++i) {
      counts_[i] = StalenessSummary{static_cast<int>(i) + 1, window, StalenessCounts{}};
      counts_[i].counts.steps.assign(32, 0);
    }
    next_window_start_ += rule_->settings().window_steps;
  }
  BetaSchedule* out_;
  std::optional<AdaptiveBetaRule> rule_;
  BetaSchedule schedule_;  // what is applied: the given one, or the rule's switches
  size_t next_ = 0;
  std::vector<StalenessSummary> counts_;
  long long next_window_start_ = 0;
};

// What every agent has received of its in-neighbours and of the source (DelayLine).
void SimulateDelivered(const Scenario& s, const EachStep& each_step, BetaSchedule* schedule) {
  const int n = s.graph.size();
  std::vector<std::vector<DelayLine>> lanes(static_cast<size_t>(n));
  std::vector<DelayLine> source;
  source.reserve(static_cast<size_t>(n));
  for (const AgentRow& r : s.graph.rows()) {
    for (const InLink& link : r.in) lanes[static_cast<size_t>(r.id - 1)].emplace_back(s.delivery, r.id, link.from);
    source.emplace_back(s.delivery, r.id, 0);
  }
  const auto inputs = [&](size_t i, const AgentRow& row, long long k, const std::vector<double>& current, double zs,
                          std::vector<double>& neighbour_z) {
    for (size_t m = 0; m < row.in.size(); ++m) {
      DelayLine& lane = lanes[i][m];
      lane.Push(k, current[static_cast<size_t>(row.in[m].from - 1)]);
      neighbour_z.push_back(lane.At(k));
    }
    source[i].Push(k, zs);
    return source[i].At(k);
  };
  BetaSteering steering(s, schedule);
  if (!steering.active()) return StepAll(s, each_step, inputs);
  StepAll(
      s, each_step,
      [&](size_t i, const AgentRow& row, long long k, const std::vector<double>& current, double zs,
          std::vector<double>& neighbour_z) {
        const double used_zs = inputs(i, row, k, current, zs, neighbour_z);
        if (steering.counting()) {
          // As an agent counts: each neighbour's input, and the source's if it feeds the agent.
          for (const DelayLine& lane : lanes[i]) steering.Count(i, k, lane.held_step());
          if (row.source_weight != 0.0) steering.Count(i, k, source[i].held_step());
        }
        return used_zs;
      },
      std::ref(steering));
  steering.Finish(s.steps);
}

}  // namespace

int InputsPerUpdate(const AgentRow& row) {
  return static_cast<int>(row.in.size()) + (row.source_weight != 0.0 ? 1 : 0);
}

AdaptiveBetaRule MakeAdaptiveBetaRule(const Scenario& s) {
  std::vector<int> inputs;
  for (const AgentRow& row : s.graph.rows()) inputs.push_back(InputsPerUpdate(row));
  Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  std::vector<std::complex<double>> eigenvalues = Eigenvalues(k);
  return AdaptiveBetaRule(std::move(k), std::move(eigenvalues), s.gains.gamma,
                          s.adaptive_beta.value_or(AdaptiveBetaSettings{}), s.gains.beta, std::move(inputs));
}

void CheckScheduleStable(const Scenario& s, const BetaSchedule& schedule, const std::string& file) {
  const Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  const std::vector<std::complex<double>> eigenvalues = Eigenvalues(k);
  for (int delay : s.delivery.Support()) {
    const DelayedRecursion recursion(k, delay, eigenvalues);
    for (const BetaSwitch& b : schedule) {
      const double radius = recursion.SpectralRadius(s.gains.gamma, b.beta);
      if (radius < 1.0) continue;
      throw std::invalid_argument(file + ": beta " + FormatShort(b.beta) + " from step " + std::to_string(b.from_step) +
                                  " (gamma " + FormatShort(s.gains.gamma) + ", delay " + std::to_string(delay) +
                                  "): the recursion's spectral radius is " + FormatShort(radius) +
                                  " >= 1 (unstable; use --allow-unstable to run anyway)");
    }
  }
}

void Simulate(const Scenario& s, const EachStep& each_step, BetaSchedule* schedule) {
  if (!s.delivery.Immediate() || s.adaptive_beta || !s.beta_schedule.empty())
    return SimulateDelivered(s, each_step, schedule);
  StepAll(s, each_step,
          [](size_t, const AgentRow& row, long long, const std::vector<double>& current, double zs,
             std::vector<double>& neighbour_z) {
            for (const InLink& link : row.in) neighbour_z.push_back(current[static_cast<size_t>(link.from - 1)]);
            return zs;
          });
}

Trajectory Simulate(const Scenario& s, BetaSchedule* schedule) {
  Trajectory t;
  t.dt = s.dt;
  t.zs.reserve(static_cast<size_t>(s.steps + 1));
  t.z.reserve(static_cast<size_t>(s.steps + 1));
  Simulate(
      s,
      [&](long long, double zs, const std::vector<double>& z) {
        t.zs.push_back(zs);
        t.z.push_back(z);
      },
      schedule);
  return t;
}

TransitionMetrics SimulateMetrics(const Scenario& s) {
  MetricsAccumulator metrics(s.dt, s.zd());
  Simulate(s, [&](long long, double, const std::vector<double>& z) { metrics.Add(z); });
  return metrics.Result();
}

}  // namespace dsr
