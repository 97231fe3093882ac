#include "reference.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/number_format.hpp"

namespace dsr::test {

const char* const kDirectedGraphText = R"(agents 5
source 1 0.8
edge 2 1 1.5
edge 3 2 0.7
edge 1 3 1.2
edge 4 3 2.0
edge 5 4 0.9
edge 4 5 0.4
edge 5 1 0.3
initial 1 0.01
initial 2 -0.02
initial 3 0.015
initial 4 0.03
initial 5 -0.005
)";

const char* const kCycleGraphText = R"(agents 3
source 1 0.8
edge 2 1 1.5
edge 3 2 0.7
edge 1 3 1.2
)";

Graph DirectedGraph() { return Graph::Parse(kDirectedGraphText, "directed.graph"); }
Graph CycleGraph() { return Graph::Parse(kCycleGraphText, "cycle.graph"); }

Graph RandomReachableGraph(unsigned seed, int n) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> weight(0.2, 2.0);
  std::uniform_real_distribution<double> initial(-0.05, 0.05);
  std::vector<int> id(static_cast<size_t>(n));  // id[position] in the spanning tree order
  std::iota(id.begin(), id.end(), 1);
  std::shuffle(id.begin(), id.end(), random);

  std::ostringstream text;
  text << "agents " << n << "\nsource " << id[0] << ' ' << FormatExact(weight(random)) << '\n';
  std::set<std::pair<int, int>> edges;  // (listener, listened to)
  auto add_edge = [&](int to, int from) {
    if (to == from || !edges.emplace(to, from).second) return;
    text << "edge " << to << ' ' << from << ' ' << FormatExact(weight(random)) << '\n';
  };
  for (int position = 1; position < n; ++position) {
    std::uniform_int_distribution<int> earlier(0, position - 1);
    add_edge(id[static_cast<size_t>(position)], id[static_cast<size_t>(earlier(random))]);
  }
  std::uniform_int_distribution<int> any(1, n);
  for (int extra = 0; extra < 2 * n; ++extra) add_edge(any(random), any(random));
  for (int agent = 1; agent <= n; ++agent)
    text << "initial " << agent << ' ' << FormatExact(initial(random)) << '\n';
  return Graph::Parse(text.str(), "random.graph");
}

Scenario MakeScenario(const Graph& graph, double gamma, double beta, const SourceProfile& profile,
                      long long steps, double dt) {
  const double gamma_bar = GammaBar(Eigenvalues(PinnedLaplacian(graph)));
  return Scenario{graph, gamma_bar, DsrGains{gamma, beta}, profile, dt, steps, DeliveryModel{}, std::nullopt, {}};
}

Scenario MakeScenarioAtFraction(const Graph& graph, double fraction, double beta,
                                const SourceProfile& profile, long long steps) {
  Scenario s = MakeScenario(graph, 0.0, beta, profile, steps);
  s.gains.gamma = fraction * s.gamma_bar;
  return s;
}

namespace {

Eigen::VectorXd InitialState(const Graph& graph) {
  const std::vector<double>& z0 = graph.initial();
  return Eigen::Map<const Eigen::VectorXd>(z0.data(), static_cast<Eigen::Index>(z0.size()));
}

}  // namespace

std::vector<Eigen::VectorXd> StandardLawReference(const Scenario& s) {
  const Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  const Eigen::VectorXd b = SourceVector(s.graph);
  const double gamma = s.gains.gamma;
  std::vector<Eigen::VectorXd> z{InitialState(s.graph)};
  for (long long step = 0; step < s.steps; ++step) {
    const Eigen::VectorXd& current = z.back();
    z.push_back(current - gamma * k * current + gamma * b * s.profile.At(step, s.dt));
  }
  return z;
}

std::vector<Eigen::VectorXd> DsrReference(const Scenario& s) {
  const Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  const Eigen::VectorXd b = SourceVector(s.graph);
  const double gamma = s.gains.gamma, beta = s.gains.beta;
  std::vector<Eigen::VectorXd> z{InitialState(s.graph)};
  Eigen::VectorXd previous = z.back();  // Z[-1] = Z[0]
  for (long long step = 0; step < s.steps; ++step) {
    const Eigen::VectorXd current = z.back();
    const Eigen::VectorXd reinforcement = beta * (current - previous);
    z.push_back(current - gamma * k * (current + reinforcement) + reinforcement +
                gamma * b * s.profile.At(step, s.dt));
    previous = current;
  }
  return z;
}

::testing::AssertionResult MatchesReference(const Trajectory& t,
                                            const std::vector<Eigen::VectorXd>& reference,
                                            double relative) {
  if (t.z.size() != reference.size())
    return ::testing::AssertionFailure()
           << "trajectory has " << t.z.size() << " rows, reference " << reference.size();
  double worst = 0.0;
  for (size_t k = 0; k < reference.size(); ++k) {
    const Eigen::VectorXd& expected = reference[k];
    if (t.z[k].size() != static_cast<size_t>(expected.size()))
      return ::testing::AssertionFailure() << "row " << k << " has " << t.z[k].size() << " agents";
    const Eigen::VectorXd actual = Eigen::Map<const Eigen::VectorXd>(t.z[k].data(), expected.size());
    const double difference = (actual - expected).lpNorm<Eigen::Infinity>();
    const double scale = expected.lpNorm<Eigen::Infinity>();
    if (difference > relative * scale)
      return ::testing::AssertionFailure()
             << "step " << k << ": max |Z_sim - Z_ref| = " << difference << " > " << relative
             << " * " << scale << "\n  sim: " << actual.transpose()
             << "\n  ref: " << expected.transpose();
    if (scale > 0.0) worst = std::max(worst, difference / scale);
  }
  return ::testing::AssertionSuccess() << "worst relative difference " << worst;
}

double ErrorNorm(const std::vector<double>& z, double zd) {
  double sum = 0.0;
  for (double zi : z) sum += (zi - zd) * (zi - zd);
  return std::sqrt(sum);
}

}  // namespace dsr::test
