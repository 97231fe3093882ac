// dsr-source: publishes Zs[k] and coordinates a distributed run.
#include <unistd.h>

#include "dsr/core/partition.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/node/convert.hpp"
#include "source_node.hpp"
#include "dsr/cli/options.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/watchdog.hpp"

int main(int argc, char** argv) {
  dsr::node::ShareCodeLayoutEarly("dsr-source", argv);
  const int code = dsr::cli::RunMain("dsr-source", [&] {
    dsr::cli::CommandLine cli("dsr-source", "the source of a distributed DSR consensus network");
    cli.set_version(dsr::dds::VersionWithFastDds());
    if (!cli.Parse(argc, argv)) return 0;
    // A vector run (--dim 2|3): its component x is the scenario of everything but the values.
    std::optional<dsr::VectorScenario> vector;
    if (cli.scenario().dim != 1) vector = cli.BuildVectorScenario();
    const dsr::Scenario scenario = vector ? vector->shared() : cli.BuildScenario();
    dsr::node::ShareCodeLayout("dsr-source", dsr::node::SharedCodeLayout(cli.run()), argv);
    dsr::node::InstallStopHandlers();
    auto options = dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2, "source");
    const auto ports = dsr::node::ClaimRunPorts(options, scenario.graph);
    // "auto": the core of the first agent the source feeds, which it talks to every step.
    int pinned = 0;
    while (scenario.graph.rows()[static_cast<size_t>(pinned)].source_weight == 0.0) ++pinned;
    dsr::node::ApplyScheduling(options.batch_scheduling);
    dsr::node::RaiseHubPriority("source", scenario.graph.size());
    dsr::node::ApplyCpuAffinity(options.cpu_affinity, dsr::PartitionAgents(scenario.graph, dsr::node::AllowedCpuCount())
                                                          [static_cast<size_t>(pinned)]);
    dsr::node::StartWatchdog("source",
                             dsr::node::Millis(dsr::node::TimingOf(options).CoordinatorBarrierWatch()));
    dsr::SourceNode source(scenario, options, vector);
    const int status = source.Run();
    // What is left: deleting the DDS entities.
    dsr::node::KeepAlive(dsr::node::Millis(dsr::node::TimingOf(options).TeardownWatch()), "deleting its DDS entities");
    return status;
  });
  dsr::node::EndProcess(code);  // the libraries' static destructors skipped
}
