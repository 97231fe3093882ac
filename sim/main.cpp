// dsr-sim: the centralized reference simulator of the paper's network.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <utility>

#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/core/laplacian.hpp"
#include "dsr/core/adaptive_beta.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/swarm_metrics.hpp"
#include "dsr/core/vector_scenario.hpp"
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

// The radius of the recursion the scenario runs: D steps late, or for a distribution of delays
// at its expected delay, rounded (the tuning's stand-in: docs/delay.md).
int TuningDelay(const dsr::DeliveryModel& delivery) {
  return static_cast<int>(std::lround(delivery.MeanDelay()));
}

std::string DeliveryLabel(const dsr::DeliveryModel& d) {
  std::string label = d.delay_pmf.empty()
                          ? "neighbours' states and Zs " + std::to_string(d.delay_steps) + " steps late"
                          : "delays drawn from " + d.delay_source + " (mean " + FormatShort(d.MeanDelay()) +
                                " steps; radii at " + std::to_string(TuningDelay(d)) + " steps)";
  if (d.loss > 0.0) label += ", " + FormatShort(100.0 * d.loss) + "% of samples lost (simulated only)";
  return label;
}

// The beta on a 0.01 grid whose step response, simulated under the scenario's deliveries,
// settles first: the answer for random delays and losses, which no single radius describes.
std::pair<double, std::string> BestSimulatedBeta(const dsr::Scenario& s) {
  double best_beta = 0.0;
  long long best = -1;
  for (int i = 0; i < 100; ++i) {
    dsr::Scenario trial = s;
    trial.gains.beta = i / 100.0;
    trial.profile = dsr::SourceProfile::Step(s.zd());
    const dsr::TransitionMetrics m = dsr::ComputeMetrics(dsr::Simulate(trial), s.zd());
    if (m.settled && (best < 0 || m.settling_steps < best)) best = m.settling_steps, best_beta = i / 100.0;
  }
  return {best_beta, best < 0 ? "none settles in " + std::to_string(s.steps) : std::to_string(best)};
}

void PrintTuning(const dsr::Scenario& s) {
  const Eigen::MatrixXd k = dsr::PinnedLaplacian(s.graph);
  const auto eigenvalues = dsr::Eigenvalues(k);
  const double gamma = s.gains.gamma;
  const bool delayed = !s.delivery.Immediate();
  const dsr::DelayedRecursion recursion(k, TuningDelay(s.delivery), eigenvalues);
  const dsr::DelayedRecursion undelayed(k, 0, eigenvalues);
  auto line = [&](const std::string& label, double g, double beta) {
    const double radius = recursion.SpectralRadius(g, beta);
    const auto predicted = dsr::PredictedSettlingSteps(radius);
    std::cout << "  " << label << ": gamma " << FormatShort(g) << ", beta " << FormatShort(beta)
              << ": spectral radius " << FormatShort(radius) << ", asymptotic 2% steps "
              << (predicted ? std::to_string(*predicted) : std::string("never (unstable)"))
              << ", simulated step response settles at k = "
              << (radius < 1.0 || !s.delivery.Fixed() ? SimulatedSteps(s, g, beta) : std::string("-")) << "\n";
  };
  std::cout << "tuning (gamma_bar = " << FormatShort(s.gamma_bar)
            << (delayed ? "; " + DeliveryLabel(s.delivery) : std::string()) << "):\n";
  line("standard law", gamma, 0.0);
  line("chosen beta ", gamma, s.gains.beta);
  // Without delay the finer per-mode search of before, so its answer is unchanged.
  line("best beta   ", gamma,
       recursion.delay() == 0 ? dsr::BestBeta(eigenvalues, gamma).beta : dsr::BestDelayedBeta(recursion, gamma).beta);
  if (delayed) {
    const dsr::GainTuning free = dsr::BestDelayedGains(recursion, s.gamma_bar);
    line("best gains with the delay (gamma may change)", free.gamma, free.beta);
    const double beta0 = dsr::BestBeta(eigenvalues, gamma).beta;
    line("undelayed best beta (spectral radius " + FormatShort(undelayed.SpectralRadius(gamma, beta0)) +
             " without delay)",
         gamma, beta0);
    if (!s.delivery.Fixed()) {
      const auto [beta, steps] = BestSimulatedBeta(s);
      std::cout << "  best simulated beta (0.01 grid, these deliveries, --seed " << s.delivery.seed << "): beta "
                << FormatShort(beta) << " settles at k = " << steps << "\n";
    }
    return;
  }
  const auto heavy_ball = dsr::HeavyBallGains(eigenvalues);
  const auto nesterov = dsr::NesterovGains(eigenvalues);
  if (heavy_ball && nesterov) {
    line("heavy-ball optimum (gamma may change)", heavy_ball->gamma, heavy_ball->beta);
    line("Nesterov optimum (gamma may change) ", nesterov->gamma, nesterov->beta);
  } else {
    std::cout << "  optima with gamma free: need a symmetric K (real spectrum)\n";
  }
}

