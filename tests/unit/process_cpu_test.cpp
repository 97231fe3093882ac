// support::ProcessCpuSeconds, the benchmark's reading of a live process's CPU at GO: on the same
// count, to well under a clock tick, as the wait4 total it is subtracted from at the end.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "dsr/support/processes.hpp"

namespace dsr::support {
namespace {

double Seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }
double Seconds(const timespec& t) { return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec); }

// A child that spends `seconds` of CPU, writes its own CPU clock to `out` and stops itself:
// async-signal-safe calls only.
pid_t SpendReportThenStop(double seconds, int out) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  timespec spent{};
  while (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &spent) == 0 && Seconds(spent) < seconds) {
  }
  const double own = Seconds(spent);
  if (write(out, &own, sizeof own) != static_cast<ssize_t>(sizeof own)) _exit(1);
  raise(SIGSTOP);
  _exit(0);
}

TEST(ProcessCpuSeconds, ReadsALiveProcessToWellUnderATickOnTheCountOfItsWait4Total) {
  int report[2];
  ASSERT_EQ(pipe(report), 0);
  // Not a whole number of 10 ms ticks: a reading in whole ticks, rounded down, falls short of it.
  const pid_t child = SpendReportThenStop(0.0437, report[1]);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, WUNTRACED), child);
  ASSERT_TRUE(WIFSTOPPED(status));
  double own = 0.0;
  ASSERT_EQ(read(report[0], &own, sizeof own), static_cast<ssize_t>(sizeof own));
  const double read_alive = ProcessCpuSeconds(child);
  kill(child, SIGKILL);  // a stopped process spends nothing more but its end
  rusage usage{};
  ASSERT_EQ(wait4(child, &status, 0, &usage), child);
  close(report[0]);
  close(report[1]);
  const double total = Seconds(usage.ru_utime) + Seconds(usage.ru_stime);
  // Its own clock before its write and stop, then ours of it: only those two calls between.
  EXPECT_GE(read_alive, own);
  EXPECT_LT(read_alive - own, 0.002);  // under TSan up to 0.8 ms; a tick reading misses by 0-20
  // wait4 counts the same time (in microseconds) and the end: a few ms at most, under TSan too.
  EXPECT_LE(read_alive, total + 1e-5);
  EXPECT_LT(total - read_alive, 0.005);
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
