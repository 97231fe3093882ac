#pragma once
// What every protocol machine asks of its adapter besides publishing samples: lines to print,
// control messages to send, and the end of the process.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/exit_status.hpp"

namespace dsr::protocol {

/// A line for the process's log: stdout (progress) or stderr (problems).
struct LogLine {
  enum class Stream { kOut, kErr };
  Stream stream = Stream::kOut;
  std::string text;
};

/// A message on the run-control topics (dds::RunControl), up or down depending on the sender.
struct ControlOut {
  enum class Kind { kReady, kGo, kFinished, kShutdown, kAbort, kPause, kResume, kSummary, kBeta };
  Kind kind = Kind::kReady;
  std::int64_t step = 0;
  std::string text;
  std::int64_t time_ns = 0;     ///< kGo: when step 0 starts (real time)
  std::uint32_t agent = 0;      ///< kPause, kResume: the agent lost or back
  std::uint32_t pause = 0;      ///< kPause, kResume: which pause (0 when asking the source)
  std::uint64_t instance = 0;   ///< kResume from the source: the process to go on with
  std::vector<std::uint64_t> words;  ///< kSummary, kBeta: the payload (protocol/beta_control.hpp)
};

/// The process ends. `line` (if any) goes to stderr first; with `leave`, the process first sends
/// its farewell samples and deletes its stream writers, so its listeners stop in milliseconds;
/// with `abort`, `line` goes to everyone as ABORT and is flushed for `flush_ms` before exiting.
class Stop {
 public:
  ExitStatus status = ExitStatus::kSuccess;
  int signal = 0;  ///< with status kSignal: the signal
  std::string line;
  bool leave = false;
  bool abort = false;
  int flush_ms = 300;  ///< a dead peer never acknowledges: bounded
  std::string epilogue;  ///< to stderr after everything else (a summary), if any
  /// The ways to end, by name.
  static Stop Success() { return With(ExitStatus::kSuccess, ""); }
  static Stop Signal(int signal) {
    Stop s = With(ExitStatus::kSignal, "");
    s.signal = signal;
    return s;
  }
  /// Ends with `line` on stderr, telling no one (before the run started, or told by an ABORT).
  static Stop Quietly(ExitStatus status, std::string line) { return With(status, std::move(line)); }
  /// Ends the run for everyone: `line` goes out as ABORT.
  static Stop Aborting(ExitStatus status, std::string line) {
    Stop s = With(status, std::move(line));
    s.abort = true;
    return s;
  }
  /// A peer was lost: the farewell samples, the writers deleted, then ABORT.
  static Stop Leaving(std::string line) {
    Stop s = Aborting(ExitStatus::kLeftAfterFault, std::move(line));
    s.leave = true;
    return s;
  }
  /// The exit code: the status, or 128 + signal.
  int code() const { return status == ExitStatus::kSignal ? 128 + signal : static_cast<int>(status); }

 private:
  static Stop With(ExitStatus status, std::string line) {
    Stop s;
    s.status = status;
    s.line = std::move(line);
    return s;
  }
};

/// Effects shared by the three roles. The adapter drains them after every event.
struct CommonOutbox {
  std::vector<LogLine> log;
  std::vector<ControlOut> controls;
  std::optional<Stop> stop;

  void Say(std::string text) { log.push_back({LogLine::Stream::kOut, std::move(text)}); }
  void Warn(std::string text) { log.push_back({LogLine::Stream::kErr, std::move(text)}); }
  void Send(ControlOut c) { controls.push_back(std::move(c)); }
  /// Empties the common part, keeping the vectors' capacity.
  void ClearCommon() {
    log.clear();
    controls.clear();
    stop.reset();
  }
  /// The first stop wins: later ones are consequences of it.
  void End(Stop s) {
    if (!stop) stop = std::move(s);
  }
};

}  // namespace dsr::protocol
