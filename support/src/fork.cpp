#include "dsr/support/fork.hpp"

#include <sys/prctl.h>
#include <unistd.h>

namespace dsr::support {

pid_t ForkTiedToParent(const sigset_t& unblock, int death_signal) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  sigprocmask(SIG_UNBLOCK, &unblock, nullptr);
  prctl(PR_SET_PDEATHSIG, death_signal);
  if (getppid() != parent) raise(death_signal);  // the parent ended before prctl took effect
  return 0;
}

}  // namespace dsr::support
