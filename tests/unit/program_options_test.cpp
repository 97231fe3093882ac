// The scenario table (cli::ScenarioOptionRows()), each program's own table
// (dsr/cli/program_options.hpp) and the distributed-run settings read as one struct
// (RunOptionTable::From): typed values, defaults, the messages of bad values, --help generated
// from the rows, and --config INI keys.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/cli/run_options.hpp"
#include "dsr/cli/scenario_options.hpp"
#include "expect_text.hpp"

namespace dsr::test {
namespace {

using cli::CommandLine;

// A command line with `declare`'s table, given `args`.
template <typename Declare>
std::unique_ptr<CommandLine> ParsedWith(Declare declare, std::vector<std::string> args) {
  auto cli = std::make_unique<CommandLine>("dsr-test", "the tables under test");
  declare(*cli);
  args.insert(args.begin(), "dsr-test");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  EXPECT_TRUE(cli->Parse(static_cast<int>(argv.size()), argv.data()));
  return cli;
}

std::unique_ptr<CommandLine> Parsed(std::vector<std::string> args) {
  return ParsedWith([](CommandLine&) {}, std::move(args));
}

// The message of a command line Boost itself refuses (a value of the wrong type).
template <typename Declare>
std::string ParseError(Declare declare, std::vector<std::string> args) {
  return InvalidArgumentMessage([&] {
    CommandLine cli("dsr-test", "the tables under test");
    declare(cli);
    args.insert(args.begin(), "dsr-test");
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    cli.Parse(static_cast<int>(argv.size()), argv.data());
  });
}

template <typename Declare>
std::string HelpOf(Declare declare) {
  ::testing::internal::CaptureStdout();
  CommandLine cli("dsr-test", "the tables under test");
  declare(cli);
  std::string program = "dsr-test", flag = "--help";
  char* argv[] = {program.data(), flag.data()};
  EXPECT_FALSE(cli.Parse(2, argv));
  return ::testing::internal::GetCapturedStdout();
}

const auto kSim = [](CommandLine& cli) { cli::SimOptionRows().Declare(cli); };
const auto kAgent = [](CommandLine& cli) { cli::AgentOptionRows().Declare(cli); };
const auto kMonitor = [](CommandLine& cli) { cli::MonitorOptionRows().Declare(cli); };
const auto kBench = [](CommandLine& cli) { cli::BenchOptionRows().Declare(cli); };
const auto kPingPong = [](CommandLine& cli) { cli::PingPongOptionRows().Declare(cli); };

TEST(ScenarioOptionTable, DefaultsAreThoseOfScenarioOptions) {
  const ScenarioOptions d;
  const ScenarioOptions o = Parsed({})->scenario();
  EXPECT_EQ(o.graph, d.graph);
  EXPECT_FALSE(o.gamma.has_value());
  EXPECT_EQ(o.beta, d.beta);
  EXPECT_EQ(o.profile, d.profile);
  EXPECT_EQ(o.zd, d.zd);
  EXPECT_EQ(o.ramp_time, d.ramp_time);
  EXPECT_EQ(o.dt, d.dt);
  EXPECT_EQ(o.steps, d.steps);
  EXPECT_EQ(o.delay_steps, d.delay_steps);
  EXPECT_EQ(o.delay_dist, "");
  EXPECT_EQ(o.loss, d.loss);
  EXPECT_EQ(o.seed, d.seed);
  EXPECT_FALSE(o.allow_unstable);
}

TEST(ScenarioOptionTable, EveryRowTyped) {
  const ScenarioOptions o =
      Parsed({"--graph", "ring:7", "--gamma", "0.3", "--beta", "0.5", "--profile", "ramp", "--zd", "1.5",
              "--ramp-time", "0.5", "--dt", "0.001", "--steps", "77", "--delay-steps", "2", "--delay-dist", "d.txt",
              "--loss", "0.1", "--seed", "9", "--allow-unstable"})
          ->scenario();
  EXPECT_EQ(o.graph, "ring:7");
  EXPECT_EQ(o.gamma, 0.3);
  EXPECT_EQ(o.beta, 0.5);
  EXPECT_EQ(o.profile, "ramp");
  EXPECT_EQ(o.zd, 1.5);
  EXPECT_EQ(o.ramp_time, 0.5);
  EXPECT_EQ(o.dt, 0.001);
  EXPECT_EQ(o.steps, 77);
  EXPECT_EQ(o.delay_steps, 2);
  EXPECT_EQ(o.delay_dist, "d.txt");
  EXPECT_EQ(o.loss, 0.1);
  EXPECT_EQ(o.seed, 9u);
  EXPECT_TRUE(o.allow_unstable);
}

TEST(ScenarioOptionTable, FromIni) {
  CommandLine cli("dsr-test", "the tables under test");
  cli.ParseConfig("steps = 12\nbeta = 0.25\n[x]\n", "s.ini");
  EXPECT_EQ(cli.scenario().steps, 12);
  EXPECT_EQ(cli.scenario().beta, 0.25);
}

TEST(ScenarioOptionTable, BadValueMessage) {
  EXPECT_EQ(ParseError([](CommandLine&) {}, {"--steps", "many"}),
            "the argument ('many') for option '--steps' is invalid");
}

TEST(ScenarioOptionTable, HelpGeneratedFromTheRows) {
  const std::string help = HelpOf([](CommandLine&) {});
  for (const char* shown : {"--graph arg (=grid:5x5)", "--beta arg (=0.95)", "--zd arg (=0.02)",
                            "--ramp-time arg (=0.25)", "--dt arg (=7.5131e-4)", "--steps arg (=2000)",
                            "--delay-steps arg (=0)", "--loss arg (=0)", "--seed arg (=1)", "--allow-unstable",
                            "--write-graph arg", "--gamma arg", "--delay-dist arg"})
    EXPECT_TRUE(Contains(help, shown));
  EXPECT_TRUE(Contains(help, "network: a graph file or a generator"));  // the row's help, wrapped
}

TEST(RunSettings, ReadTypedWithWhatWasGiven) {
  const config::RunSettings d = Parsed({})->run();
  EXPECT_EQ(d.transport, config::Transport::kAuto);
  EXPECT_EQ(d.discovery, config::DdsDefaults::kDiscovery);
  EXPECT_EQ(d.agents_per_hub, config::DdsDefaults::kAgentsPerHub);
  EXPECT_EQ(d.timeout, std::chrono::milliseconds(5000));
  EXPECT_EQ(d.secure, "");
  EXPECT_FALSE(d.impair.has_value());
  EXPECT_FALSE(d.given.transport || d.given.discovery || d.given.delivery || d.given.timeout ||
               d.given.liveliness || d.given.ready_timeout || d.given.scheduling || d.given.cpu_affinity);
  const config::RunSettings g = Parsed({"--transport", "udp", "--delivery", "transport", "--liveliness", "2",
                                        "--cpu-affinity", "none", "--mode", "realtime"})
                                    ->run();
  EXPECT_EQ(g.transport, config::Transport::kUdp);
  EXPECT_EQ(g.delivery, config::Delivery::kTransport);
  EXPECT_EQ(g.liveliness, std::chrono::milliseconds(2000));
  EXPECT_EQ(g.cpu_affinity.kind, config::CpuAffinity::Kind::kNone);
  EXPECT_EQ(g.mode, config::Mode::kRealtime);
  EXPECT_TRUE(g.given.transport && g.given.delivery && g.given.liveliness && g.given.cpu_affinity);
  EXPECT_FALSE(g.given.discovery || g.given.timeout);
  EXPECT_EQ(InvalidArgumentMessage([] { Parsed({"--mode", "async"})->run(); }),
            "--mode: expected lockstep or realtime, got 'async'");
}

TEST(SimOptionTable, DefaultsAndTypedRows) {
  const cli::SimOptions d = cli::SimOptionRows().From(*ParsedWith(kSim, {}));
  EXPECT_FALSE(d.csv || d.metrics_json || d.dot);
  EXPECT_FALSE(d.tune || d.paper || d.print_agents || d.print_neighbours);
  EXPECT_TRUE(d.sweep.specs.empty());
  EXPECT_FALSE(d.sweep.wanted());
  EXPECT_EQ(d.sweep.steps, cli::SweepSteps::kFixed);
  const cli::SimOptions o = cli::SimOptionRows().From(
      *ParsedWith(kSim, {"--csv", "a.csv", "--tune", "--sweep", "beta=0,1", "--sweep", "zd=1,2", "--sweep-steps",
                         "auto", "--sweep-points", "--sweep-column", "x=f"}));
  EXPECT_EQ(o.csv, "a.csv");
  EXPECT_TRUE(o.tune);
  EXPECT_EQ(o.sweep.specs, (std::vector<std::string>{"beta=0,1", "zd=1,2"}));
  EXPECT_TRUE(o.sweep.wanted());
  EXPECT_EQ(o.sweep.steps, cli::SweepSteps::kAuto);
  EXPECT_TRUE(o.sweep.points);
  EXPECT_EQ(o.sweep.column, "x=f");
  EXPECT_FALSE(cli::SimOptionRows().From(*ParsedWith(kSim, {"--sweep", "none"})).sweep.wanted());
}

TEST(SimOptionTable, BadSweepStepsMessage) {
  EXPECT_EQ(InvalidArgumentMessage([] {
              cli::SimOptionRows().From(*ParsedWith(kSim, {"--sweep-steps", "often"}));
            }),
            "--sweep-steps often: expected fixed or auto");
}

TEST(SimOptionTable, HelpGeneratedFromTheRows) {
  const std::string help = HelpOf(kSim);
  for (const char* shown : {"--csv arg", "--metrics-json arg", "--dot arg", "--tune", "--paper", "--print-agents",
                            "--print-neighbours", "--sweep arg", "--sweep-csv arg", "--sweep-plot arg",
                            "--sweep-steps arg (=fixed)", "--sweep-column arg", "--sweep-points"})
    EXPECT_TRUE(Contains(help, shown));
  EXPECT_TRUE(Contains(help, "Options of dsr-test"));
}

TEST(AgentOptionTable, Rows) {
  const cli::AgentProgramOptions d = cli::AgentOptionRows().From(*ParsedWith(kAgent, {}));
  EXPECT_FALSE(d.id || d.ids || d.log_dir || d.resume);
  const cli::AgentProgramOptions o =
      cli::AgentOptionRows().From(*ParsedWith(kAgent, {"--id", "4", "--ids", "1-3", "--log-dir", "L", "--resume"}));
  EXPECT_EQ(o.id, 4);
  EXPECT_EQ(o.ids, "1-3");
  EXPECT_EQ(o.log_dir, "L");
  EXPECT_TRUE(o.resume);
  EXPECT_EQ(ParseError(kAgent, {"--id", "x"}), "the argument ('x') for option '--id' is invalid");
  const std::string help = HelpOf(kAgent);
  for (const char* shown : {"--id arg", "--ids arg", "--log-dir arg", "--resume"}) EXPECT_TRUE(Contains(help, shown));
}

TEST(MonitorOptionTable, Rows) {
  const cli::MonitorProgramOptions d = cli::MonitorOptionRows().From(*ParsedWith(kMonitor, {}));
  EXPECT_FALSE(d.csv || d.metrics_json || d.quiet || d.json || d.launch_time || d.join);
  const cli::MonitorProgramOptions o = cli::MonitorOptionRows().From(*ParsedWith(
      kMonitor, {"--csv", "c", "--metrics-json", "m", "--quiet", "--json", "--launch-time", "12.5", "--join"}));
  EXPECT_EQ(o.csv, "c");
  EXPECT_EQ(o.metrics_json, "m");
  EXPECT_TRUE(o.quiet && o.json && o.join);
  EXPECT_EQ(o.launch_time, 12.5);
  CommandLine ini("dsr-test", "the tables under test");
  kMonitor(ini);
  ini.ParseConfig("quiet = true\nlaunch-time = 3\n", "m.ini");
  EXPECT_TRUE(cli::MonitorOptionRows().From(ini).quiet);
  EXPECT_EQ(cli::MonitorOptionRows().From(ini).launch_time, 3.0);
}

TEST(BenchOptionTable, DefaultsCheckAndHelp) {
  const cli::BenchOptions d = cli::BenchOptionRows().From(*ParsedWith(kBench, {}));
  EXPECT_EQ(d.grids, "3x3,5x5,7x7,10x10");
  EXPECT_EQ(d.bench_steps, 5000);
  EXPECT_FALSE(d.first_domain);
  EXPECT_EQ(d.repeat, 3);
  EXPECT_EQ(d.work_dir, "/tmp/dsr-bench");
  EXPECT_EQ(d.extra, "");
  EXPECT_EQ(d.label, "this build");
  EXPECT_EQ(d.baseline_label, "baseline");
  EXPECT_EQ(cli::BenchOptionRows().From(*ParsedWith(kBench, {"--first-domain", "40"})).first_domain, 40);
  EXPECT_EQ(InvalidArgumentMessage([] { cli::BenchOptionRows().From(*ParsedWith(kBench, {"--repeat", "0"})); }),
            "--repeat: must be at least 1, got 0");
  const std::string help = HelpOf(kBench);
  for (const char* shown : {"--grids arg (=3x3,5x5,7x7,10x10)", "--bench-steps arg (=5000)", "--repeat arg (=3)",
                            "--first-domain arg", "--label arg (=this build)"})
    EXPECT_TRUE(Contains(help, shown));
}

TEST(PingPongOptionTable, RoleIsAChoice) {
  const cli::PingPongOptions d = cli::PingPongOptionRows().From(*ParsedWith(kPingPong, {}));
  EXPECT_EQ(d.role, cli::PingRole::kPing);
  EXPECT_EQ(d.count, 5000);
  EXPECT_EQ(cli::PingPongOptionRows().From(*ParsedWith(kPingPong, {"--role", "pong"})).role, cli::PingRole::kPong);
  EXPECT_EQ(InvalidArgumentMessage([] { cli::PingPongOptionRows().From(*ParsedWith(kPingPong, {"--role", "pang"})); }),
            "--role: expected ping or pong, got 'pang'");
  EXPECT_TRUE(Contains(HelpOf(kPingPong), "--role arg (=ping)"));
}

}  // namespace
}  // namespace dsr::test
