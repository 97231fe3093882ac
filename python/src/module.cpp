// dsr_consensus._core: the core library and the command line's checks, seen from Python.
// Every option goes through dsr::cli::CommandLine exactly as dsr-sim parses it, so the
// defaults, the checks and the one-line messages are dsr-sim's; nothing here re-implements the law.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/core/laplacian.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/tuning.hpp"
#include "dsr/sweep/sweep.hpp"

namespace py = pybind11;

namespace {

// argv for Boost, from the Python side's list of "--name", "value" strings.
class Argv {
 public:
  explicit Argv(const std::vector<std::string>& args) : storage_{"dsr-sim"} {
    storage_.insert(storage_.end(), args.begin(), args.end());
    for (std::string& s : storage_) pointers_.push_back(s.data());
    pointers_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(storage_.size()); }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> storage_;
  std::vector<char*> pointers_;
};

// Any exception of the parse or the build becomes ValueError with its text: the line dsr-sim
// prints after "dsr-sim: ".
template <typename Body>
auto Checked(Body body) -> decltype(body()) {
  try {
    return body();
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

// A dsr-sim command line parsed; `sweep` declares dsr-sim's --sweep too.
struct Parsed {
  dsr::cli::CommandLine cli{"dsr-sim", "reference simulator of consensus with delayed self reinforcement"};
  dsr::cli::SimOptions sim;  // with `sweep`: dsr-sim's own options (its --sweep), read through its table
  explicit Parsed(const std::vector<std::string>& args, bool sweep = false) {
    if (sweep) dsr::cli::SimOptionRows().Declare(cli);
    Argv argv(args);
    if (!cli.Parse(argv.argc(), argv.argv()))
      throw std::invalid_argument("--help and --version print, they do not run");
    if (sweep) sim = dsr::cli::SimOptionRows().From(cli);
  }
};

py::array_t<double> Matrix(const Eigen::MatrixXd& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  auto view = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) view(i, j) = m(i, j);
  return out;
}

// A graph as the Python Graph needs it: n, name, K, B, the pinned ids, the graph file's text.
py::dict GraphInfo(const dsr::Graph& g) {
  py::array_t<double> b(g.size());
  py::list pinned;
  for (const dsr::AgentRow& row : g.rows()) {
    b.mutable_at(row.id - 1) = row.source_weight;
    if (row.source_weight != 0.0) pinned.append(row.id);
  }
  py::dict d;
  d["n"] = g.size();
  d["name"] = g.name();
  d["K"] = Matrix(dsr::PinnedLaplacian(g));
  d["B"] = b;
  d["pinned"] = pinned;
  d["initial"] = py::array_t<double>(static_cast<py::ssize_t>(g.initial().size()), g.initial().data());
  d["text"] = g.ToText();
  return d;
}

py::dict LoadGraph(const std::string& spec) {
  return Checked([&] { return GraphInfo(dsr::Graph::Load(spec)); });
}

py::dict ParseGraph(const std::string& text, const std::string& name) {
  return Checked([&] { return GraphInfo(dsr::Graph::Parse(text, name)); });
}

// The scenario built, as dsr-sim checks it before running: run() before any process starts.
int CheckArgs(const std::vector<std::string>& args) {
  return Checked([&] { return Parsed(args).cli.BuildScenario().graph.size(); });
}

// Simulate, with the trajectory written straight into numpy arrays (no CSV between).
py::dict SimulateArgs(const std::vector<std::string>& args) {
  return Checked([&] {
    const Parsed parsed(args);
    const dsr::Scenario s = parsed.cli.BuildScenario();
    const auto rows = static_cast<py::ssize_t>(s.steps + 1);
    const auto n = static_cast<py::ssize_t>(s.graph.size());
    py::array_t<double> t(rows), zs(rows), z({rows, n});
    double* tp = t.mutable_data();
    double* zsp = zs.mutable_data();
    double* zp = z.mutable_data();
    dsr::MetricsAccumulator metrics(s.dt, s.zd());
    {
      py::gil_scoped_release unlocked;  // the run touches no Python object
      dsr::Simulate(s, [&](long long k, double zs_k, const std::vector<double>& z_k) {
        tp[k] = static_cast<double>(k) * s.dt;  // the CSV's t column, CsvRow's product
        zsp[k] = zs_k;
        std::memcpy(zp + k * n, z_k.data(), sizeof(double) * static_cast<size_t>(n));
        metrics.Add(z_k);
      });
    }
    py::dict d;
    d["t"] = t;
    d["zs"] = zs;
    d["z"] = z;
    d["metrics_json"] =
        dsr::MetricsJson(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, metrics.Result());
    return d;
  });
}

py::dict Gains(double gamma, double beta, double radius) {
  py::dict d;
  d["gamma"] = gamma;
  d["beta"] = beta;
  d["radius"] = radius;
  const auto steps = dsr::PredictedSettlingSteps(radius);
  d["predicted_steps"] = steps ? py::cast(*steps) : py::none();
  return d;
}

// What dsr-sim --tune prints, as numbers: the chosen and best gains with their radii.
py::dict TuneArgs(const std::vector<std::string>& args) {
  return Checked([&] {
    const Parsed parsed(args);
    const dsr::Scenario s = parsed.cli.BuildScenario();
    const Eigen::MatrixXd k = dsr::PinnedLaplacian(s.graph);
    const auto eigenvalues = dsr::Eigenvalues(k);
    const int delay = static_cast<int>(std::lround(s.delivery.MeanDelay()));
    const dsr::DelayedRecursion recursion(k, delay, eigenvalues);
    const double gamma = s.gains.gamma;
    py::dict d;
    d["gamma_bar"] = s.gamma_bar;
    d["delay_steps"] = delay;
    d["standard"] = Gains(gamma, 0.0, recursion.SpectralRadius(gamma, 0.0));
    d["chosen"] = Gains(gamma, s.gains.beta, recursion.SpectralRadius(gamma, s.gains.beta));
    const double best =
        delay == 0 ? dsr::BestBeta(eigenvalues, gamma).beta : dsr::BestDelayedBeta(recursion, gamma).beta;
    d["best_beta"] = Gains(gamma, best, recursion.SpectralRadius(gamma, best));
    if (delay != 0) {
      const dsr::GainTuning free = dsr::BestDelayedGains(recursion, s.gamma_bar);
      d["best_gains"] = Gains(free.gamma, free.beta, free.radius);
      return d;
    }
    const auto heavy_ball = dsr::HeavyBallGains(eigenvalues);
    const auto nesterov = dsr::NesterovGains(eigenvalues);
    d["heavy_ball"] = heavy_ball
                          ? py::object(Gains(heavy_ball->gamma, heavy_ball->beta, heavy_ball->dsr_radius))
                          : py::none();
    d["nesterov"] =
        nesterov ? py::object(Gains(nesterov->gamma, nesterov->beta, nesterov->dsr_radius)) : py::none();
    return d;
  });
}

// The spectral radius of the (delayed) recursion for given gains, and the largest stable beta.
py::dict Stability(const std::string& spec, double gamma, double beta, int delay_steps) {
  return Checked([&] {
    if (delay_steps < 0)
      throw std::invalid_argument("--delay-steps: must be >= 0, got " + std::to_string(delay_steps));
    const Eigen::MatrixXd k = dsr::PinnedLaplacian(dsr::Graph::Load(spec));
    const dsr::DelayedRecursion recursion(k, delay_steps);
    const double radius = recursion.SpectralRadius(gamma, beta);
    // Bisection needs an unstable beta above: beta itself when unstable, else the first of
    // 0.999..., 1 - 1e-6 that is (none: every beta below 1 is stable here).
    double unstable = -1.0;
    for (double b : {beta, 0.999, 0.999999, 1.0})
      if (b >= beta && !(recursion.SpectralRadius(gamma, b) < 1.0)) {
        unstable = b;
        break;
      }
    py::dict d;
    d["radius"] = radius;
    d["stable"] = radius < 1.0;
    if (unstable < 0.0) {
      d["largest_stable_beta"] = py::none();
      d["stable_below_one"] = true;
      return d;
    }
    const auto largest = dsr::LargestStableBeta(recursion, gamma, unstable);
    d["largest_stable_beta"] = largest ? py::cast(*largest) : py::none();
    d["stable_below_one"] = false;
    return d;
  });
}

// dsr-sim --sweep's rows, as its --sweep-csv text.
std::string SweepArgs(const std::vector<std::string>& args) {
  return Checked([&] {
    const Parsed parsed(args, true);
    if (parsed.sim.sweep.specs.empty()) throw std::invalid_argument("sweep: give at least one NAME=VALUES");
    const auto axes = dsr::sweep::ParseAxes(parsed.sim.sweep.specs);
    const dsr::ScenarioOptions base = parsed.cli.scenario();
    std::vector<dsr::sweep::Row> rows;
    {
      py::gil_scoped_release unlocked;
      rows = dsr::sweep::RunPoints(base, axes);
    }
    return dsr::sweep::Csv(axes, rows);
  });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The DSR consensus core, through dsr-sim's command line (see dsr_consensus).";
  m.attr("PAPER_DT") = dsr::kPaperDt;
  m.def("load_graph", &LoadGraph, py::arg("spec"));
  m.def("parse_graph", &ParseGraph, py::arg("text"), py::arg("name"));
  m.def("check_args", &CheckArgs, py::arg("args"));
  m.def("simulate_args", &SimulateArgs, py::arg("args"));
  m.def("tune_args", &TuneArgs, py::arg("args"));
  m.def("stability", &Stability, py::arg("spec"), py::arg("gamma"), py::arg("beta"), py::arg("delay_steps"));
  m.def("sweep_args", &SweepArgs, py::arg("args"));
}
