// A process whose main thread gets stuck: it keeps its watchdog alive for --alive-ms, then blocks
// (as a write blocked on a lock a dead peer held would). The watchdog must end it with status 5.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include "dsr/node/common.hpp"

int main(int argc, char** argv) {
  const int alive_ms = argc > 1 ? std::atoi(argv[1]) : 300;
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
