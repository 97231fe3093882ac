// support::ProcessCpuSeconds, the benchmark's reading of a live process's CPU at GO: on the same
// count, to well under a clock tick, as the wait4 total it is subtracted from at the end.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>

#include "dsr/support/processes.hpp"

namespace dsr::support {
namespace {

double Seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

// A child that spends `seconds` of CPU, then stops itself: async-signal-safe calls only.
pid_t SpendThenStop(double seconds) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  for (timespec spent{}; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &spent) == 0;)
    if (static_cast<double>(spent.tv_sec) + 1e-9 * static_cast<double>(spent.tv_nsec) >= seconds) break;
  raise(SIGSTOP);
  _exit(0);
}

TEST(ProcessCpuSeconds, ReadsALiveProcessOnTheCountOfItsWait4TotalToWellUnderATick) {
  // Not a whole number of 10 ms ticks: a reading in whole ticks, rounded down, falls short of it.
  const double spend = 0.0437;
  const pid_t child = SpendThenStop(spend);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, WUNTRACED), child);
  ASSERT_TRUE(WIFSTOPPED(status));
  const double read_alive = ProcessCpuSeconds(child);
  kill(child, SIGKILL);  // a stopped process spends nothing more but its end
  rusage usage{};
  ASSERT_EQ(wait4(child, &status, 0, &usage), child);
  const double total = Seconds(usage.ru_utime) + Seconds(usage.ru_stime);
  EXPECT_GE(read_alive, spend);
  EXPECT_NEAR(read_alive, total, 0.0015) << "the reading at the stop and the total at the end";
}

TEST(ProcessCpuSeconds, IsZeroForAProcessThatIsGone) {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_EQ(ProcessCpuSeconds(child), 0.0);
}

}  // namespace
}  // namespace dsr::support
