// dsr-agent --id I: one agent of the network, as its own process.
#include <unistd.h>

#include <iostream>

#include "dsr/core/partition.hpp"

#include "agent_node.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/node/convert.hpp"

int main(int argc, char** argv) {
  const auto started = dsr::node::Clock::now();
  return dsr::cli::RunMain("dsr-agent", [&] {
    dsr::cli::CommandLine cli("dsr-agent", "one agent of a distributed DSR consensus network");
    cli.set_version(dsr::dds::VersionWithFastDds());
    cli.own().add_options()
      ("id", dsr::cli::po::value<int>(), "this agent's id, 1-based as in the graph file")
      ("resume", dsr::cli::po::bool_switch(),
          "take the place of this agent, lost in a run paused for it (--on-fault wait): continue from "
          "the state its listeners hold");
    if (!cli.Parse(argc, argv)) return 0;
    if (!cli.has("id")) throw std::invalid_argument("--id is required (1..n)");
    const dsr::Scenario scenario = cli.BuildScenario();
    const int id = cli.get<int>("id");
    if (id < 1 || id > scenario.graph.size())
      throw std::invalid_argument("--id " + std::to_string(id) + ": not an agent of " +
                                  scenario.graph.name() + " (1.." +
                                  std::to_string(scenario.graph.size()) + ")");
    dsr::node::InstallStopHandlers();
    const auto options = dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2, "agent-" + std::to_string(id));
    dsr::node::ApplyScheduling(options.batch_scheduling);
    dsr::node::ApplyCpuAffinity(options.cpu_affinity,
        dsr::PartitionAgents(scenario.graph, dsr::node::AllowedCpuCount())[static_cast<size_t>(id - 1)]);
    const bool resume = cli.get<bool>("resume");
    if (resume && !options.wait_on_fault)
      throw std::invalid_argument("--resume: needs --on-fault wait, like every process of the run it rejoins");
    dsr::node::StartWatchdog("agent " + std::to_string(id),
                             dsr::node::Millis(dsr::node::TimingOf(options).FirstWatch()));
    dsr::AgentNode agent(scenario, id, options, started, resume);
    const int status = agent.Run();
    // What is left: deleting the DDS entities.
    dsr::node::KeepAlive(dsr::node::Millis(dsr::protocol::kTeardownLimit));
    return status;
  });
}
