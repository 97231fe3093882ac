#include "dsr/node/watchdog.hpp"

#include <semaphore.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <iostream>
#include <thread>

#include <fastdds/dds/log/Log.hpp>

#include "dsr/core/exit_status.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/sync/mutex.hpp"

namespace dsr::node {

namespace {
std::atomic<std::int64_t> watchdog_deadline_ns{0};  // steady clock; 0: no watchdog
std::atomic<std::int64_t> watchdog_since_ns{0};     // when the main thread last said it was alive
std::atomic<const char*> watchdog_doing{"its start"};
std::atomic<int> stop_signal{0};
std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// What wakes the watchdog's thread before the deadline it sleeps to: a stop signal (posted by
// the handler, which may do no more than that: sem_post is async-signal-safe) or a KeepAlive that
// brought the deadline nearer. A token more than needed is one more look at the deadline.
struct WatchdogPosts {
  sem_t semaphore;
  WatchdogPosts() { sem_init(&semaphore, 0, 0); }
} watchdog_posts;

// The wake-up of the main loop after a stop signal (WakeOnStopSignal), called by the watchdog.
sync::Mutex stop_wake_mutex;
std::function<void()> stop_wake GUARDED_BY(stop_wake_mutex);

void ForwardStopSignal() EXCLUDES(stop_wake_mutex) {
  if (stop_signal.load() == 0) return;
  sync::MutexLock lock(stop_wake_mutex);
  if (stop_wake) stop_wake();
}

// Waits until `deadline_ns` or a post; true after a post.
bool WaitForPost(std::int64_t deadline_ns) {
  const timespec until{static_cast<time_t>(deadline_ns / 1000000000), static_cast<long>(deadline_ns % 1000000000)};
  while (sem_clockwait(&watchdog_posts.semaphore, CLOCK_MONOTONIC, &until) != 0)
    if (errno != EINTR) return false;
  return true;
}

extern "C" void OnStopSignal(int signal) {
  const int saved_errno = errno;
  stop_signal.store(signal);
  sem_post(&watchdog_posts.semaphore);
  errno = saved_errno;
}
}  // namespace

void KeepAlive(std::chrono::milliseconds limit, const char* doing) {
  const std::int64_t now = SteadyNs();
  const std::int64_t deadline = now + std::chrono::duration_cast<std::chrono::nanoseconds>(limit).count();
  watchdog_doing.store(doing);
  watchdog_since_ns.store(now);
  if (deadline < watchdog_deadline_ns.exchange(deadline)) sem_post(&watchdog_posts.semaphore);
}

void StartWatchdog(const std::string& program, std::chrono::milliseconds first_limit) {
  KeepAlive(first_limit, "its start");
  std::thread([program] {
    // It sleeps until the deadline it last saw: a KeepAlive that moves the deadline later is seen
    // then, one that brings it nearer posts. Waking every second instead cost 400 agents 400
    // wake-ups a second (0.2-0.5 us of each agent-step of grid:20x20 on the 2-core VM).
    while (true) {
      const std::int64_t deadline = watchdog_deadline_ns.load();
      if (SteadyNs() < deadline) {
        if (WaitForPost(deadline + 1000000)) ForwardStopSignal();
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

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopRequested() { return stop_signal.load() != 0; }
int StopSignal() { return stop_signal.load(); }

void WakeOnStopSignal(std::function<void()> wake) {
  sync::MutexLock lock(stop_wake_mutex);
  stop_wake = std::move(wake);
}

void EndProcess(int status) {
  eprosima::fastdds::dds::Log::Flush();
  std::cout.flush();
  std::cerr.flush();
  std::clog.flush();
  std::fflush(nullptr);
  std::_Exit(status);
}

}  // namespace dsr::node
