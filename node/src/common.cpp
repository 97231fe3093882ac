#include "dsr/node/common.hpp"

#include <sched.h>
#include <unistd.h>

#include <csignal>
#include <sstream>
#include <stdexcept>

namespace dsr::node {

namespace {

std::chrono::milliseconds Seconds(const cli::CommandLine& cli, const std::string& name) {
  const double s = cli.get<double>(name);
  if (!(s > 0.0) || s > 86400.0)
    throw std::invalid_argument("--" + name + ": must be in (0, 86400] seconds");
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0));
}

}  // namespace

NodeOptions NodeOptionsFrom(const cli::CommandLine& cli, int processes) {
  NodeOptions o;
  o.dds.domain = cli.get<int>("domain");
  o.dds.run_id = cli.get<std::string>("run-id");
  if (cli.has("dds-profile")) o.dds.profile_file = cli.get<std::string>("dds-profile");
  o.dds.transport = cli.get<std::string>("transport");
  o.dds.participants = processes + 8;
  o.stream.reliable = cli.get<bool>("reliable");
  o.timeout = Seconds(cli, "timeout");
  o.ready_timeout = Seconds(cli, "ready-timeout");
  o.expect_monitor = !cli.get<bool>("no-monitor");
  o.cpu_affinity = cli.get<std::string>("cpu-affinity");
  return o;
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