// "beta adaptive (window W, lead L): 0 from step 0, 0.529 from step 40" (or "beta schedule F").
std::string ScheduleLine(const dsr::Scenario& s, const dsr::BetaSchedule& schedule) {
  std::string line = s.adaptive_beta ? "beta adaptive (window " + std::to_string(s.adaptive_beta->window_steps) +
                                           ", lead " + std::to_string(s.adaptive_beta->lead_steps) + "):"
                                     : std::string("beta schedule:");
  const size_t shown = 8;
  for (size_t i = 0; i < schedule.size() && i < shown; ++i)
    line += std::string(i == 0 ? " " : ", ") + FormatShort(schedule[i].beta) + " from step " +
            std::to_string(schedule[i].from_step);
  if (schedule.size() > shown) line += ", ... (" + std::to_string(schedule.size()) + " rows)";
  return line;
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

// The metrics of a vector run, one line each: settling (vector, then per component), heading, formation.
void PrintSwarmSummary(const dsr::VectorScenario& v, const dsr::SwarmMetrics& m) {
  const dsr::Scenario& s = v.shared();
  std::cout << s.graph.name() << ": n = " << s.graph.size() << ", dim = " << v.dim()
            << ", gamma_bar = " << FormatShort(s.gamma_bar) << ", gamma = " << FormatShort(s.gains.gamma)
            << ", beta = " << FormatShort(s.gains.beta) << ", " << v.Description() << ", " << s.steps
            << " steps of " << FormatShort(s.dt) << " s"
            << (s.delivery.Immediate() ? std::string() : "; " + DeliveryLabel(s.delivery)) << "\n";
  auto settling = [&](const dsr::SwarmSettling& settled) {
    return settled.settled ? "k = " + std::to_string(settled.settling_steps) : std::string("not settled");
  };
  std::cout << "vector settled (|Z_i - Zd| within 2% of |Zd|): " << settling(m.vector);
  if (m.vector.settled) std::cout << " (T_s = " << FormatShort(m.settling_time) << " s)";
  for (int c = 0; c < v.dim(); ++c)
    std::cout << "; " << dsr::ComponentName(c) << " " << settling(m.component[static_cast<size_t>(c)]);
  std::cout << "\n";
  std::cout << "heading lag (every agent within 2 degrees of the source from the profile's end, k = "
            << m.profile_end_step << "): "
            << (m.aligned ? std::to_string(m.heading_lag_steps) + " steps (" + FormatShort(m.heading_lag_time) + " s)"
                          : std::string("not aligned within the horizon"))
            << "\n";
  double low = m.turn_radius.front(), high = low;
  for (double r : m.turn_radius) low = std::min(low, r), high = std::max(high, r);
  std::cout << "turn radius: source " << FormatShort(m.source_turn_radius) << ", agents " << FormatShort(low)
            << " .. " << FormatShort(high) << "; formation distortion: max " << FormatShort(m.formation_distortion_max)
            << ", mean " << FormatShort(m.formation_distortion_mean) << "\n";
}

// --dot FILE is written; --print-agents, --print-neighbours and --print-dim print and end the
// run (true): what launch/run.sh asks of the network before it starts any process.
bool PrintedTheNetwork(const dsr::cli::SimOptions& options, const dsr::Graph& graph, int dim) {
  if (options.dot) {
    const std::string dot = graph.ToDot();
    dsr::WriteFileAtomically(*options.dot, [&](std::ostream& o) { o << dot; });
  }
  if (options.print_agents) {
    std::cout << graph.size() << "\n";
    return true;
  }
  if (options.print_neighbours) {
    PrintNeighbours(graph);
    return true;
  }
  if (options.print_dim) {
    std::cout << dim << "\n";
    return true;
  }
  return false;
}

// --swarm-from FILE: the rows of a vector CSV (the contract's header for `agents` and `dim`,
// steps 0, 1, ... in order, at most `steps`), each handed to `add` as Zs's D values and the
// agents' n x D agent-major. A distributed run's values are written with 17 significant digits,
// so they read back to the same doubles.
void ForEachVectorRow(const std::string& path, int agents, int dim, long long steps,
                      const std::function<void(long long, const double*, const double*)>& add) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--swarm-from " + path + ": cannot read it");
  std::string line;
  const std::string header = dsr::VectorCsvHeader(agents, dim);
  if (!std::getline(in, line) || line != header)
    throw std::invalid_argument("--swarm-from " + path + ":1: expected the header of --dim " + std::to_string(dim) +
                                " on " + std::to_string(agents) + " agents (" + header.substr(0, 24) + "...)");
  const auto width = static_cast<size_t>(dim);
  std::vector<double> cells(2 + width * static_cast<size_t>(agents + 1));
  long long k = 0;
  for (long long number = 2; std::getline(in, line); ++number, ++k) {
    const std::string where = "--swarm-from " + path + ":" + std::to_string(number) + ": ";
    if (k > steps) throw std::invalid_argument(where + "more rows than --steps " + std::to_string(steps));
    const char* at = line.c_str();
    for (size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      cells[c] = std::strtod(at, &end);
      const char expected = c + 1 == cells.size() ? '\0' : ',';
      if (end == at || *end != expected)
        throw std::invalid_argument(where + "expected " + std::to_string(cells.size()) + " numbers");
      at = end + 1;
    }
    if (cells[0] != static_cast<double>(k)) throw std::invalid_argument(where + "expected step " + std::to_string(k));
    add(k, cells.data() + 2, cells.data() + 2 + width);
  }
  if (k == 0) throw std::invalid_argument("--swarm-from " + path + ": no rows");
}

