// dsr-source: publishes Zs[k] and coordinates a distributed run.
#include "source_node.hpp"

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-source", [&] {
    dsr::cli::CommandLine cli("dsr-source", "the source of a distributed DSR consensus network");
    if (!cli.Parse(argc, argv)) return 0;
    const dsr::Scenario scenario = dsr::Scenario::Build(cli.scenario());
    dsr::node::InstallStopHandlers();
    dsr::SourceNode source(scenario, dsr::node::NodeOptionsFrom(cli, scenario.graph.size() + 2));
    return source.Run();
  });
}
