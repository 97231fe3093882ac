#include "dsr/node/common.hpp"

#include <sched.h>
#include <time.h>

#include <pthread.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <unistd.h>

#include <csignal>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

namespace dsr::node {

namespace {

std::chrono::milliseconds Seconds(const cli::CommandLine& cli, const std::string& name) {
  const double s = cli.get<double>(name);
  if (!(s > 0.0) || s > 86400.0)
    throw std::invalid_argument("--" + name + ": must be in (0, 86400] seconds");
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0));
}

// The value of option `name`, one of `allowed`; else "--name: expected a, b or c, got 'x'".
std::string OneOf(const cli::CommandLine& cli, const std::string& name, const std::vector<std::string>& allowed) {
  const std::string value = cli.get<std::string>(name);
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return value;
  std::string expected;
  for (size_t i = 0; i < allowed.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == allowed.size() ? " or " : ", ") + allowed[i];
  throw std::invalid_argument("--" + name + ": expected " + expected + ", got '" + value + "'");
}

// What --secure changes besides the participant's properties: two defaults that Fast DDS 2.9
// cannot combine with DDS Security. Given explicitly, they are an error rather than ignored.
void UseSecurity(const cli::CommandLine& cli, const std::string& identity, NodeOptions& o) {
  o.dds.identity = identity;
  dds::SecurityFilesOf(o.dds);  // a missing file is named now, before any DDS work
  if (o.stream.data_sharing) {
    // Fast DDS refuses data sharing on a protected topic: it would bypass the encryption.
    if (!cli.defaulted("delivery"))
      throw std::invalid_argument("--delivery data-sharing: not possible with --secure (data sharing "
                                  "bypasses DDS Security); use --delivery transport");
    o.stream.data_sharing = false;
  }
  if (o.dds.discovery == "server") {
    // Measured: with security on, the clients of a 2.9 discovery server never match an endpoint
    // (a secure discovery server came with Fast DDS 2.10).
    if (!cli.defaulted("discovery"))
      throw std::invalid_argument("--discovery server: Fast DDS 2.9 has no secure discovery server; "
                                  "use --discovery simple with --secure");
    o.dds.discovery = "simple";
  }
  // Permissions name topics, not senders: on a shared inbox an agent allowed to write it could
  // write a state under another in-neighbour's id. Its own topic per sender prevents that.
  if (o.per_receiver)
    throw std::invalid_argument("--topics per-receiver: not with --secure (on a shared inbox DDS Security "
                                "cannot tell which in-neighbour wrote a state); use --topics per-sender");
}

// --on-fault wait keeps the network alive beside a SIGKILLed process. A process killed inside
// one of Fast DDS's shared-memory locks (a data-sharing reader's notification, a shared-memory
// port) leaves it locked, and Fast DDS 2.9 throws "Interprocess mutex timeout" in the next
// process that takes it, a second or two later: measured, 2 of 6 resumed runs lost a second
// agent that way with data sharing, none of many over UDP. UDP on loopback has no such lock.
void WaitOverUdp(const cli::CommandLine& cli, NodeOptions& o) {
  if (!cli.defaulted("delivery") && o.stream.data_sharing)
    throw std::invalid_argument("--delivery data-sharing: not with --on-fault wait (a killed process can leave "
                                "its shared-memory locks held); use --delivery transport");
  if (!cli.defaulted("transport") && o.dds.transport != "udp")
    throw std::invalid_argument("--transport " + o.dds.transport + ": not with --on-fault wait (a killed process "
                                "can leave its shared-memory locks held); use --transport udp");
  o.stream.data_sharing = false;
  o.dds.transport = "udp";
}

}  // namespace

NodeOptions NodeOptionsFrom(const cli::CommandLine& cli, int processes, const std::string& identity) {
  NodeOptions o;
  o.dds.domain = cli.get<int>("domain");
  o.dds.run_id = cli.get<std::string>("run-id");
  if (cli.has("dds-profile")) o.dds.profile_file = cli.get<std::string>("dds-profile");
  o.dds.transport = cli.get<std::string>("transport");
  o.dds.participants = processes + 8;
  o.dds.discovery = cli.get<std::string>("discovery");
  o.dds.discovery_port = cli.get<int>("discovery-port");
  if (o.dds.discovery_port < 0 || o.dds.discovery_port > 65535)
    throw std::invalid_argument("--discovery-port: expected 0..65535");
  o.stream.reliable = cli.get<bool>("reliable");
  o.stream.data_sharing = OneOf(cli, "delivery", {"data-sharing", "transport"}) == "data-sharing";
  o.wait_on_fault = OneOf(cli, "on-fault", {"stop", "wait"}) == "wait";
  if (o.wait_on_fault) WaitOverUdp(cli, o);
  o.dds.secure_dir = cli.get<std::string>("secure");
  const std::string topics = OneOf(cli, "topics", {"auto", "per-receiver", "per-sender"});
  // auto: one inbox per agent, the faster layout, where it fits. DDS Security cannot tell the
  // writers of a shared inbox apart; the paused run of --on-fault wait is measured per sender,
  // which also ran faster over the UDP wait mode needs (1222 against 893 steps/s).
  o.per_receiver = topics == "per-receiver" || (topics == "auto" && o.dds.secure_dir.empty() && !o.wait_on_fault);
  if (!o.dds.secure_dir.empty()) UseSecurity(cli, identity, o);
  o.timeout = Seconds(cli, "timeout");
  o.stream.liveliness_s = std::chrono::duration<double>(Seconds(cli, "liveliness")).count();
  o.ready_timeout = Seconds(cli, "ready-timeout");
  o.expect_monitor = !cli.get<bool>("no-monitor");
  o.require_monitor = cli.get<bool>("require-monitor");
  if (o.require_monitor && !o.expect_monitor)
    throw std::invalid_argument("--require-monitor: not possible with --no-monitor");
  o.cpu_affinity = cli.get<std::string>("cpu-affinity");
  o.batch_scheduling = OneOf(cli, "scheduling", {"batch", "normal"}) == "batch";
  o.realtime = OneOf(cli, "mode", {"lockstep", "realtime"}) == "realtime";
  if (o.wait_on_fault && o.realtime)
    throw std::invalid_argument("--on-fault wait: lockstep only (a real-time network does not stop its clocks)");
  o.wait_timeout = Seconds(cli, "wait-timeout");
  o.rt_write_thread = OneOf(cli, "rt-write", {"thread", "clock"}) == "thread";
  o.rt_priority = cli.get<int>("rt-priority");
  if (o.rt_priority < 0 || o.rt_priority > 99)
    throw std::invalid_argument("--rt-priority: expected 0..99, got " + std::to_string(o.rt_priority));
  return o;
}

