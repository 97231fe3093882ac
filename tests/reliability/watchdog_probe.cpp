// The last guards against a hang or a crash dump, each ended with one line:
//   dsr-watchdog-probe MS        keeps its watchdog alive for MS ms, then its main thread blocks
//                                (as a write blocked on a lock a dead peer held would): status 5;
//   dsr-watchdog-probe --throw   a thread it does not catch in throws (as a Fast DDS thread
//                                does on such a lock): status 6;
//   dsr-watchdog-probe --nearer  starts with a limit of 60 s, brings it to 0.2 s and blocks:
//                                status 5 at once, not after the minute;
//   dsr-watchdog-probe --signal  raises SIGINT while its main loop would wait 60 s: status 0
//                                when the watchdog's thread woke the loop.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>

#include "dsr/cli/options.hpp"
#include "dsr/dds/participant.hpp"
#include "dsr/node/watchdog.hpp"

namespace {

int StuckMainThread(int alive_ms) {
  dsr::node::StartWatchdog("watchdog probe", std::chrono::milliseconds(alive_ms));
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(alive_ms);
  while (std::chrono::steady_clock::now() < until) {  // the main loop, still alive
    dsr::node::KeepAlive(std::chrono::milliseconds(300));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::cout << "probe: stuck" << std::endl;
  std::this_thread::sleep_for(std::chrono::seconds(60));  // stuck: only the watchdog ends this
  return 0;
}

int NearerLimit() {
  dsr::node::StartWatchdog("watchdog probe", std::chrono::seconds(60));
  dsr::node::KeepAlive(std::chrono::milliseconds(200));
  std::cout << "probe: stuck" << std::endl;
  std::this_thread::sleep_for(std::chrono::seconds(60));  // only the watchdog ends this
  return 0;
}

int WokenBySignal() {
  dsr::node::InstallStopHandlers();
  dsr::node::StartWatchdog("watchdog probe", std::chrono::seconds(120));
  dsr::dds::Signal signal;
  const dsr::node::StopSignalWake wake([&signal] { signal.Notify(); });
  const std::uint64_t seen = signal.generation();
  std::raise(SIGINT);  // the handler only sets the flag and posts
  signal.WaitPast(seen, std::chrono::seconds(60));
  const bool woken = signal.generation() > seen;
  std::cout << (woken && dsr::node::StopSignal() == SIGINT ? "probe: woken by SIGINT" : "probe: not woken") << std::endl;
  return woken ? 0 : 1;
}

int ThrowingThread() {
  std::thread([] { throw std::runtime_error("Interprocess mutex timeout when locking (probe)"); }).join();
  return 0;  // not reached: the exception ends the process
}

}  // namespace

int main(int argc, char** argv) {
  const std::string arg = argc > 1 ? argv[1] : "300";
  return dsr::cli::RunMain("dsr-watchdog-probe", [&] {
    if (arg == "--throw") return ThrowingThread();
    if (arg == "--nearer") return NearerLimit();
    if (arg == "--signal") return WokenBySignal();
    return StuckMainThread(std::atoi(arg.c_str()));
  });
}
