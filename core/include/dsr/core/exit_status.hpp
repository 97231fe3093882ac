#pragma once
// The exit statuses of every program, one list: scripts and tests read them.

namespace dsr {

enum class ExitStatus : int {
  kSuccess = 0,
  kBadInput = 2,        ///< bad options or input; or refused: another process holds this identity
  kFailed = 3,          ///< the run failed: start barrier missed, aborted, a stall, a gap in the record
  kLeftAfterFault = 4,  ///< this process saw a peer lost and left the run
  kStuck = 5,           ///< the watchdog: the main thread was stuck (inside DDS) past its limit
  kFatal = 6,           ///< an exception escaped one of the process's threads
  kSignal = 128,        ///< stopped by a signal: the exit code is 128 + the signal
};

constexpr int ExitCode(ExitStatus status) { return static_cast<int>(status); }

}  // namespace dsr
