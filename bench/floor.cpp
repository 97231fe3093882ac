// dsr-floor: the lockstep of the same network and the same law without any middleware, the floor
// the distributed rows of dsr-bench are set against. One process per agent (forked), each agent's
// states in a ring of a POSIX shared-memory segment with its step sequence number, futex
// wake-ups on that number: an agent waits for its in-neighbours' step k, steps with the project's
// DsrAgentLaw, computes Zs[k] itself as the source does (the scenario's profile), publishes step
// k + 1 and wakes whoever waits. It prints the slowest agent's steps/s, the CPU per agent-step,
// the threads of an agent process, and whether every agent's trajectory is bit-identical to the
// reference simulator's (dsr::Simulate, as dsr-sim): status 1 if not. Every wait is bounded
// (--timeout for a neighbour's step, --ready-timeout for the start); an agent that dies ends
// the run with one line naming it and status 1, SIGINT or SIGTERM with 128 + the signal.
#include <linux/futex.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/core/delivery.hpp"
#include "dsr/core/dsr_law.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/partition.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/trajectory.hpp"
#include "dsr/support/fork.hpp"
#include "floor_ring.hpp"

namespace {

using dsr::bench::BitsHash;
using dsr::bench::FloorRing;

// Every futex wait is cut into slices this long, so that a deadline is checked between them.
constexpr long kWaitSliceNs = 100'000'000;
// The parent's look at its children, the start barrier and the agents' progress.
constexpr long kParentSliceNs = 20'000'000;

std::int64_t MonotonicNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

std::int64_t CpuNs(const rusage& u) {
  return (static_cast<std::int64_t>(u.ru_utime.tv_sec) + u.ru_stime.tv_sec) * 1'000'000'000 +
         (static_cast<std::int64_t>(u.ru_utime.tv_usec) + u.ru_stime.tv_usec) * 1000;
}

// Shared between processes: FUTEX_WAIT and FUTEX_WAKE without _PRIVATE.
void FutexWait(std::atomic<std::uint32_t>& word, std::uint32_t seen, long ns) {
  const timespec slice{0, ns};
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT, seen, &slice, nullptr, 0);
}
void FutexWakeAll(std::atomic<std::uint32_t>& word) {
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE, INT_MAX, nullptr, nullptr, 0);
}

static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "futex words must be plain 32-bit words");

// The segment's header: the start barrier and the start time.
struct Header {
  std::atomic<std::uint32_t> ready;  // agents set up, waiting for go
  std::atomic<std::uint32_t> go;     // 1: step
  std::int64_t go_ns;                // CLOCK_MONOTONIC when go was set
};

// One agent's sequence number and what it reports at its end, a cache line of its own.
struct alignas(64) AgentControl {
  std::atomic<std::uint32_t> published;  // the last step in the ring (the futex word)
  std::atomic<std::uint32_t> waiters;    // processes in a wait on `published`: wake only then
  std::int64_t end_ns;                   // CLOCK_MONOTONIC after the last step
  std::int64_t stepping_cpu_ns;          // user + system from go to the last step
  std::uint64_t hash;                    // BitsHash of Z_i[0..N]
  double final_z;
  std::int32_t threads;                  // Threads: of /proc/self/status at the end
};

