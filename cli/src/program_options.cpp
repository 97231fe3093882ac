#include "dsr/cli/program_options.hpp"

#include "dsr/core/number_format.hpp"

namespace dsr::cli {

// --- dsr-sim --------------------------------------------------------------------------------

void SimOptionTable::Declare(CommandLine& cli) const {
  po::options_description& into = cli.own();
  csv.Declare(into);
  metrics_json.Declare(into);
  swarm_csv.Declare(into);
  swarm_from.Declare(into);
  dot.Declare(into);
  beta_schedule.Declare(into);
  write_beta_schedule.Declare(into);
  tune.Declare(into);
  paper.Declare(into);
  print_agents.Declare(into);
  print_neighbours.Declare(into);
  print_dim.Declare(into);
  sweep.Declare(into);
  sweep_csv.Declare(into);
  sweep_plot.Declare(into);
  sweep_steps.Declare(into);
  sweep_column.Declare(into);
  sweep_points.Declare(into);
}

SimOptions SimOptionTable::From(const CommandLine& cli) const {
  SimOptions o;
  o.csv = csv.From(cli);
  o.metrics_json = metrics_json.From(cli);
  o.swarm_csv = swarm_csv.From(cli);
  o.swarm_from = swarm_from.From(cli);
  o.dot = dot.From(cli);
  o.beta_schedule = beta_schedule.From(cli);
  o.write_beta_schedule = write_beta_schedule.From(cli);
  o.tune = tune.From(cli);
  o.paper = paper.From(cli);
  o.print_agents = print_agents.From(cli);
  o.print_neighbours = print_neighbours.From(cli);
  o.print_dim = print_dim.From(cli);
  o.sweep.specs = sweep.From(cli);
  o.sweep.csv = sweep_csv.From(cli);
  o.sweep.plot = sweep_plot.From(cli);
  o.sweep.steps = ReadAt(cli, sweep_steps.name, [&] {
    const std::string steps = cli.get<std::string>(sweep_steps.name);
    try {
      return sweep_steps.Parse(steps);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("--" + std::string(sweep_steps.name) + " " + Printable(steps) +
                                  ": expected fixed or auto");
    }
  });
  o.sweep.column = sweep_column.From(cli);
  o.sweep.points = sweep_points.From(cli);
  return o;
}

const SimOptionTable& SimOptionRows() {
  // clang-format off
  static const SimOptionTable table{
    {"csv", "write the trajectory CSV (step,t,zs,z1..zn)"},
    {"metrics-json", "write the metrics as JSON"},
    {"swarm-csv",
        "--dim 2 or 3: write per step the formation distortion, every heading [degrees] and every position "
        "(step,t,distortion,heading_s,heading_1..n,x1,y1[,z1],...)"},
    {"swarm-from",
        "--dim 2 or 3: take the rows of this vector CSV (a distributed run's trajectory.csv, steps 0..K) "
        "in place of the simulation, for --swarm-csv, --metrics-json and the summary"},
    {"dot", "write the network as Graphviz DOT"},
    {"beta-schedule",
        "replay a beta schedule CSV (from_step,beta rows: a monitor's beta-schedule.csv or "
        "--write-beta-schedule's) in place of --beta"},
    {"write-beta-schedule", "write the beta schedule the run used as CSV (with --beta adaptive: the rule's choices)"},
    {"tune", "print the best beta (and heavy-ball gains) for this graph; with --delay-steps or --delay-dist, for the delayed recursion"},
    {"paper", "fit the ramp time Tr the paper does not state, then print the paper's values beside ours (Markdown)"},
    {"print-agents", "print the number of agents of --graph and exit"},
    {"print-neighbours", "print one line per agent, \"I: j k ...\", its in-neighbours (\"source\" when pinned), and exit"},
    {"print-dim", "print the components D of every state (--dim, once the scenario is valid) and exit"},
    {"sweep", false,
        "sweep a parameter: NAME=from:to:step or NAME=v1,v2,... (NAME: beta (also beta=tuned), "
        "gamma, graph, zd, ramp-time, steps, profile); twice for a grid, the first outer; "
        "none: no sweep, whatever --config says"},
    {"sweep-csv", "write the sweep's table as CSV, one row per point"},
    {"sweep-plot",
        "draw settling steps and Delta* against the first swept parameter (PNG, gnuplot; "
        "FILE.dat and FILE.gp beside it)"},
    {"sweep-steps", SweepSteps::kFixed, {{"fixed", SweepSteps::kFixed}, {"auto", SweepSteps::kAuto}},
        "fixed: every point runs --steps; auto: each point's horizon from its spectral radius "
        "(1.5 x the asymptotic 2% steps + 1000, at least --steps), a steps column after status"},
    {"sweep-column", "NAME=FILE: a column of your own after status, one line of FILE per point (launch/run.sh)"},
    {"sweep-points", "print each point, tab-separated: its number, its status and the options of its run; then exit"},
  };
  // clang-format on
  return table;
}

// --- dsr-agent ------------------------------------------------------------------------------

void AgentOptionTable::Declare(CommandLine& cli) const {
  po::options_description& into = cli.own();
  id.Declare(into);
  ids.Declare(into);
  log_dir.Declare(into);
  resume.Declare(into);
}

AgentProgramOptions AgentOptionTable::From(const CommandLine& cli) const {
  return {id.From(cli), ids.From(cli), log_dir.From(cli), resume.From(cli)};
}

const AgentOptionTable& AgentOptionRows() {
  // clang-format off
  static const AgentOptionTable table{
    {"id", "this agent's id, 1-based as in the graph file"},
    {"ids",
        "instead of --id: start these agents, each its own process forked from this one ('all', or "
        "ids and ranges like 1-12,20), wait for them and pass SIGINT/SIGTERM on; the forked "
        "processes share the loaded libraries' pages, which runs lockstep faster than as many "
        "separately started ones"},
    {"log-dir", "with --ids: each agent's output in DIR/agent-<id>.log instead of this process's"},
    {"resume",
        "take the place of this agent, lost in a run paused for it (--on-fault wait): continue from "
        "the state its listeners hold"},
  };
  // clang-format on
  return table;
}

// --- dsr-monitor ----------------------------------------------------------------------------

void MonitorOptionTable::Declare(CommandLine& cli) const {
  po::options_description& into = cli.own();
  csv.Declare(into);
  metrics_json.Declare(into);
  quiet.Declare(into);
  json.Declare(into);
  launch_time.Declare(into);
  join.Declare(into);
}

MonitorProgramOptions MonitorOptionTable::From(const CommandLine& cli) const {
  return {csv.From(cli), metrics_json.From(cli), quiet.From(cli), json.From(cli), launch_time.From(cli), join.From(cli)};
}

const MonitorOptionTable& MonitorOptionRows() {
  // clang-format off
  static const MonitorOptionTable table{
    {"csv", "write the trajectory CSV (same contract as dsr-sim)"},
    {"metrics-json", "write the metrics JSON (dsr-sim's keys plus steps_per_s, ready_s)"},
    {"quiet", "no live readout"},
    {"json", "for scripts: the metrics JSON on stdout at the end (also of a failed run), "
             "no live readout, the summary lines on stderr"},
    {"launch-time", "wall-clock launch time [s since the epoch], for ready_s"},
    {"join", "join a run under way (a restarted monitor, or a second one beside the "
             "first): record from the first step complete for every agent, say which, "
             "write rows K..N marked complete_from K (a monitor that finds GO already "
             "sent joins by itself, but only --join takes a participant id of its own)"},
  };
  // clang-format on
  return table;
}

// --- dsr-bench ------------------------------------------------------------------------------

void BenchOptionTable::Declare(CommandLine& cli) const {
  po::options_description& into = cli.own();
  grids.Declare(into);
  bench_steps.Declare(into);
  first_domain.Declare(into);
  repeat.Declare(into);
  work_dir.Declare(into);
  extra.Declare(into);
  realtime_dts.Declare(into);
  secure_grids.Declare(into);
  secure_streams.Declare(into);
  baseline_bin.Declare(into);
  baseline_label.Declare(into);
  peer_dir.Declare(into);
  label.Declare(into);
}

BenchOptions BenchOptionTable::From(const CommandLine& cli) const {
  BenchOptions o;
  o.grids = grids.From(cli);
  o.bench_steps = bench_steps.From(cli);
  o.first_domain = first_domain.From(cli);
  o.repeat = repeat.From(cli);
  o.work_dir = work_dir.From(cli);
  o.extra = extra.From(cli);
  o.realtime_dts = realtime_dts.From(cli);
  o.secure_grids = secure_grids.From(cli);
  o.secure_streams = secure_streams.From(cli);
  o.baseline_bin = baseline_bin.From(cli);
  o.baseline_label = baseline_label.From(cli);
  o.peer_dir = peer_dir.From(cli);
  o.label = label.From(cli);
  return o;
}

const BenchOptionTable& BenchOptionRows() {
  // clang-format off
  static const BenchOptionTable table{
    {"grids", std::string("3x3,5x5,7x7,10x10"), "square grids to run"},
    {"bench-steps", 5000, "lockstep steps per scenario", {}},
    {"first-domain",
        "DDS domain of the ping-pong, the rows taking the next ones (default: free domains, leased in /tmp/dsr-domains)"},
    {"repeat", 3, "runs of every row, taking turns; the table shows the median and each run",
        [](int repeat) { return repeat < 1 ? "must be at least 1, got " + std::to_string(repeat) : std::string(); }},
    {"work-dir", std::string("/tmp/dsr-bench"), "logs of failed runs"},
    {"extra", std::string(""), "more options for every process, e.g. \"--timeout 10\""},
    {"realtime-dts", std::string("0.00075131,0.0015"), "dt values [s] of the real-time runs on grid:5x5 (empty: none)"},
    {"secure-grids", std::string("3x3,5x5,10x10"),
        "grids also run with DDS Security (--secure), beside their plain row, and grid:5x5 in real time "
        "(empty: none)"},
    {"secure-streams", std::string("NONE,SIGN"),
        "the streams' protections of the secure rows (make-security.sh --stream-protection): a row each; "
        "past 50 agents only the first"},
    {"baseline-bin", std::string(""),
        "a directory with dsr-agent, dsr-source, dsr-monitor (and dsr-sim) built from another commit: every "
        "row is run by those too, the two taking turns in every round, shown side by side with the ratio "
        "(bench/run.sh --baseline REV builds one)"},
    {"baseline-label", std::string("baseline"), "the name of --baseline-bin's rows"},
    {"peer-dir", std::string(""),
        "a directory whose run.sh STEPS runs an external grid:5x5 lockstep and prints its steps/s: run in every "
        "round right after grid:5x5, shown below the lockstep table against it (empty: none)"},
    {"label", std::string("this build"), "the name of this build's rows beside a baseline"},
  };
  // clang-format on
  return table;
}

// --- dsr-clock-floor, dsr-pingpong, dsr-floor -----------------------------------------------

void ClockFloorOptionTable::Declare(CommandLine& cli) const { periods.Declare(cli.own()); }

const ClockFloorOptionTable& ClockFloorOptionRows() {
  static const ClockFloorOptionTable table{{"periods", 5000, "periods to sleep through", {}}};
  return table;
}

void PingPongOptionTable::Declare(CommandLine& cli) const {
  role.Declare(cli.own());
  count.Declare(cli.own());
}

PingPongOptions PingPongOptionTable::From(const CommandLine& cli) const { return {role.From(cli), count.From(cli)}; }

const PingPongOptionTable& PingPongOptionRows() {
  static const PingPongOptionTable table{
      {"role", PingRole::kPing, {{"ping", PingRole::kPing}, {"pong", PingRole::kPong}}, "ping or pong"},
      {"count", 5000, "round trips", {}},
  };
  return table;
}

void FloorProgramOptionTable::Declare(CommandLine& cli) const { csv.Declare(cli.own()); }

const FloorProgramOptionTable& FloorProgramOptionRows() {
  static const FloorProgramOptionTable table{{"csv", "write the trajectory CSV (same contract as dsr-sim)"}};
  return table;
}

}  // namespace dsr::cli