std::uint64_t RunFingerprint(const Scenario& scenario, const NodeOptions& options) {
  // Mode and fault policy too: a process that would stop where the others wait breaks the run.
  return scenario.Fingerprint() ^ (options.realtime ? 0x9e3779b97f4a7c15ull : 0ull) ^
         (options.wait_on_fault ? 0x5851f42d4c957f2dull : 0ull) ^ (options.per_receiver ? 0xd1b54a32d192ed03ull : 0ull);
}

namespace {
std::atomic<std::int64_t> watchdog_deadline_ns{0};  // steady clock; 0: no watchdog
std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
}  // namespace

void KeepAlive(std::chrono::milliseconds limit) {
  watchdog_deadline_ns.store(SteadyNs() + std::chrono::duration_cast<std::chrono::nanoseconds>(limit).count());
}

void StartWatchdog(const std::string& program, std::chrono::milliseconds first_limit) {
  KeepAlive(first_limit);
  std::thread([program] {
    while (true) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a bound, not a sync
      const std::int64_t late_ns = SteadyNs() - watchdog_deadline_ns.load();
      if (late_ns <= 0) continue;
      const std::string line = program + ": the main thread has been stuck past its limit (inside DDS: a "
                               "peer killed while holding a shared-memory lock?); ending the process\n";
      const ssize_t written = write(2, line.data(), line.size());
      (void)written;
      std::_Exit(5);
    }
  }).detach();
}

PauseFollower::Changes PauseFollower::Follow(const std::vector<dds::RunControl::Pause>& announced,
                                             Clock::time_point now) {
  Changes changes;
  changes.since = since_;
  for (auto followed = followed_.begin(); followed != followed_.end();) {
    const bool still = std::any_of(announced.begin(), announced.end(),
                                   [&](const dds::RunControl::Pause& p) { return p.agent == followed->first; });
    if (still) {
      ++followed;
      continue;
    }
    changes.ended.push_back(followed->second);
    followed = followed_.erase(followed);
  }
  for (const auto& pause : announced) {
    const auto followed = followed_.find(pause.agent);
    if (followed != followed_.end() && followed->second.number == pause.number) continue;
    if (followed_.empty()) since_ = now;
    followed_[pause.agent] = pause;
    changes.begun.push_back(pause);
  }
  return changes;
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

PiMutex::PiMutex(bool inherit) {
  pthread_mutexattr_t attributes;
  pthread_mutexattr_init(&attributes);
  pthread_mutexattr_setprotocol(&attributes, inherit ? PTHREAD_PRIO_INHERIT : PTHREAD_PRIO_NONE);
  pthread_mutex_init(&mutex_, &attributes);
  pthread_mutexattr_destroy(&attributes);
}

PiMutex::~PiMutex() { pthread_mutex_destroy(&mutex_); }

void PiMutex::lock() {
  const int error = pthread_mutex_lock(&mutex_);
  if (error != 0) throw std::system_error(error, std::generic_category(), "pthread_mutex_lock");
}

void PiMutex::unlock() { pthread_mutex_unlock(&mutex_); }

bool PiMutex::try_lock() { return pthread_mutex_trylock(&mutex_) == 0; }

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

void ApplyCpuAffinity(const std::string& spec, int auto_cpu) {
  if (spec == "none" || (spec == "auto" && auto_cpu < 0)) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (spec == "auto") {
    CPU_SET(static_cast<size_t>(auto_cpu % cpus), &set);
  } else {
    std::stringstream list(spec);
    for (std::string item; std::getline(list, item, ',');) {
      size_t used = 0;
      int cpu = -1;
      try {
        cpu = std::stoi(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size() || cpu < 0 || cpu >= cpus)
        throw std::invalid_argument("--cpu-affinity: expected none, auto or CPUs in 0.." +
                                    std::to_string(cpus - 1) + ", got '" + spec + "'");
      CPU_SET(static_cast<size_t>(cpu), &set);
    }
  }
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    throw std::runtime_error("--cpu-affinity " + spec + ": sched_setaffinity failed");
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