// The segment: the header, every agent's control line, every agent's ring (a whole number of
// cache lines each) and, with --csv, every agent's trajectory.
class Segment {
 public:
  Segment(int agents, int depth, std::int64_t steps, bool record)
      : agents_(agents), ring_stride_((static_cast<size_t>(depth) * sizeof(double) + 63) / 64 * 64 / sizeof(double)),
        steps_(steps) {
    controls_at_ = 64;
    rings_at_ = controls_at_ + static_cast<size_t>(agents) * sizeof(AgentControl);
    record_at_ = rings_at_ + static_cast<size_t>(agents) * ring_stride_ * sizeof(double);
    bytes_ = record_at_ + (record ? static_cast<size_t>(agents) * static_cast<size_t>(steps + 1) * sizeof(double) : 0);
    if (bytes_ > (size_t{1} << 30))
      throw std::invalid_argument("--csv: the trajectory of " + std::to_string(agents) + " agents over " +
                                  std::to_string(steps) + " steps needs more than 1 GiB of shared memory");
    // A name of this run alone, unlinked as soon as it is mapped: the agents are forked with
    // the mapping, so nothing is left in /dev/shm however dsr-floor ends, even by SIGKILL.
    name_ = "/dsr-floor-" + std::to_string(getpid()) + "-" + std::to_string(MonotonicNs());
    const int fd = shm_open(name_.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
    if (fd < 0) throw std::runtime_error("shm_open " + name_ + ": " + std::strerror(errno));
    void* base = MAP_FAILED;
    if (ftruncate(fd, static_cast<off_t>(bytes_)) == 0)
      base = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    const int error = errno;
    close(fd);
    shm_unlink(name_.c_str());
    if (base == MAP_FAILED)
      throw std::runtime_error("shared memory " + name_ + " of " + std::to_string(bytes_) + " bytes: " + std::strerror(error));
    base_ = static_cast<char*>(base);
    new (base_) Header{};
    for (int i = 0; i < agents; ++i) new (&control(i)) AgentControl{};
  }
  ~Segment() { munmap(base_, bytes_); }
  Segment(const Segment&) = delete;
  Segment& operator=(const Segment&) = delete;

  Header& header() { return *reinterpret_cast<Header*>(base_); }
  AgentControl& control(int i) { return reinterpret_cast<AgentControl*>(base_ + controls_at_)[i]; }
  double* ring(int i) { return reinterpret_cast<double*>(base_ + rings_at_) + static_cast<size_t>(i) * ring_stride_; }
  double* record(int i) {
    return reinterpret_cast<double*>(base_ + record_at_) + static_cast<size_t>(i) * static_cast<size_t>(steps_ + 1);
  }
  const std::string& name() const { return name_; }

 private:
  int agents_;
  size_t ring_stride_;
  std::int64_t steps_;
  size_t controls_at_ = 0, rings_at_ = 0, record_at_ = 0, bytes_ = 0;
  std::string name_;
  char* base_ = nullptr;
};

struct FloorOptions {
  dsr::Scenario scenario;
  std::string csv;
  dsr::config::CpuAffinity affinity;
  bool batch = true;
  std::int64_t timeout_ns = 0;        // the longest wait for one neighbour's step
  std::int64_t ready_timeout_ns = 0;  // the longest wait for the start barrier
};

int ThreadsOfSelf() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

// An agent's process, from fork to _exit: the status is its exit code.
class FloorAgent {
 public:
  FloorAgent(const FloorOptions& o, Segment& segment, const FloorRing& ring, int id)
      : o_(o), s_(o.scenario), segment_(segment), ring_(ring), id_(id),
        row_(s_.graph.row(id)),
        law_(row_, s_.gains, s_.graph.initial()[static_cast<size_t>(id - 1)]),
        listeners_(s_.graph.Listeners(id)),
        neighbour_z_(row_.in.size()),
        own_(segment.control(id - 1)),
        own_ring_(segment.ring(id - 1)),
        record_(o.csv.empty() ? nullptr : segment.record(id - 1)) {
    if (!s_.delivery.Immediate()) {
      for (const dsr::InLink& link : row_.in) lanes_.emplace_back(s_.delivery, id, link.from);
      source_lane_.emplace_back(s_.delivery, id, 0);
    }
  }

