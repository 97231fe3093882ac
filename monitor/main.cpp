// dsr-monitor: records a distributed run and shows it live.
#include "dsr/dds/version.hpp"
#include "dsr/node/convert.hpp"
#include "monitor_node.hpp"

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-monitor", [&] {
    namespace po = dsr::cli::po;
    dsr::cli::CommandLine cli("dsr-monitor", "records and shows a distributed DSR consensus run");
    cli.set_version(dsr::dds::VersionWithFastDds());
    // clang-format off
    cli.own().add_options()
      ("csv", po::value<std::string>(), "write the trajectory CSV (same contract as dsr-sim)")
      ("metrics-json", po::value<std::string>(), "write the metrics JSON (dsr-sim's keys plus steps_per_s, ready_s)")
      ("quiet", po::bool_switch(), "no live readout")
      ("json", po::bool_switch(), "for scripts: the metrics JSON on stdout at the end (also of a failed run), "
                                  "no live readout, the summary lines on stderr")
      ("launch-time", po::value<double>(), "wall-clock launch time [s since the epoch], for ready_s")
      ("join", po::bool_switch(), "join a run under way (a restarted monitor, or a second one beside the "
                                  "first): record from the first step complete for every agent, say which, "
                                  "write rows K..N marked complete_from K (a monitor that finds GO already "
                                  "sent joins by itself, but only --join takes a participant id of its own)");
    // clang-format on
    if (!cli.Parse(argc, argv)) return 0;
    const dsr::Scenario scenario = cli.BuildScenario();
    dsr::MonitorOutputs outputs;
    if (cli.has("csv")) outputs.csv = cli.get<std::string>("csv");
    if (cli.has("metrics-json")) outputs.metrics_json = cli.get<std::string>("metrics-json");
    outputs.quiet = cli.get<bool>("quiet");
    outputs.json = cli.get<bool>("json");
    if (cli.has("launch-time")) outputs.launch_time = cli.get<double>("launch-time");
    outputs.join = cli.get<bool>("join");
    dsr::node::InstallStopHandlers();
    auto options = dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2, "monitor");
    const auto ports = dsr::node::ClaimRunPorts(options, scenario.graph);
    dsr::node::ApplyScheduling(options.batch_scheduling);
    dsr::node::RaiseHubPriority("monitor", scenario.graph.size());
    dsr::node::ApplyCpuAffinity(options.cpu_affinity, -1);  // "auto": free to run anywhere
    dsr::node::StartWatchdog("monitor", dsr::node::Millis(dsr::node::TimingOf(options).CoordinatorBarrierWatch()));
    dsr::MonitorNode monitor(scenario, options, outputs);
    const int status = monitor.Run();
    // What is left: deleting the DDS entities.
    dsr::node::KeepAlive(dsr::node::Millis(dsr::node::TimingOf(options).TeardownWatch()), "deleting its DDS entities");
    return status;
  });
}
