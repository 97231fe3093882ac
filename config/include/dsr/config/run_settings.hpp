#pragma once
// The settings of a distributed run, typed: what the command-line table (dsr/cli/run_options.hpp)
// parses the words of the command line into, once, and what the DDS layer (dds::DdsOptions) and
// the node layer (node::NodeOptionsFrom) take. Plain data: no Boost, no Fast DDS.
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/transport_impairment.hpp"

namespace dsr::config {

/// Transports of the safe default participant.
enum class Transport {
  /// The programs' default, resolved by node::NodeOptionsFrom: UDPv4 alone when the samples go by
  /// data sharing, shared memory beside it otherwise. A participant given it uses both.
  kAuto,
  kShmUdp,  ///< shared memory plus UDPv4 on 127.0.0.1
  kShm,     ///< shared memory only
  kUdp,     ///< UDPv4 on 127.0.0.1 only
};

/// How participants find each other.
enum class Discovery {
  /// The source process is the run's discovery server and the others its clients. Fast DDS 2.9's
  /// server relays every participant's and endpoint's announcement to every client: its work grows
  /// with n^2, and grid:20x20 never started with it.
  kServer,
  /// Every participant announces itself to every other over loopback unicast.
  kSimple,
  /// The default. Simple discovery, but each participant announces itself only to the participants
  /// it exchanges samples with (DdsOptions::peers, from the graph): an agent to its in- and
  /// out-neighbours, the source and the monitors. Discovery grows with the graph's degree, not n.
  /// Every participant has fixed ports, in a block of ids its run claims on the host (PortClaim).
  kGraph,
};

/// --topics: where agent states travel.
enum class Topics {
  kAuto,         ///< per receiver, but per sender with --secure or --on-fault wait
  kPerReceiver,  ///< one topic `inbox`: agent I writes in its listeners' partitions, reads in its own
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

/// --code-layout: where the kernel maps a program's code.
enum class CodeLayout {
  kAuto,    ///< shared, but random with --secure
  kShared,  ///< the same addresses in every process (no address-space randomization)
  kRandom,  ///< the kernel's randomized layout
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
/// agents the same way without linking the node library.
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

/// The defaults the DDS layer's own structs start from (dds::DdsOptions, dds::StreamQos), which
/// the command-line table takes as its defaults too.
struct DdsDefaults {
  static constexpr int kDomain = 0;
  static constexpr const char* kRunId = "dsr";
  static constexpr Discovery kDiscovery = Discovery::kGraph;
  static constexpr int kDiscoveryPort = 0;
  static constexpr int kAgentsPerHub = 25;
  static constexpr bool kDataSharing = true;
  static constexpr double kLivelinessS = 0.8;
};

/// Every distributed-run option, parsed and checked by its row of cli::RunOptions(): the words of
/// the command line and of --config as typed values. The combinations are node::NodeOptionsFrom's.
struct RunSettings {
  int domain = DdsDefaults::kDomain;
  std::string run_id = DdsDefaults::kRunId;
  std::string dds_profile;  ///< "" when not given
  Transport transport = Transport::kAuto;
  Discovery discovery = DdsDefaults::kDiscovery;
  int discovery_port = DdsDefaults::kDiscoveryPort;
  std::string placement;  ///< a file, or "" when not given
  int agents_per_hub = DdsDefaults::kAgentsPerHub;
  Topics topics = Topics::kAuto;
  bool reliable = false;
  std::chrono::milliseconds timeout{};
  std::chrono::milliseconds liveliness{};
  OnFault on_fault = OnFault::kStop;
  std::chrono::milliseconds wait_timeout{};
  std::chrono::milliseconds ready_timeout{};
  bool no_monitor = false;
  bool require_monitor = false;
  Delivery delivery = Delivery::kDataSharing;
  Mode mode = Mode::kLockstep;
  int rt_priority = 0;
  RtWrite rt_write = RtWrite::kClock;
  std::string secure;  ///< a directory, or "" for none
  Scheduling scheduling = Scheduling::kBatch;
  CpuAffinity cpu_affinity;
  CodeLayout code_layout = CodeLayout::kAuto;
  std::optional<TransportImpairment> impair;
  bool interop = false;
  bool ros2_names = false;

  /// The options given (on the command line or in --config) rather than left at their default,
  /// where a default gives way to other options.
  struct Given {
    bool transport = false;
    bool discovery = false;
    bool delivery = false;
    bool timeout = false;
    bool liveliness = false;
    bool ready_timeout = false;
    bool scheduling = false;
    bool cpu_affinity = false;
  } given;
};

}  // namespace dsr::config
