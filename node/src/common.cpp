#include "dsr/node/common.hpp"

#include "dsr/core/exit_status.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <time.h>

#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <cerrno>
#include <cstring>
#include <unistd.h>

#include <csignal>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include "dsr/protocol/participant_ids.hpp"

namespace dsr::node {

namespace {
// Ids past the layout in a run's claim, for a second process of one identity (dds::DdsOptions::spare_id).
constexpr int kSpareParticipantIds = 8;
}  // namespace

std::unique_ptr<dds::PortClaim> ClaimRunPorts(NodeOptions& options, const Graph& graph) {
  if (options.dds.discovery != dds::Discovery::kGraph || !options.dds.profile_file.empty()) return nullptr;
  // Over several hosts every host must give a participant the same ports: the domain's first block.
  const int first_id = options.dds.placement.SpansHosts() ? 0 : -1;
  const int ids = dds::LayoutOf(options.dds, graph.size()).Count();
  auto claim = std::make_unique<dds::PortClaim>(options.dds.domain, options.dds.run_id, ids + kSpareParticipantIds,
                                                first_id);
  options.dds.first_id = claim->first_id();
  options.dds.claim_file = claim->file();
  options.dds.spare_id = ids;
  return claim;
}

std::uint64_t RunFingerprint(const Scenario& scenario, const NodeOptions& options) {
  // Mode and fault policy too: a process that would stop where the others wait breaks the run.
  // --interop too: a process started without it but with the same layout by explicit options
  // is named at the start barrier instead of quietly making the run's promise to other DDS untrue.
  // The hubs' blocks too: a process of another layout would talk to the wrong participants.
  return scenario.Fingerprint() ^ (options.realtime ? 0x9e3779b97f4a7c15ull : 0ull) ^
         (options.wait_on_fault ? 0x5851f42d4c957f2dull : 0ull) ^ (options.per_receiver ? 0xd1b54a32d192ed03ull : 0ull) ^
         (options.interop ? 0x2545f4914f6cdd1dull : 0ull) ^
         static_cast<std::uint64_t>(options.dds.agents_per_hub) * 0xbf58476d1ce4e5b9ull;
}

namespace {
std::atomic<std::int64_t> watchdog_deadline_ns{0};  // steady clock; 0: no watchdog
std::atomic<std::int64_t> watchdog_since_ns{0};     // when the main thread last said it was alive
std::atomic<const char*> watchdog_doing{"its start"};
std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
}  // namespace

void KeepAlive(std::chrono::milliseconds limit, const char* doing) {
  const std::int64_t now = SteadyNs();
  watchdog_doing.store(doing);
  watchdog_since_ns.store(now);
  watchdog_deadline_ns.store(now + std::chrono::duration_cast<std::chrono::nanoseconds>(limit).count());
}

void StartWatchdog(const std::string& program, std::chrono::milliseconds first_limit) {
  KeepAlive(first_limit, "its start");
  std::thread([program] {
    // It sleeps until the deadline it last saw, at most a second: a KeepAlive moves the deadline,
    // not this thread (looking every 200 ms, 400 agents' watchdogs woke 2 000 times a second).
    constexpr std::int64_t kLongestSleepNs = 1000000000;
    while (true) {
      const std::int64_t late_ns = SteadyNs() - watchdog_deadline_ns.load();
      if (late_ns < 0) {
        std::this_thread::sleep_for(std::chrono::nanoseconds(std::min(-late_ns + 1000000, kLongestSleepNs)));
        continue;
      }
      const double stuck_s = static_cast<double>(SteadyNs() - watchdog_since_ns.load()) / 1e9;
      const std::string line = program + ": the main thread has been stuck past its limit (" +
                               std::to_string(static_cast<int>(stuck_s)) + " s in " + watchdog_doing.load() +
                               "); ending the process\n";
      const ssize_t written = write(2, line.data(), line.size());
      (void)written;
      std::_Exit(ExitCode(ExitStatus::kStuck));
    }
  }).detach();
}

void CustodyPublisher::Publish(std::uint32_t pause, std::uint32_t agent, const HeldState& held) {
  dsr_msgs::Custody c;
  c.run_id(participant_.run_hash());
  c.pause(pause);
  c.agent(agent);
  c.holder(static_cast<std::uint32_t>(held.holder));
  c.held(held.any);
  c.step(held.state.k);
  c.z(held.state.z);
  c.z_prev(held.state.z_prev);
  c.v_prev(held.state.v_prev);
  c.first(held.first);
  c.values().assign(held.values.begin(), held.values.end());
  if (!writer_)
    writer_ = std::make_unique<dds::Writer<dsr_msgs::CustodyPubSubType>>(participant_, "custody", dds::ControlWriterQos());
  writer_->Write(c);
}

std::string RaiseClockThreadPriority(int priority) {
  if (priority == 0) return "";
  sched_param param{};
  param.sched_priority = priority;
  // Only this thread: the DDS threads keep normal scheduling and cannot starve the machine.
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  return error == 0 ? "" : "cannot use SCHED_FIFO priority " + std::to_string(priority) + " (" +
                               std::strerror(error) + "): the clock runs with normal scheduling";
}

void SleepUntilWallNs(std::int64_t ns) {
  timespec when{};
  when.tv_sec = static_cast<time_t>(ns / 1000000000);
  when.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &when, nullptr) == EINTR) {
  }
}

