#include "dsr/node/clock.hpp"

#include <time.h>

#include <cerrno>

namespace dsr::node {

void SleepUntilWallNs(std::int64_t ns) {
  timespec when{};
  when.tv_sec = static_cast<time_t>(ns / 1000000000);
  when.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &when, nullptr) == EINTR) {
  }
}

std::int64_t WallNs() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
}

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace dsr::node
