#pragma once
// What the agent, source and monitor programs share: their options (node_options.hpp), stop
// signals, timing.
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/core/custody.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/dds/endpoints.hpp"
#include "dsr/dds/participant.hpp"
#include "dsr/dds/port_claim.hpp"
#include "dsr/dds/qos.hpp"
#include "dsr/dds/run_control.hpp"
#include "dsr/node/node_options.hpp"
#include "dsr_messagesPubSubTypes.h"

namespace dsr::node {

using Clock = std::chrono::steady_clock;

/// Gives the calling thread SCHED_FIFO `priority` (0: leave it). Returns a warning, or "".
std::string RaiseClockThreadPriority(int priority);

/// Under --discovery graph with the default participant: this run's block of participant ids on
/// this host (dds::PortClaim, held while the result lives), with options.dds.first_id set to its
/// start. Nothing otherwise. Throws std::runtime_error naming a clash.
std::unique_ptr<dds::PortClaim> ClaimRunPorts(NodeOptions& options, const Graph& graph);

/// The fingerprint every process of a run must share: the scenario and the mode.
std::uint64_t RunFingerprint(const Scenario& scenario, const NodeOptions& options);

/// What a listener publishes of a lost agent (--on-fault wait), on topic `custody`. The writer
/// is created at the first Publish: a run without faults never pays for it. Creating an entity
/// waits for DDS threads, so never call Publish under a lock that their callbacks take.
/// Transient-local: the resumed agent comes later.
class CustodyPublisher {
 public:
  explicit CustodyPublisher(dds::Participant& participant) : participant_(participant) {}
  /// What this process holds of agent `agent`, for pause number `pause`.
  void Publish(std::uint32_t pause, std::uint32_t agent, const HeldState& held);

 private:
  dds::Participant& participant_;
  std::unique_ptr<dds::Writer<dsr_msgs::CustodyPubSubType>> writer_;
};

/// Sleeps until `ns` nanoseconds since the epoch (CLOCK_REALTIME, shared by the processes of
/// a host). Returns at once if that time has passed.
void SleepUntilWallNs(std::int64_t ns);
std::int64_t WallNs();

/// The CPUs this process may run on (its affinity mask, which a container's cpuset narrows):
/// the parts "auto" splits the graph into.
int AllowedCpuCount();

/// Applies --cpu-affinity before any thread starts (DDS threads inherit it). `auto_cpu` is the
/// part of the graph "auto" means for this process (0 .. AllowedCpuCount() - 1, the k-th
/// allowed CPU), or -1 to leave it unpinned. Throws if the kernel refuses.
void ApplyCpuAffinity(const CpuAffinity& affinity, int auto_cpu);

/// Applies --scheduling before any thread starts (DDS threads inherit it): SCHED_BATCH when
/// `batch`, else the process keeps normal scheduling. Throws if the kernel refuses.
void ApplyScheduling(bool batch);

/// How many nice levels the source and the monitor rise above the agents with `agents` agents.
/// Each serves every agent, so its share of the CPU must grow with n while the kernel's fair
/// share gives it 1/n of a saturated machine. Pure.
int HubNiceLevels(int agents);
/// Raises the calling process (before any thread starts: threads inherit it) by HubNiceLevels.
/// Without the privilege (CAP_SYS_NICE or RLIMIT_NICE) says so in one line and goes on.
void RaiseHubPriority(const std::string& program, int agents);

/// The last guard against a hang: a thread that ends the process (status 5, one line naming
/// `program`) once the main thread has not called KeepAlive for as long as it last asked. Every
/// wait of ours is bounded; this bounds the ones inside Fast DDS, e.g. a write blocked on a
/// shared-memory lock that a SIGKILLed peer held (Fast DDS 2.9 never gives that lock back).
void StartWatchdog(const std::string& program, std::chrono::milliseconds first_limit);
/// The main thread is alive and will call again (or end) within `limit`.
/// `doing` (a string that lives as long as the program) says what, for the watchdog's line.
void KeepAlive(std::chrono::milliseconds limit, const char* doing = "its main loop");

/// SIGINT and SIGTERM only set a flag; the main loop notices and ends cleanly.
void InstallStopHandlers();
bool StopRequested();
int StopSignal();

double SecondsSince(Clock::time_point start);
/// Seconds since the Unix epoch (wall clock), for times shared between processes.
double WallSeconds();

}  // namespace dsr::node
