#pragma once
// The programs' clocks: the steady clock of their timings, and the wall clock the processes of a
// host share (real time, GO's start time).
#include <chrono>
#include <cstdint>

namespace dsr::node {

using Clock = std::chrono::steady_clock;

/// Sleeps until `ns` nanoseconds since the epoch (CLOCK_REALTIME, shared by the processes of
/// a host). Returns at once if that time has passed.
void SleepUntilWallNs(std::int64_t ns);
std::int64_t WallNs();

double SecondsSince(Clock::time_point start);
/// Seconds since the Unix epoch (wall clock), for times shared between processes.
double WallSeconds();

}  // namespace dsr::node
