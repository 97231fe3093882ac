#pragma once
// What keeps a program from hanging or ending untidily: the watchdog of its main thread, and the
// SIGINT/SIGTERM flag its main loop looks at.
#include <chrono>
#include <functional>
#include <string>
#include <utility>

namespace dsr::node {

/// The last guard against a hang: a thread that ends the process (status 5, one line naming
/// `program`) once the main thread has not called KeepAlive for as long as it last asked. Every
/// wait of ours is bounded; this bounds the ones inside Fast DDS, e.g. a write blocked on a
/// shared-memory lock that a SIGKILLed peer held (Fast DDS 2.9 never gives that lock back).
void StartWatchdog(const std::string& program, std::chrono::milliseconds first_limit);
/// The main thread is alive and will call again (or end) within `limit`.
/// `doing` (a string that lives as long as the program) says what, for the watchdog's line.
void KeepAlive(std::chrono::milliseconds limit, const char* doing = "its main loop");

/// The end of a DDS program, its entities deleted and its files written: Fast DDS's log, the
/// streams and stdio flushed, then _exit(status), without the static destructors. Those of the
/// libraries cost a few ms of CPU a process (perf: __cxa_finalize walking Fast DDS's exit
/// handlers): 60-120 ms of the 480 a 20-step grid:5x5 run spent from GO on (docs/design.md).
[[noreturn]] void EndProcess(int status);

/// SIGINT and SIGTERM only set a flag; the main loop notices and ends cleanly.
void InstallStopHandlers();
bool StopRequested();
int StopSignal();
/// After a stop signal the watchdog's thread (StartWatchdog) calls `wake` (nullptr: nothing), so
/// a main loop that waits long between looks notices the signal at once. `wake` runs on that
/// thread; setting another waits for a call under way.
void WakeOnStopSignal(std::function<void()> wake);
/// WakeOnStopSignal(wake) for its scope, nullptr after it (also when it is left by an exception).
class StopSignalWake {
 public:
  explicit StopSignalWake(std::function<void()> wake) { WakeOnStopSignal(std::move(wake)); }
  ~StopSignalWake() { WakeOnStopSignal(nullptr); }
  StopSignalWake(const StopSignalWake&) = delete;
  StopSignalWake& operator=(const StopSignalWake&) = delete;
};

}  // namespace dsr::node
