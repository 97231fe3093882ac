#pragma once
// What the source machine's two files share (private to protocol/src).
#include <chrono>
#include <string>
#include <vector>

#include "dsr/protocol/effects.hpp"
#include "dsr/protocol/timing.hpp"

namespace dsr::protocol::detail {

/// "a, b, c", at most 12 names, then ", ... (N in all)".
inline std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < 12; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 12) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

/// Whole seconds (rounded down), as the messages give a limit.
inline long long WholeSeconds(Duration d) {
  return static_cast<long long>(std::chrono::duration_cast<std::chrono::seconds>(d).count());
}

inline int Milliseconds(Duration d) {
  return static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(d).count());
}

/// Stopped by SIGINT or SIGTERM: nothing to send, nothing to wait for.
inline Stop SignalStop(int signal) {
  Stop stop;
  stop.status = ExitStatus::kSignal;
  stop.signal = signal;
  stop.flush_ms = 0;
  return stop;
}

}  // namespace dsr::protocol::detail
