// dsr-agent --id I: one agent of the network, as its own process; --ids: several, each forked.
#include <unistd.h>

#include <iostream>

#include "dsr/core/partition.hpp"

#include "agent_node.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/node/forked.hpp"
#include "dsr/cli/options.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/watchdog.hpp"

namespace {

// One agent of the network, in this process: what `--id I` runs, and each child of `--ids`.
int RunAgent(const dsr::cli::CommandLine& cli, const dsr::Scenario& scenario, int id,
             dsr::node::Clock::time_point started, bool resume,
             const std::optional<dsr::VectorScenario>& vector) {
  dsr::node::InstallStopHandlers();
  auto options = dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2, "agent-" + std::to_string(id));
  const auto ports = dsr::node::ClaimRunPorts(options, scenario.graph);
  dsr::node::ApplyScheduling(options.batch_scheduling);
  dsr::node::ApplyCpuAffinity(options.cpu_affinity,
      dsr::PartitionAgents(scenario.graph, dsr::node::AllowedCpuCount())[static_cast<size_t>(id - 1)]);
  if (resume && !options.wait_on_fault)
    throw std::invalid_argument("--resume: needs --on-fault wait, like every process of the run it rejoins");
  dsr::node::StartWatchdog("agent " + std::to_string(id),
                           dsr::node::Millis(dsr::node::TimingOf(options).FirstWatch()));
  dsr::AgentNode agent(scenario, id, options, started, resume, vector);
  const int status = agent.Run();
  // What is left: deleting the DDS entities.
  dsr::node::KeepAlive(dsr::node::Millis(dsr::node::TimingOf(options).TeardownWatch()), "deleting its DDS entities");
  return status;
}

// --ids: every option checked once here, before any process starts, so that bad input is one
// line and nothing half-started; then one forked process per agent.
int RunAgents(const dsr::cli::CommandLine& cli, const dsr::cli::AgentProgramOptions& own,
              const dsr::Scenario& scenario, const std::optional<dsr::VectorScenario>& vector) {
  if (own.id) throw std::invalid_argument("--ids: not with --id");
  if (own.resume) throw std::invalid_argument("--ids: not with --resume (resume one agent with --id)");
  const std::vector<int> ids = dsr::node::ParseAgentIds(*own.ids, scenario.graph.size());
  auto options = dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2, "agent-" + std::to_string(ids.front()));
  // Claimed once here, before the children join it each in turn: the claim lives while this
  // process waits for them.
  const auto ports = dsr::node::ClaimRunPorts(options, scenario.graph);
  const std::string log_dir = own.log_dir.value_or("");
  if (!log_dir.empty() && access(log_dir.c_str(), W_OK) != 0)
    throw std::invalid_argument("--log-dir " + log_dir + ": not a writable directory");
  return dsr::node::RunForked(ids, log_dir, [&](int id) -> int {
    // A child ends where its agent ends. Returning would run the destructors of what the parent
    // built before the fork (the command line, the scenario), each free writing to a page shared
    // with the parent, so a copy-on-write fault: ~CommandLine alone was 4.6% of an agent's CPU
    // after GO in a 20-step grid:5x5 run (perf record -a --call-graph dwarf, 2026-12-24).
    dsr::node::EndProcess(RunAgent(cli, scenario, id, dsr::node::Clock::now(), false, vector));
  });
}

}  // namespace

int main(int argc, char** argv) {
  dsr::node::ShareCodeLayoutEarly("dsr-agent", argv);
  const auto started = dsr::node::Clock::now();
  const int code = dsr::cli::RunMain("dsr-agent", [&] {
    dsr::cli::CommandLine cli("dsr-agent", "one agent of a distributed DSR consensus network");
    cli.set_version(dsr::dds::VersionWithFastDds());
    const dsr::cli::AgentOptionTable& table = dsr::cli::AgentOptionRows();
    table.Declare(cli);
    if (!cli.Parse(argc, argv)) return 0;
    const dsr::cli::AgentProgramOptions own = table.From(cli);
    // A vector run (--dim 2|3): its component x is the scenario of everything but the states.
    std::optional<dsr::VectorScenario> vector;
    if (cli.scenario().dim != 1) vector = cli.BuildVectorScenario();
    const dsr::Scenario scenario = vector ? vector->shared() : cli.BuildScenario();
    dsr::node::ShareCodeLayout("dsr-agent", dsr::node::SharedCodeLayout(cli.run()), argv);
    if (own.ids) return RunAgents(cli, own, scenario, vector);
    if (own.log_dir) throw std::invalid_argument("--log-dir: only with --ids");
    if (!own.id) throw std::invalid_argument("--id is required (1..n), or --ids");
    const int id = *own.id;
    if (id < 1 || id > scenario.graph.size())
      throw std::invalid_argument("--id " + std::to_string(id) + ": not an agent of " +
                                  scenario.graph.name() + " (1.." +
                                  std::to_string(scenario.graph.size()) + ")");
    return RunAgent(cli, scenario, id, started, own.resume, vector);
  });
  dsr::node::EndProcess(code);  // the libraries' static destructors skipped
}
