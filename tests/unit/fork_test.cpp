// support::ForkTiedToParent, the one fork of dsr-agent --ids and dsr-floor: the child's signal
// mask and its end with its parent's. The children only make async-signal-safe calls and _exit.
#include "dsr/support/fork.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

namespace dsr::support {
namespace {

// Blocks `signal` in this thread for the test's length (the mask a forked child inherits).
class Blocked {
 public:
  explicit Blocked(int signal) {
    sigemptyset(&set_);
    sigaddset(&set_, signal);
    pthread_sigmask(SIG_BLOCK, &set_, &before_);
  }
  ~Blocked() { pthread_sigmask(SIG_SETMASK, &before_, nullptr); }
  const sigset_t& set() const { return set_; }

 private:
  sigset_t set_, before_;
};

// Waits for `pid` (a child of this process) at most `limit`; returns its wait status, or -1.
int WaitFor(pid_t pid, std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    int status = 0;
    const pid_t ended = waitpid(pid, &status, WNOHANG);
    if (ended == pid) return status;
    if (ended < 0 && errno != EINTR) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // polling a child's end, bounded
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

TEST(ForkTiedToParent, TheChildHasTheGivenSignalsUnblockedAndTheOthersAsItsParent) {
  Blocked usr1(SIGUSR1), usr2(SIGUSR2);
  const pid_t pid = ForkTiedToParent(usr1.set(), SIGKILL);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    sigset_t mask;
    pthread_sigmask(SIG_SETMASK, nullptr, &mask);
    _exit(!sigismember(&mask, SIGUSR1) && sigismember(&mask, SIGUSR2) ? 0 : 1);
  }
  const int status = WaitFor(pid, std::chrono::seconds(10));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(ForkTiedToParent, TheChildGetsTheDeathSignalWhenItsParentEnds) {
  // This process adopts the grandchild when the middle process ends, so it can reap it and see
  // what ended it.
  ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int ends[2];
  ASSERT_EQ(pipe(ends), 0);
  sigset_t none;
  sigemptyset(&none);
  const pid_t middle = fork();
  ASSERT_GE(middle, 0);
  if (middle == 0) {
    const pid_t grandchild = ForkTiedToParent(none, SIGTERM);
    if (grandchild == 0) {
      for (;;) pause();  // until the death signal
    }
    const bool written = write(ends[1], &grandchild, sizeof grandchild) == sizeof grandchild;
    _exit(written && grandchild > 0 ? 0 : 1);  // the parent ends: the grandchild must follow
  }
  close(ends[1]);
  pid_t grandchild = -1;
  ASSERT_EQ(read(ends[0], &grandchild, sizeof grandchild), static_cast<ssize_t>(sizeof grandchild));
  close(ends[0]);
  const int middle_status = WaitFor(middle, std::chrono::seconds(10));
  ASSERT_TRUE(WIFEXITED(middle_status));
  ASSERT_EQ(WEXITSTATUS(middle_status), 0);
  const int status = WaitFor(grandchild, std::chrono::seconds(10));  // adopted by this process
  prctl(PR_SET_CHILD_SUBREAPER, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
}

}  // namespace
}  // namespace dsr::support