// --dim 2 or 3: every component through the scalar law (dsr/core/vector_scenario.hpp).
int RunVector(const dsr::cli::CommandLine& cli, const dsr::cli::SimOptions& options) {
  if (options.tune)
    throw std::invalid_argument("--tune: tunes the scalar law, --dim 1 (the same law runs per component)");
  if (options.paper) throw std::invalid_argument("--paper: the paper's values are of --dim 1");
  if (options.beta_schedule || options.write_beta_schedule)
    throw std::invalid_argument("--beta-schedule, --write-beta-schedule: schedules of --beta adaptive, which runs --dim 1 only");
  if (options.sweep.wanted()) {
    // A point's swarm metrics per row; the figure of a vector sweep is launch/swarm-sweep.sh's.
    if (options.sweep.plot)
      throw std::invalid_argument("--sweep-plot: draws settling steps and Delta* of --dim 1 (a --dim " +
                                  std::to_string(cli.scenario().dim) + " sweep: its CSV)");
    if (options.swarm_csv || options.swarm_from || options.csv)
      throw std::invalid_argument("--sweep: a sweep writes its table (--sweep-csv), not a run's --csv, --swarm-csv or --swarm-from");
    return dsr::RunSweep(cli.scenario(), options.sweep);
  }
  if (options.sweep.points) return 0;  // no sweep: no points
  const dsr::VectorScenario v = cli.BuildVectorScenario();
  const dsr::Scenario& s = v.shared();
  if (PrintedTheNetwork(options, s.graph, v.dim())) return 0;
  dsr::SwarmMetricsAccumulator accumulator(s.graph, v.dim(), s.dt, v.Zd(), v.ProfileEndStep());
  std::string swarm_rows;
  if (options.swarm_csv) swarm_rows = accumulator.SwarmCsvHeader() + "\n";
  const auto add = [&](long long k, const double* zs, const double* z) {
    accumulator.Add(zs, z);
    if (options.swarm_csv) swarm_rows += accumulator.SwarmCsvRow(k) + "\n";
  };
  if (options.swarm_from) {
    if (options.csv) throw std::invalid_argument("--csv: with --swarm-from, the trajectory is that file's");
    ForEachVectorRow(*options.swarm_from, s.graph.size(), v.dim(), s.steps, add);
  } else {
    const dsr::VectorTrajectory t = dsr::Simulate(v);
    std::vector<double> zs, z;
    for (long long k = 0; k <= t.steps(); ++k) {
      t.Row(k, zs, z);
      add(k, zs.data(), z.data());
    }
    if (options.csv) dsr::WriteFileAtomically(*options.csv, [&](std::ostream& o) { dsr::WriteCsv(t, o); });
  }
  const dsr::SwarmMetrics m = accumulator.Result();
  if (options.swarm_csv) dsr::WriteFileAtomically(*options.swarm_csv, [&](std::ostream& o) { o << swarm_rows; });
  if (options.metrics_json) {
    const std::string json = dsr::SwarmMetricsJson(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, m);
    dsr::WriteFileAtomically(*options.metrics_json, [&](std::ostream& o) { o << json; });
  }
  PrintSwarmSummary(v, m);
  return 0;
}