std::int64_t WallNs() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
}

int AllowedCpuCount() { return static_cast<int>(AllowedCpus().size()); }

void ApplyCpuAffinity(const CpuAffinity& affinity, int auto_cpu) {
  using Kind = CpuAffinity::Kind;
  if (affinity.kind == Kind::kNone || (affinity.kind == Kind::kAuto && auto_cpu < 0)) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (affinity.kind == Kind::kAuto) {
    // The k-th CPU this process may use, not CPU k: in a container's cpuset CPU 0 may be absent.
    const std::vector<int> allowed = AllowedCpus();
    CPU_SET(static_cast<size_t>(allowed[static_cast<size_t>(auto_cpu) % allowed.size()]), &set);
  } else {
    for (const int cpu : affinity.cpus) CPU_SET(static_cast<size_t>(cpu), &set);
  }
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    throw std::runtime_error("--cpu-affinity " + affinity.text + ": sched_setaffinity failed");
}

// 25 processes on 2 cores: a sample's write wakes its reader's thread, and under SCHED_OTHER the
// woken thread preempts the writer, which then resumes only to wake the next reader. Under
// SCHED_BATCH wake-ups do not preempt: the writer finishes the step's writes, and a reader woken
// once finds several samples. Measured on grid:5x5 lockstep, per receiver: 1736-1853 against
// 1546-1638 steps/s over six alternating runs; per sender 1240-1525 against 963-1383 (four).
void ApplyScheduling(bool batch) {
  if (!batch) return;
  sched_param param{};
  if (sched_setscheduler(0, SCHED_BATCH, &param) != 0)
    throw std::runtime_error(std::string("--scheduling batch: sched_setscheduler failed (") + std::strerror(errno) + ")");
}

// Measured on grid:10x10 lockstep (2026-12-22, 2-core VM, 8 s of a graph-discovery run): the
// monitor took 53 ticks of CPU, the source 17, an agent 17-18, so the monitor needs about 0.03
// of an agent's CPU per agent it serves. Twice that, as a weight: the kernel's weights grow
// 1.25 times a nice level. grid:20x20 (402 processes) ran to its end only with the hubs raised
// (nice -15); at equal nice the monitor fell silent for 10 s at a time.
int HubNiceLevels(int agents) {
  constexpr double kHubWeightPerAgent = 0.06;
  const double levels = std::log(kHubWeightPerAgent * agents) / std::log(1.25);
  return static_cast<int>(std::lround(std::clamp(levels, 0.0, 20.0)));
}

void RaiseHubPriority(const std::string& program, int agents) {
  const int levels = HubNiceLevels(agents);
  if (levels == 0) return;
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, 0);
  if (errno != 0) return;
  if (setpriority(PRIO_PROCESS, 0, now - levels) != 0)
    std::cerr << program << ": cannot raise its CPU priority by " << levels << " nice levels for " << agents
              << " agents (" << std::strerror(errno) << "; needs CAP_SYS_NICE or RLIMIT_NICE): on a saturated "
              << "machine it may fall behind" << std::endl;
}

namespace {
std::atomic<int> stop_signal{0};
extern "C" void OnStopSignal(int signal) { stop_signal.store(signal); }
}  // namespace

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopRequested() { return stop_signal.load() != 0; }
int StopSignal() { return stop_signal.load(); }

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace dsr::node
