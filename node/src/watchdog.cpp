#include "dsr/node/watchdog.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <thread>

#include <fastdds/dds/log/Log.hpp>

#include "dsr/core/exit_status.hpp"
#include "dsr/node/clock.hpp"

namespace dsr::node {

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

void EndProcess(int status) {
  eprosima::fastdds::dds::Log::Flush();
  std::cout.flush();
  std::cerr.flush();
  std::clog.flush();
  std::fflush(nullptr);
  std::_Exit(status);
}

}  // namespace dsr::node
