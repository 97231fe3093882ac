#pragma once
// The options of a distributed run beyond the scenario, typed. No Fast DDS header: the
// command-line table (dsr/cli/run_options.hpp), which owns their names, defaults, help texts and
// checks, parses the words of the command line once into config::RunSettings, and
// NodeOptionsFrom derives these from it.
#include <chrono>
#include <string>
#include <vector>

#include "dsr/config/run_settings.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/dds/dds_options.hpp"

namespace dsr::cli {
class CommandLine;
}

namespace dsr::node {

/// The options' enums, --cpu-affinity parsed and the CPUs "auto" spreads over: plain settings
/// (dsr/config/run_settings.hpp), which the command line parses into.
using config::AllowedCpus;
using config::CpuAffinity;
using config::Delivery;
using config::Mode;
using config::OnFault;
using config::RtWrite;
using config::Scheduling;
using config::Topics;

/// Options of a distributed run, beyond the scenario. NodeOptionsFrom sets every field; the
/// defaults are the table's (cli::RunOptions()), so a default-constructed NodeOptions is not one.
struct NodeOptions {
  dds::DdsOptions dds;
  dds::StreamQos stream;
  std::chrono::milliseconds timeout{};        ///< longest wait for any one thing
  std::chrono::milliseconds ready_timeout{};  ///< start barrier
  /// --ready-timeout given: the start waits that long even when nothing progresses (hand-started
  /// processes); by default a start that stops progressing fails early (Timing::start_stall).
  bool ready_timeout_given = false;
  bool expect_monitor{};                      ///< not --no-monitor
  /// --require-monitor: the monitor lost stops the run; by default the run goes on without it.
  bool require_monitor{};
  /// --on-fault wait: a lost agent pauses the run until a new process resumes it (lockstep).
  bool wait_on_fault{};
  std::chrono::milliseconds wait_timeout{};  ///< longest pause for a resume
  /// --interop: simple discovery, per-sender topics, transport delivery, UDP, so that other DDS
  /// implementations can discover and read the run. Part of the run's fingerprint.
  bool interop{};
  /// --topics, resolved: agent I writes its state once on `inbox` in the partitions of its
  /// listeners and reads it in its own (per receiver), or it writes state/I, read by its listeners.
  bool per_receiver{};
  CpuAffinity cpu_affinity;
  bool batch_scheduling{};  ///< --scheduling batch
  bool realtime{};          ///< --mode realtime
  int rt_priority{};        ///< SCHED_FIFO priority of the clock thread in real-time mode (0: none)
  bool rt_write_thread{};   ///< --rt-write thread: the clock hands its state to a writer thread
};

/// From the distributed-run settings (--domain, --run-id, ..., each parsed and checked by its row
/// of cli::RunOptions()) and the scenario's delivery model: the combinations checked, the
/// defaults that depend on the network's size resolved. `identity` names this process's files
/// under --secure DIR: agent-<I>, source or monitor.
NodeOptions NodeOptionsFrom(const config::RunSettings& run, const ScenarioOptions& scenario, int processes,
                            const std::string& identity = "");
/// --code-layout, resolved: shared, or auto without --secure.
bool SharedCodeLayout(const config::RunSettings& run);
/// The same, from the settings and scenario `cli` parsed (cli.run(), cli.scenario()).
NodeOptions NodeOptionsFrom(const cli::CommandLine& cli, int processes, const std::string& identity = "");

}  // namespace dsr::node
