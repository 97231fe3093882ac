#pragma once
// What the agent, source and monitor programs share: DDS options, stop signals, timing.
#include <atomic>
#include <chrono>
#include <string>

#include "dsr/cli/options.hpp"
#include "dsr/dds/participant.hpp"
#include "dsr/dds/qos.hpp"

namespace dsr::node {

/// Options of a distributed run, beyond the scenario.
struct NodeOptions {
  dds::DdsOptions dds;
  dds::StreamQos stream;
  std::chrono::milliseconds timeout{5000};  ///< longest wait for any one thing
  std::chrono::milliseconds ready_timeout{30000};  ///< start barrier
  bool expect_monitor = true;
  std::string cpu_affinity = "none";
};

/// Applies --cpu-affinity before any thread starts (DDS threads inherit it). `auto_cpu` is the
/// core "auto" means for this process, or -1 to leave it unpinned. Throws on a bad list.
void ApplyCpuAffinity(const std::string& spec, int auto_cpu);

/// From the distributed-run options every CommandLine has (--domain, --run-id, ...).
NodeOptions NodeOptionsFrom(const cli::CommandLine& cli, int processes);

/// SIGINT and SIGTERM only set a flag; the main loop notices and ends cleanly.
void InstallStopHandlers();
bool StopRequested();
int StopSignal();

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start);
/// Seconds since the Unix epoch (wall clock), for times shared between processes.
double WallSeconds();

}  // namespace dsr::node