  int Run() {
    Place();
    Header& h = segment_.header();
    h.ready.fetch_add(1);
    FutexWakeAll(h.ready);
    const std::int64_t wait_go_until = MonotonicNs() + o_.ready_timeout_ns;
    while (h.go.load() == 0) {
      if (MonotonicNs() > wait_go_until) return Fail("no go from dsr-floor within --ready-timeout");
      FutexWait(h.go, 0, kWaitSliceNs);
    }
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    hash_.Add(law_.state().z);
    if (record_) record_[0] = law_.state().z;
    for (std::int64_t k = 0; k < s_.steps; ++k) {
      if (!Gather(k)) return 1;
      const double z = law_.Step(neighbour_z_.data(), Zs(k));
      if (!Publish(k + 1, z)) return 1;
    }
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    own_.end_ns = MonotonicNs();
    own_.stepping_cpu_ns = CpuNs(after) - CpuNs(before);
    own_.hash = hash_.value();
    own_.final_z = law_.state().z;
    own_.threads = ThreadsOfSelf();
    return 0;
  }

 private:
  // "auto" as an agent applies it: its part of the graph split into as many parts as this process
  // may use CPUs, on the k-th of those CPUs.
  int AutoCpu() const {
    const std::vector<int> allowed = dsr::config::AllowedCpus();
    const int part = dsr::PartitionAgents(s_.graph, static_cast<int>(allowed.size()))[static_cast<size_t>(id_ - 1)];
    return allowed[static_cast<size_t>(part) % allowed.size()];
  }

  // --cpu-affinity as the agents of a distributed run apply it ("auto": neighbours on one core);
  // SCHED_BATCH only when asked for (FloorOptions::batch).
  void Place() {
    using Kind = dsr::config::CpuAffinity::Kind;
    if (o_.affinity.kind != Kind::kNone) {
      cpu_set_t set;
      CPU_ZERO(&set);
      if (o_.affinity.kind == Kind::kAuto)
        CPU_SET(static_cast<size_t>(AutoCpu()), &set);
      else
        for (const int cpu : o_.affinity.cpus) CPU_SET(static_cast<size_t>(cpu), &set);
      if (sched_setaffinity(0, sizeof set, &set) != 0) std::fprintf(stderr, "dsr-floor: agent %d: sched_setaffinity failed\n", id_);
    }
    if (o_.batch) {
      sched_param param{};
      if (sched_setscheduler(0, SCHED_BATCH, &param) != 0)
        std::fprintf(stderr, "dsr-floor: agent %d: SCHED_BATCH refused (%s)\n", id_, std::strerror(errno));
    }
  }

  // Waits until agent `other` has published step `step`; false past --timeout.
  bool AwaitPublished(int other, std::int64_t step, const char* why) {
    if (step <= 0) return true;  // step 0 is in every ring from the start
    AgentControl& c = segment_.control(other - 1);
    const auto target = static_cast<std::uint32_t>(step);
    if (c.published.load(std::memory_order_acquire) >= target) return true;
    c.waiters.fetch_add(1);
    std::uint32_t seen = c.published.load();
    std::int64_t deadline = MonotonicNs() + o_.timeout_ns;
    std::uint32_t progress = seen;
    bool ok = true;
    while (seen < target) {
      FutexWait(c.published, seen, kWaitSliceNs);
      seen = c.published.load();
      if (seen != progress) {
        progress = seen;
        deadline = MonotonicNs() + o_.timeout_ns;  // it is moving: wait on
      } else if (MonotonicNs() > deadline) {
        Fail("agent " + std::to_string(other) + " did not publish step " + std::to_string(step) + " (" + why +
             ") within --timeout; it is at step " + std::to_string(seen));
        ok = false;
        break;
      }
    }
    c.waiters.fetch_sub(1);
    return ok;
  }

  // The in-neighbours' states agent id_ uses at step k, in row order.
  bool Gather(std::int64_t k) {
    if (lanes_.empty()) {
      for (size_t m = 0; m < row_.in.size(); ++m) {
        const int from = row_.in[m].from;
        if (!AwaitPublished(from, k, "an input")) return false;
        neighbour_z_[m] = segment_.ring(from - 1)[ring_.Slot(k)];
      }
      return true;
    }
    const std::int64_t needed = ring_.NeededBefore(k);
    for (size_t m = 0; m < row_.in.size(); ++m) {
      const int from = row_.in[m].from;
      dsr::DelayLine& lane = lanes_[m];
      for (std::int64_t step = lane.pushed_through() + 1; step <= needed; ++step) {
        if (!AwaitPublished(from, step, "an input")) return false;
        lane.Push(step, segment_.ring(from - 1)[ring_.Slot(step)]);
      }
      neighbour_z_[m] = lane.At(k);
    }
    return true;
  }

