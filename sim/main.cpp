// dsr-sim: the centralized reference simulator of the paper's network.
#include <fstream>
#include <iostream>

#include "dsr/cli/options.hpp"
#include "dsr/core/laplacian.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/tuning.hpp"
#include "paper.hpp"
#include "sweep_command.hpp"

namespace {

using dsr::FormatShort;

// The step response's settling steps, simulated, for the graph and horizon of `s`.
std::string SimulatedSteps(const dsr::Scenario& s, double gamma, double beta) {
  dsr::Scenario trial = s;
  trial.gains = dsr::DsrGains{gamma, beta};
  trial.profile = dsr::SourceProfile::Step(s.zd());
  const dsr::TransitionMetrics m = dsr::ComputeMetrics(dsr::Simulate(trial), s.zd());
  return m.settled ? std::to_string(m.settling_steps) : "not settled in " + std::to_string(s.steps);
}

void PrintTuning(const dsr::Scenario& s) {
  const auto eigenvalues = dsr::Eigenvalues(dsr::PinnedLaplacian(s.graph));
  const double gamma = s.gains.gamma;
  auto line = [&](const std::string& label, double g, double beta) {
    const double radius = dsr::DsrSpectralRadius(eigenvalues, g, beta);
    const auto predicted = dsr::PredictedSettlingSteps(radius);
    std::cout << "  " << label << ": gamma " << FormatShort(g) << ", beta " << FormatShort(beta)
              << ": spectral radius " << FormatShort(radius) << ", asymptotic 2% steps "
              << (predicted ? std::to_string(*predicted) : std::string("never (unstable)"))
              << ", simulated step response settles at k = "
              << (radius < 1.0 ? SimulatedSteps(s, g, beta) : std::string("-")) << "\n";
  };
  std::cout << "tuning (gamma_bar = " << FormatShort(s.gamma_bar) << "):\n";
  line("standard law", gamma, 0.0);
  line("chosen beta ", gamma, s.gains.beta);
  line("best beta   ", gamma, dsr::BestBeta(eigenvalues, gamma).beta);
  const auto heavy_ball = dsr::HeavyBallGains(eigenvalues);
  const auto nesterov = dsr::NesterovGains(eigenvalues);
  if (heavy_ball && nesterov) {
    line("heavy-ball optimum (gamma may change)", heavy_ball->gamma, heavy_ball->beta);
    line("Nesterov optimum (gamma may change) ", nesterov->gamma, nesterov->beta);
  } else {
    std::cout << "  optima with gamma free: need a symmetric K (real spectrum)\n";
  }
}

// What security/make-security.sh needs to write each agent's permissions: who it listens to.
void PrintNeighbours(const dsr::Graph& graph) {
  for (const dsr::AgentRow& row : graph.rows()) {
    std::cout << row.id << ":";
    for (const dsr::InLink& link : row.in) std::cout << " " << link.from;
    if (row.source_weight != 0.0) std::cout << " source";
    std::cout << "\n";
  }
}

int Run(int argc, char** argv) {
  dsr::cli::CommandLine cli("dsr-sim", "reference simulator of consensus with delayed self reinforcement");
  // clang-format off
  cli.own().add_options()
    ("csv", dsr::cli::po::value<std::string>(), "write the trajectory CSV (step,t,zs,z1..zn)")
    ("metrics-json", dsr::cli::po::value<std::string>(), "write the metrics as JSON")
    ("dot", dsr::cli::po::value<std::string>(), "write the network as Graphviz DOT")
    ("tune", dsr::cli::po::bool_switch(), "print the best beta (and heavy-ball gains) for this graph")
    ("paper", dsr::cli::po::bool_switch(),
        "fit the ramp time Tr the paper does not state, then print the paper's values beside ours (Markdown)")
    ("print-agents", dsr::cli::po::bool_switch(), "print the number of agents of --graph and exit")
    ("print-neighbours", dsr::cli::po::bool_switch(),
        "print one line per agent, \"I: j k ...\", its in-neighbours (\"source\" when pinned), and exit");
  // clang-format on
  dsr::DeclareSweepOptions(cli);
  if (!cli.Parse(argc, argv)) return 0;
  if (dsr::WantsSweep(cli)) return dsr::RunSweep(cli);
  if (cli.get<bool>("sweep-points")) return 0;  // no sweep: no points
  if (cli.get<bool>("paper")) {
    std::cout << dsr::PaperTable();
    return 0;
  }
  const dsr::Scenario s = cli.BuildScenario();
  if (cli.has("dot")) {
    const std::string dot = s.graph.ToDot();
    dsr::WriteFileAtomically(cli.get<std::string>("dot"), [&](std::ostream& o) { o << dot; });
  }
  if (cli.get<bool>("print-agents")) {
    std::cout << s.graph.size() << "\n";
    return 0;
  }
  if (cli.get<bool>("print-neighbours")) {
    PrintNeighbours(s.graph);
    return 0;
  }
  if (cli.get<bool>("tune")) PrintTuning(s);

  const dsr::Trajectory t = dsr::Simulate(s);
  const dsr::TransitionMetrics m = dsr::ComputeMetrics(t, s.zd());
  if (cli.has("csv"))
    dsr::WriteFileAtomically(cli.get<std::string>("csv"),
                             [&](std::ostream& o) { dsr::WriteCsv(t, o); });
  if (cli.has("metrics-json")) {
    const std::string json = dsr::MetricsJson(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, m);
    dsr::WriteFileAtomically(cli.get<std::string>("metrics-json"), [&](std::ostream& o) { o << json; });
  }
  std::cout << s.graph.name() << ": n = " << s.graph.size() << ", gamma_bar = " << FormatShort(s.gamma_bar)
            << ", gamma = " << FormatShort(s.gains.gamma) << ", beta = " << FormatShort(s.gains.beta)
            << ", " << s.profile.description() << ", " << s.steps << " steps of " << FormatShort(s.dt)
            << " s\n";
  if (m.settled)
    std::cout << "settled at k = " << m.settling_steps << " (T_s = " << FormatShort(m.settling_time)
              << " s), Delta = " << FormatShort(m.delta) << " (Zd Delta = " << FormatShort(m.delta_zd)
              << "), Delta* = " << FormatShort(m.delta_star) << "\n";
  else
    std::cout << "not settled within " << s.steps << " steps (Delta to the horizon = "
              << FormatShort(m.delta) << ")\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-sim", [&] { return Run(argc, argv); });
}
