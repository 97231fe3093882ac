#include "dsr/node/scheduling.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/personality.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <iostream>
#include <system_error>
#include <vector>

namespace dsr::node {

std::string RaiseClockThreadPriority(int priority) {
  if (priority == 0) return "";
  sched_param param{};
  param.sched_priority = priority;
  // Only this thread: the DDS threads keep normal scheduling and cannot starve the machine.
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  return error == 0 ? "" : "cannot use SCHED_FIFO priority " + std::to_string(priority) + " (" +
                               std::strerror(error) + "): the clock runs with normal scheduling";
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

namespace {

// What ShareCodeLayout did, in the environment of the program it ran again: "fixed" (it turned
// the randomization off: its own to give back; a user's setarch -R, as the TSan job's, is left
// alone) or "random" (it gave it back: no early guess again, which would loop).
constexpr const char* kLayoutMarker = "DSR_CODE_LAYOUT";

// Runs the program again in this process, by its path so that the process keeps its name (the
// kernel names it after the file run: "exe" for /proc/self/exe), by /proc/self/exe if that path
// is gone (a rebuild meanwhile). Returns only if neither could run.
int RunAgain(char** argv) {
  char path[4096];
  const ssize_t length = readlink("/proc/self/exe", path, sizeof path - 1);
  if (length > 0) {
    path[length] = '\0';
    execv(path, argv);
  }
  execv("/proc/self/exe", argv);
  return errno;
}

bool Marked(const char* value) {
  const char* marker = std::getenv(kLayoutMarker);
  return marker != nullptr && std::string(marker) == value;
}

}  // namespace

// Every process on a core runs the same Fast DDS code for each sample. Mapped at the same
// addresses in each, that code finds the branch predictors (indexed by virtual address) trained
// by the process before it; randomized, each process retrains them at every wake-up. Lockstep
// grid:5x5 with the agents started one by one: 2908 steps/s shared against 2233 random
// (2026-12-24, 2-core VM, dsr-bench, docs/performance.md). Agents forked by one dsr-agent --ids
// share their parent's layout either way.
void ShareCodeLayout(const std::string& program, bool shared, char** argv) {
  const int persona = personality(0xffffffff);
  if (persona == -1) return;
  const bool fixed = (persona & ADDR_NO_RANDOMIZE) != 0;
  if (fixed == shared || (!shared && !Marked("fixed"))) return;
  const auto flags = static_cast<unsigned long>(persona);
  const auto wanted = shared ? flags | ADDR_NO_RANDOMIZE : flags & ~static_cast<unsigned long>(ADDR_NO_RANDOMIZE);
  const std::string what = std::string("--code-layout ") + (shared ? "shared" : "random");
  if (personality(wanted) == -1) {
    std::cerr << program << ": " << what << ": the kernel refused (" << std::strerror(errno)
              << "); running with the layout it has" << std::endl;
    return;
  }
  const char* before = std::getenv(kLayoutMarker);
  const std::string kept = before != nullptr ? before : "";
  setenv(kLayoutMarker, shared ? "fixed" : "random", 1);
  const int error = RunAgain(argv);
  personality(flags);
  if (before != nullptr) setenv(kLayoutMarker, kept.c_str(), 1);
  else unsetenv(kLayoutMarker);
  std::cerr << program << ": " << what << ": cannot run /proc/self/exe again (" << std::strerror(error)
            << "); running with the layout it has" << std::endl;
}

bool ArgumentsAskSharedLayout(char** argv) {
  bool random = false, secure = false, shared = false;
  for (char** arg = argv + 1; *arg != nullptr; ++arg) {
    const std::string a = *arg;
    const std::string next = arg[1] != nullptr ? arg[1] : "";
    if (a == "--config" || a.rfind("--config=", 0) == 0 || a == "--help" || a == "-h" || a == "--version")
      return false;  // the layout may be in the file; nothing to run
    if (a.rfind("--secure", 0) == 0 && a.rfind("--secure-", 0) != 0) secure = true;
    if (a == "--code-layout=random" || (a == "--code-layout" && next == "random")) random = true;
    if (a == "--code-layout=shared" || (a == "--code-layout" && next == "shared")) shared = true;
  }
  return !random && (shared || !secure);
}

void ShareCodeLayoutEarly(const std::string& program, char** argv) {
  if (!Marked("random") && ArgumentsAskSharedLayout(argv)) ShareCodeLayout(program, true, argv);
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

}  // namespace dsr::node