  // Zs[k] as this agent receives it: the source's profile, through the delivery model if any.
  double Zs(std::int64_t k) {
    const double zs = s_.profile.At(k, s_.dt);
    if (source_lane_.empty()) return zs;
    source_lane_.front().Push(k, zs);
    return source_lane_.front().At(k);
  }

  bool Publish(std::int64_t step, double z) {
    for (int listener : listeners_)
      if (!AwaitPublished(listener, ring_.ListenersBefore(step), "reading the slot to be overwritten")) return false;
    own_ring_[ring_.Slot(step)] = z;
    if (record_) record_[step] = z;
    hash_.Add(z);
    own_.published.store(static_cast<std::uint32_t>(step));  // seq_cst: ordered before the read of waiters
    if (own_.waiters.load() != 0) FutexWakeAll(own_.published);
    return true;
  }

  int Fail(const std::string& why) {
    std::fprintf(stderr, "dsr-floor: agent %d: %s\n", id_, why.c_str());
    return 1;
  }

  const FloorOptions& o_;
  const dsr::Scenario& s_;
  Segment& segment_;
  const FloorRing& ring_;
  const int id_;
  const dsr::AgentRow& row_;
  dsr::DsrAgentLaw law_;
  const std::vector<int> listeners_;
  std::vector<double> neighbour_z_;
  std::vector<dsr::DelayLine> lanes_;        // with a delivery model: one per in-neighbour
  std::vector<dsr::DelayLine> source_lane_;  // and one for Zs
  AgentControl& own_;
  double* own_ring_;
  double* record_;
  BitsHash hash_;
};

// The parent: forks the agents, opens the barrier, watches them, reads their results.
class Floor {
 public:
  explicit Floor(const FloorOptions& o)
      : o_(o), n_(o.scenario.graph.size()),
        ring_(FloorRing::DepthFor(o.scenario.delivery.MinDelay()), o.scenario.delivery.MinDelay()),
        segment_(n_, ring_.depth(), o.scenario.steps, !o.csv.empty()) {
    for (int i = 0; i < n_; ++i) {
      segment_.ring(i)[0] = o.scenario.graph.initial()[static_cast<size_t>(i)];  // step 0, known to all
      segment_.control(i).published.store(0);
    }
  }

  int Run() {
    sigset_t handled;
    sigemptyset(&handled);
    sigaddset(&handled, SIGCHLD);
    sigaddset(&handled, SIGINT);
    sigaddset(&handled, SIGTERM);
    sigprocmask(SIG_BLOCK, &handled, nullptr);  // taken by sigtimedwait below, never by a handler
    std::cout << std::flush;
    std::cerr << std::flush;
    for (int id = 1; id <= n_; ++id) {
      const pid_t pid = dsr::support::ForkTiedToParent(handled, SIGKILL);  // never outliving dsr-floor
      if (pid < 0) return Stop("fork failed for agent " + std::to_string(id) + ": " + std::strerror(errno), 1);
      if (pid == 0) {
        int status = 1;
        try {
          status = FloorAgent(o_, segment_, ring_, id).Run();
        } catch (const std::exception& e) {
          std::fprintf(stderr, "dsr-floor: agent %d: %s\n", id, e.what());
        }
        _exit(status);
      }
      children_.push_back({pid, id, -1, 0});
    }
    const int status = Watch(handled);
    return status != 0 ? status : Report();
  }

 private:
  struct ChildProcess {
    pid_t pid;
    int id;
    int status;  // -1 while running
    std::int64_t cpu_ns;
  };

