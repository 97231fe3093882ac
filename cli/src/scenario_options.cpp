#include "dsr/cli/scenario_options.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "dsr/core/number_format.hpp"

namespace dsr::cli {

void validate(boost::any& value, const std::vector<std::string>& tokens, BetaValue*, int) {
  po::validators::check_first_occurrence(value);
  const std::string& text = po::validators::get_single_string(tokens);
  if (text == "adaptive") {
    value = BetaValue{0.0, true};
    return;
  }
  try {
    value = BetaValue{ParseDouble(text, "--beta"), false};
  } catch (const std::invalid_argument&) {
    // Boost names the option (and StoreConfig the file and line) when it passes this on.
    po::error_with_option_name error("the argument ('%value%') for option '%canonical_option%' is invalid: "
                                     "expected a number or adaptive");
    error.set_substitute("value", text);
    throw error;
  }
}

void validate(boost::any& value, const std::vector<std::string>& tokens, ZdValue*, int) {
  po::validators::check_first_occurrence(value);
  const std::string& text = po::validators::get_single_string(tokens);
  ZdValue zd;
  size_t begin = 0;
  while (true) {
    const size_t comma = text.find(',', begin);
    const std::string token = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    try {
      zd.values.push_back(ParseDouble(token, "--zd"));
    } catch (const std::invalid_argument&) {
      throw po::invalid_option_value(text);  // Boost's words, as when --zd was a double
    }
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  value = zd;
}

namespace {

ScenarioOptionTable MakeTable() {
  const ScenarioOptions d;
  // clang-format off
  return {
    {"graph", d.graph,
        "network: a graph file or a generator: grid:RxC (row-major ids), torus:RxC, ring:N, line:N, "
        "complete:N, star:N, geometric:N:R:SEED, digraph:N:P:SEED (source on the last agent; "
        "docs/graphs.md)"},
    {"write-graph",
        "write the network of --graph as a graph file, which --graph FILE reads back bit for bit"},
    {"gamma", "update gain gamma (default gamma_bar / 2, Lemma 1)"},
    {"beta", d.beta, "0.95",
        "DSR gain beta (0 = standard consensus), or adaptive: one beta for the network, chosen by the source from "
        "the input staleness the agents measure (docs/delay.md)"},
    {"beta-window", d.adaptive.window_steps, "--beta adaptive: steps per staleness summary (each agent's, to the source)",
        {}},
    {"beta-lead", d.adaptive.lead_steps, "--beta adaptive: steps from a window's end to the switch it announces", {}},
    {"dim", d.dim,
        "components D of every state (1, 2 or 3): 2 or 3 make Z_i, v_i and Zs vectors, the law per component "
        "(dsr-sim and lockstep runs)", InRange(1, 3)},
    {"profile", d.profile,
        "source profile: step, ramp, turn (--dim 2 or 3) or csv:FILE (time,value rows in seconds; "
        "time,x,y[,z] with --dim)"},
    {"zd", d.zd, "0.02", "desired consensus value Zd; X,Y[,Z] with --dim 2 or 3 (the turn's speed is |zd|)"},
    {"turn-angle", d.turn_angle, "90",
        "degrees the turn profile's heading turns from the x axis, in the ramp's shape over --ramp-time"},
    {"ramp-time", d.ramp_time, "0.25", "ramp duration Tr of the ramp and turn profiles [s]"},
    {"dt", d.dt, "7.5131e-4", "time step dt [s]"},
    {"steps", d.steps, "number of steps N (rows k = 0..N)", {}},
    {"delay-steps", d.delay_steps, "neighbours' states and Zs arrive D steps late (docs/delay.md)", {}},
    {"delay-dist",
        "a file of delay probabilities (lines p0, p1, ... or 'd p'), or a real-time run's metrics JSON (its "
        "staleness_histogram_steps): each delivery's delay drawn from it"},
    {"loss", d.loss, "0",
        "probability that one neighbour's (or the source's) sample is lost; the newest held is used"},
    {"seed", d.seed, "seed of the --loss and --delay-dist draws", {}},
    {"allow-unstable",
        "accept gamma >= gamma_bar and gains whose (delayed) recursion has a spectral radius >= 1"},
  };
  // clang-format on
}

}  // namespace

void ScenarioOptionTable::Declare(po::options_description& into) const {
  graph.Declare(into);
  write_graph.Declare(into);
  gamma.Declare(into);
  beta.Declare(into);
  beta_window.Declare(into);
  beta_lead.Declare(into);
  dim.Declare(into);
  profile.Declare(into);
  zd.Declare(into);
  turn_angle.Declare(into);
  ramp_time.Declare(into);
  dt.Declare(into);
  steps.Declare(into);
  delay_steps.Declare(into);
  delay_dist.Declare(into);
  loss.Declare(into);
  seed.Declare(into);
  allow_unstable.Declare(into);
}

ScenarioOptions ScenarioOptionTable::From(const CommandLine& cli) const {
  ScenarioOptions o;
  o.graph = graph.From(cli);
  o.gamma = gamma.From(cli);
  const BetaRow::Value b = beta.From(cli);
  o.beta = b.beta;
  o.adaptive_beta = b.adaptive;
  o.adaptive.window_steps = beta_window.From(cli);
  o.adaptive.lead_steps = beta_lead.From(cli);
  o.dim = dim.From(cli);
  o.profile = profile.From(cli);
  const std::vector<double> zd_values = zd.From(cli);
  o.zd = zd_values.front();
  if (zd_values.size() > 1) o.zd_components = zd_values;
  o.turn_angle = turn_angle.From(cli);
  o.ramp_time = ramp_time.From(cli);
  o.dt = dt.From(cli);
  o.steps = steps.From(cli);
  o.delay_steps = delay_steps.From(cli);
  o.delay_dist = delay_dist.From(cli).value_or("");
  o.loss = loss.From(cli);
  o.seed = seed.From(cli);
  o.allow_unstable = allow_unstable.From(cli);
  return o;
}

const ScenarioOptionTable& ScenarioOptionRows() {
  static const ScenarioOptionTable table = MakeTable();
  return table;
}

}  // namespace dsr::cli
