// dsr-monitor: records a distributed run and shows it live.
#include "dsr/cli/program_options.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/node/convert.hpp"
#include "monitor_node.hpp"
#include "dsr/cli/options.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/watchdog.hpp"

int main(int argc, char** argv) {
  dsr::node::ShareCodeLayoutEarly("dsr-monitor", argv);
  const int code = dsr::cli::RunMain("dsr-monitor", [&] {
    dsr::cli::CommandLine cli("dsr-monitor", "records and shows a distributed DSR consensus run");
    cli.set_version(dsr::dds::VersionWithFastDds());
    const dsr::cli::MonitorOptionTable& table = dsr::cli::MonitorOptionRows();
    table.Declare(cli);
    if (!cli.Parse(argc, argv)) return 0;
    const dsr::cli::MonitorProgramOptions own = table.From(cli);
    // A vector run (--dim 2|3): its component x is the scenario of everything but the record.
    std::optional<dsr::VectorScenario> vector;
    if (cli.scenario().dim != 1) vector = cli.BuildVectorScenario();
    const dsr::Scenario scenario = vector ? vector->shared() : cli.BuildScenario();
    dsr::node::ShareCodeLayout("dsr-monitor", dsr::node::SharedCodeLayout(cli.run()), argv);
    dsr::MonitorOutputs outputs;
    if (own.csv) outputs.csv = *own.csv;
    if (own.metrics_json) outputs.metrics_json = *own.metrics_json;
    outputs.quiet = own.quiet;
    outputs.json = own.json;
    if (own.launch_time) outputs.launch_time = *own.launch_time;
    outputs.join = own.join;
    dsr::node::InstallStopHandlers();
    auto options = dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2, "monitor");
    const auto ports = dsr::node::ClaimRunPorts(options, scenario.graph);
    dsr::node::ApplyScheduling(options.batch_scheduling);
    dsr::node::RaiseHubPriority("monitor", scenario.graph.size());
    dsr::node::ApplyCpuAffinity(options.cpu_affinity, -1);  // "auto": free to run anywhere
    dsr::node::StartWatchdog("monitor", dsr::node::Millis(dsr::node::TimingOf(options).CoordinatorBarrierWatch()));
    dsr::MonitorNode monitor(scenario, options, outputs, vector);
    const int status = monitor.Run();
    // What is left: deleting the DDS entities.
    dsr::node::KeepAlive(dsr::node::Millis(dsr::node::TimingOf(options).TeardownWatch()), "deleting its DDS entities");
    return status;
  });
  dsr::node::EndProcess(code);  // the libraries' static destructors skipped
}