  // Until every agent has ended: 0, or the exit status of a failed run (the agents killed).
  int Watch(const sigset_t& handled) {
    Header& h = segment_.header();
    const std::int64_t started = MonotonicNs();
    std::int64_t last_progress_ns = started;
    std::uint64_t last_sum = 0;
    size_t running = children_.size();
    while (running > 0) {
      const timespec slice{0, kParentSliceNs};
      siginfo_t info{};
      const int signal = sigtimedwait(&handled, &info, &slice);
      if (signal == SIGINT || signal == SIGTERM)
        return Stop(std::string(signal == SIGINT ? "SIGINT" : "SIGTERM") + ": stopped", 128 + signal);
      for (ChildProcess& c : children_) {
        if (c.status >= 0) continue;
        int raw = 0;
        rusage usage{};
        if (wait4(c.pid, &raw, WNOHANG, &usage) != c.pid) continue;
        --running;
        c.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
        c.cpu_ns = CpuNs(usage);
        if (c.status != 0)
          return Stop("agent " + std::to_string(c.id) + (WIFEXITED(raw) ? " exited with status " + std::to_string(c.status)
                                                                         : " was killed by signal " + std::to_string(WTERMSIG(raw))) +
                          " at step " + std::to_string(segment_.control(c.id - 1).published.load()),
                      1);
      }
      const std::int64_t now = MonotonicNs();
      if (h.go.load() == 0) {
        if (h.ready.load() == static_cast<std::uint32_t>(n_)) {
          h.go_ns = MonotonicNs();
          h.go.store(1);
          FutexWakeAll(h.go);
          last_progress_ns = now;
        } else if (now - started > o_.ready_timeout_ns) {
          return Stop(std::to_string(h.ready.load()) + " of " + std::to_string(n_) + " agents ready within --ready-timeout", 1);
        }
        continue;
      }
      std::uint64_t sum = 0;
      for (int i = 0; i < n_; ++i) sum += segment_.control(i).published.load();
      if (sum != last_sum) {
        last_sum = sum;
        last_progress_ns = now;
      } else if (now - last_progress_ns > 2 * o_.timeout_ns) {
        return Stop("no agent stepped for twice --timeout", 1);
      }
    }
    return 0;
  }

  // Ends every agent still running, by its pid, and says why.
  int Stop(const std::string& why, int status) {
    std::cerr << "dsr-floor: " << why << "; ending the agents" << std::endl;
    for (ChildProcess& c : children_)
      if (c.status < 0) kill(c.pid, SIGKILL);
    for (ChildProcess& c : children_)
      if (c.status < 0) waitpid(c.pid, nullptr, 0);  // SIGKILLed: ends at once
    return status;
  }

  int Report() {
    const dsr::Scenario& s = o_.scenario;
    const std::int64_t go_ns = segment_.header().go_ns;
    double slowest = 0, fastest = 0;
    std::int64_t stepping_cpu_ns = 0, total_cpu_ns = 0;
    int threads = 0;
    for (int i = 0; i < n_; ++i) {
      const AgentControl& c = segment_.control(i);
      const double rate = static_cast<double>(s.steps) / (1e-9 * static_cast<double>(c.end_ns - go_ns));
      slowest = i == 0 ? rate : std::min(slowest, rate);
      fastest = std::max(fastest, rate);
      stepping_cpu_ns += c.stepping_cpu_ns;
      threads = std::max(threads, c.threads);
    }
    for (const ChildProcess& c : children_) total_cpu_ns += c.cpu_ns;
    const double agent_steps = static_cast<double>(n_) * static_cast<double>(s.steps);
    const bool identical = MatchesReference();
    if (!o_.csv.empty()) WriteCsv();
    std::cout << "dsr-floor: " << s.graph.name() << ", " << n_ << " agent processes, " << s.steps
              << " lockstep steps over POSIX shared memory and futexes, no middleware\n"
              << "floor steps/s: " << dsr::FormatShort(slowest) << " (the slowest agent; the fastest "
              << dsr::FormatShort(fastest) << ")\n"
              << "floor CPU per agent-step: " << Microseconds(stepping_cpu_ns, agent_steps)
              << " us (while stepping; " << Microseconds(total_cpu_ns, agent_steps)
              << " us with each process's start-up, from wait4)\n"
              << "floor threads per agent process: " << threads << "\n"
              << "floor bit-identical to the reference simulator: " << (identical ? "yes" : "NO") << std::endl;
    return identical ? 0 : 1;
  }

