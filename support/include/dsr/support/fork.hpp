#pragma once
// The one fork(2) of the project's programs (dsr-agent --ids, dsr-floor): a child that never
// outlives the process that forked it. Programs started from a path go through SpawnProgram
// (processes.hpp) instead.
#include <signal.h>
#include <sys/types.h>

namespace dsr::support {

/// Forks. In the child: `unblock` unblocked (the parent blocks the signals it takes with
/// sigwaitinfo before forking, so none is lost between two waits), `death_signal` delivered to it
/// when the parent ends (PR_SET_PDEATHSIG), and raised at once if the parent ended before that
/// took effect; returns 0. In the parent: the child's pid, or -1 with errno set.
pid_t ForkTiedToParent(const sigset_t& unblock, int death_signal);

}  // namespace dsr::support
