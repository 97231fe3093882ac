#pragma once
// The options of a distributed run beyond the scenario, typed. No Fast DDS header: the
// command-line table (dsr/cli/run_options.hpp), which owns their names, defaults, help texts and
// checks, parses the words of the command line into these enums once.
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "dsr/dds/dds_options.hpp"

namespace dsr::cli {
class CommandLine;
}

namespace dsr::node {

/// --topics: where agent states travel.
enum class Topics {
  kAuto,         ///< per receiver, but per sender with --secure or --on-fault wait
  kPerReceiver,  ///< agent I writes inbox/J of each listener J and reads inbox/I only
  kPerSender,    ///< agent I writes state/I, read by its listeners
};

/// --delivery: how agent states travel on one host.
enum class Delivery {
  kDataSharing,  ///< Fast DDS zero-copy pools
  kTransport,    ///< shared-memory or UDP messages
};

/// --on-fault: what an agent lost mid-run does to the run.
enum class OnFault {
  kStop,  ///< every process ends, non-zero
  kWait,  ///< the run pauses until a process resumes the lost agent (lockstep only)
};

/// --mode.
enum class Mode {
  kLockstep,  ///< step k+1 once every input of step k is in: bit-identical to dsr-sim
  kRealtime,  ///< every agent updates on its own clock every dt with the latest inputs it has
};

/// --scheduling: the policy of every thread of the process but the real-time clock.
enum class Scheduling {
  kBatch,   ///< SCHED_BATCH: a woken reader does not preempt the writer that woke it
  kNormal,  ///< SCHED_OTHER
};

/// --rt-write: who writes an agent's new state in real-time mode.
enum class RtWrite {
  kThread,  ///< a writer thread of normal scheduling
  kClock,   ///< the clock thread itself
};

/// --cpu-affinity, parsed: where the process may run.
struct CpuAffinity {
  enum class Kind {
    kNone,  ///< wherever the kernel puts it
    kAuto,  ///< the core the program derives from the graph (ApplyCpuAffinity's `auto_cpu`)
    kList,  ///< the CPUs of `cpus`
  };
  Kind kind = Kind::kNone;
  std::vector<int> cpus;  ///< kList: each in 0..(online CPUs - 1)
  std::string text;       ///< as given, for messages
};

/// The CPUs "auto" spreads the processes over: those this process may run on (its affinity mask,
/// which a container's cpuset narrows), else every online CPU. Inline: dsr-floor places its
/// agents the same way without linking this library.
inline std::vector<int> AllowedCpus() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof mask, &mask) == 0)
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
      if (CPU_ISSET(cpu, &mask)) cpus.push_back(cpu);
  if (cpus.empty())
    for (long cpu = 0; cpu < sysconf(_SC_NPROCESSORS_ONLN); ++cpu) cpus.push_back(static_cast<int>(cpu));
  return cpus;
}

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
  /// --topics, resolved: agent I writes its state on inbox/J of each listener J and reads
  /// inbox/I only (per receiver), or it writes state/I, read by its listeners.
  bool per_receiver{};
  CpuAffinity cpu_affinity;
  bool batch_scheduling{};  ///< --scheduling batch
  bool realtime{};          ///< --mode realtime
  int rt_priority{};        ///< SCHED_FIFO priority of the clock thread in real-time mode (0: none)
  bool rt_write_thread{};   ///< --rt-write thread: the clock hands its state to a writer thread
};

/// From the distributed-run options every CommandLine has (--domain, --run-id, ...): each read
/// and checked by its row of cli::RunOptions(), then the combinations checked.
/// `identity` names this process's files under --secure DIR: agent-<I>, source or monitor.
NodeOptions NodeOptionsFrom(const cli::CommandLine& cli, int processes, const std::string& identity = "");

}  // namespace dsr::node