  static std::string Microseconds(std::int64_t ns, double count) {
    return dsr::FormatShort(1e-3 * static_cast<double>(ns) / count);
  }

  // Every agent's trajectory (its hash) and final state against dsr::Simulate's, bit for bit.
  bool MatchesReference() {
    std::vector<BitsHash> hashes(static_cast<size_t>(n_));
    std::vector<double> final_z;
    dsr::Simulate(o_.scenario, [&](long long, double, const std::vector<double>& z) {
      for (int i = 0; i < n_; ++i) hashes[static_cast<size_t>(i)].Add(z[static_cast<size_t>(i)]);
      final_z = z;
    });
    bool identical = true;
    for (int i = 0; i < n_; ++i) {
      const AgentControl& c = segment_.control(i);
      const double expected = final_z[static_cast<size_t>(i)];
      if (c.hash == hashes[static_cast<size_t>(i)].value() && std::memcmp(&c.final_z, &expected, sizeof expected) == 0)
        continue;
      if (identical)
        std::cerr << "dsr-floor: agent " << i + 1 << " differs from the reference simulator: final state "
                  << dsr::FormatExact(c.final_z) << " against " << dsr::FormatExact(expected) << std::endl;
      identical = false;
    }
    return identical;
  }

  // The trajectory CSV, dsr-sim's contract: step, t, Zs, Z_1..Z_n.
  void WriteCsv() {
    const dsr::Scenario& s = o_.scenario;
    dsr::Trajectory t;
    t.dt = s.dt;
    for (std::int64_t k = 0; k <= s.steps; ++k) {
      t.zs.push_back(s.profile.At(k, s.dt));
      std::vector<double> z(static_cast<size_t>(n_));
      for (int i = 0; i < n_; ++i) z[static_cast<size_t>(i)] = segment_.record(i)[k];
      t.z.push_back(std::move(z));
    }
    dsr::WriteFileAtomically(o_.csv, [&](std::ostream& out) { dsr::WriteCsv(t, out); });
  }

  const FloorOptions& o_;
  const int n_;
  const FloorRing ring_;
  Segment segment_;
  std::vector<ChildProcess> children_;
};

std::int64_t Nanoseconds(std::chrono::milliseconds ms) { return static_cast<std::int64_t>(ms.count()) * 1'000'000; }

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-floor", [&] {
    dsr::cli::CommandLine cli("dsr-floor",
                              "the lockstep of the same network and law without middleware: one process per "
                              "agent, POSIX shared memory and futexes");
    const dsr::cli::FloorProgramOptionTable& own = dsr::cli::FloorProgramOptionRows();
    own.Declare(cli);
    if (!cli.Parse(argc, argv)) return 0;
    const dsr::config::RunSettings run = cli.run();
    if (run.mode != dsr::config::Mode::kLockstep) throw std::invalid_argument("--mode: dsr-floor runs the lockstep only");
    FloorOptions o{cli.BuildScenario(), own.csv.From(cli).value_or(""), run.cpu_affinity,
                   // Normal scheduling unless --scheduling batch is given: under SCHED_BATCH the
                   // futex hand-offs between agents pinned to one core were several times slower
                   // (grid:3x3: 750-1220 against 6200-11900 steps/s, 2026-12-17).
                   run.given.scheduling && run.scheduling == dsr::config::Scheduling::kBatch,
                   Nanoseconds(run.timeout), Nanoseconds(run.ready_timeout)};
    if (o.scenario.steps > UINT32_MAX - 1) throw std::invalid_argument("--steps: dsr-floor counts steps in 32 bits");
    return Floor(o).Run();
  });
}