int Run(int argc, char** argv) {
  dsr::cli::CommandLine cli("dsr-sim", "reference simulator of consensus with delayed self reinforcement");
  const dsr::cli::SimOptionTable& table = dsr::cli::SimOptionRows();
  table.Declare(cli);
  if (!cli.Parse(argc, argv)) return 0;
  const dsr::cli::SimOptions options = table.From(cli);
  if (cli.scenario().dim != 1) return RunVector(cli, options);
  if (options.swarm_csv) throw std::invalid_argument("--swarm-csv: the swarm's headings and positions need --dim 2 or 3");
  if (options.swarm_from) throw std::invalid_argument("--swarm-from: the swarm's headings and positions need --dim 2 or 3");
  if (options.sweep.wanted()) return dsr::RunSweep(cli.scenario(), options.sweep);
  if (options.sweep.points) return 0;  // no sweep: no points
  if (options.paper) {
    std::cout << dsr::PaperTable();
    return 0;
  }
  dsr::ScenarioOptions scenario = cli.scenario();
  dsr::BetaSchedule replayed;
  if (options.beta_schedule) {
    if (scenario.adaptive_beta)
      throw std::invalid_argument("--beta-schedule: replays a schedule in place of --beta adaptive: give one of them");
    replayed = dsr::LoadBetaSchedule(*options.beta_schedule);
    // A schedule from step 0 replaces --beta altogether (its check included).
    if (replayed.front().from_step == 0) scenario.beta = replayed.front().beta;
  }
  dsr::Scenario s = cli.BuildScenario(scenario);
  if (options.beta_schedule) {
    if (!scenario.allow_unstable) dsr::CheckScheduleStable(s, replayed, *options.beta_schedule);
    s.beta_schedule = std::move(replayed);
  }
  if (PrintedTheNetwork(options, s.graph, 1)) return 0;
  if (options.tune) PrintTuning(s);

  dsr::BetaSchedule schedule;
  const dsr::Trajectory t = dsr::Simulate(s, &schedule);
  const dsr::TransitionMetrics m = dsr::ComputeMetrics(t, s.zd());
  if (options.csv) dsr::WriteFileAtomically(*options.csv, [&](std::ostream& o) { dsr::WriteCsv(t, o); });
  if (options.metrics_json) {
    // A steered beta adds its schedule; a fixed one leaves the JSON as it was.
    std::vector<dsr::JsonExtra> extra;
    if (!schedule.empty()) {
      extra.push_back({"beta_mode", s.adaptive_beta ? "\"adaptive\"" : "\"schedule\""});
      extra.push_back({"beta_schedule", dsr::BetaScheduleJson(schedule)});
    }
    const std::string json = dsr::MetricsJson(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, m, extra);
    dsr::WriteFileAtomically(*options.metrics_json, [&](std::ostream& o) { o << json; });
  }
  if (options.write_beta_schedule) {
    if (schedule.empty()) schedule.push_back(dsr::BetaSwitch{0, s.gains.beta});
    dsr::WriteFileAtomically(*options.write_beta_schedule,
                             [&](std::ostream& o) { dsr::WriteBetaScheduleCsv(schedule, o); });
  }
  std::cout << s.graph.name() << ": n = " << s.graph.size() << ", gamma_bar = " << FormatShort(s.gamma_bar)
            << ", gamma = " << FormatShort(s.gains.gamma) << ", beta = " << FormatShort(s.gains.beta)
            << ", " << s.profile.description() << ", " << s.steps << " steps of " << FormatShort(s.dt)
            << " s" << (s.delivery.Immediate() ? std::string() : "; " + DeliveryLabel(s.delivery)) << "\n";
  if (!schedule.empty()) std::cout << ScheduleLine(s, schedule) << "\n";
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
