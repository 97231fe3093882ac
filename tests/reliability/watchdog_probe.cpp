// The last guards against a hang or a crash dump, each ended with one line:
//   dsr-watchdog-probe MS        keeps its watchdog alive for MS ms, then its main thread blocks
//                                (as a write blocked on a lock a dead peer held would): status 5;
//   dsr-watchdog-probe --throw   a thread it does not catch in throws (as a Fast DDS thread
//                                does on such a lock): status 6.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>

#include "dsr/cli/options.hpp"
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

int ThrowingThread() {
  std::thread([] { throw std::runtime_error("Interprocess mutex timeout when locking (probe)"); }).join();
  return 0;  // not reached: the exception ends the process
}

}  // namespace

int main(int argc, char** argv) {
  const std::string arg = argc > 1 ? argv[1] : "300";
  return dsr::cli::RunMain("dsr-watchdog-probe",
                           [&] { return arg == "--throw" ? ThrowingThread() : StuckMainThread(std::atoi(arg.c_str())); });
}
