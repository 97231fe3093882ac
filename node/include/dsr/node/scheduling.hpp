#pragma once
// How a program asks the kernel for its CPUs, priorities and code layout: --cpu-affinity,
// --scheduling, --code-layout, the hubs' nice levels, the real-time clock thread's SCHED_FIFO.
#include <string>

#include "dsr/node/node_options.hpp"

namespace dsr::node {

/// Gives the calling thread SCHED_FIFO `priority` (0: leave it). Returns a warning, or "".
std::string RaiseClockThreadPriority(int priority);

/// The CPUs this process may run on (its affinity mask, which a container's cpuset narrows):
/// the parts "auto" splits the graph into.
int AllowedCpuCount();

/// Applies --cpu-affinity before any thread starts (DDS threads inherit it). `auto_cpu` is the
/// part of the graph "auto" means for this process (0 .. AllowedCpuCount() - 1, the k-th
/// allowed CPU), or -1 to leave it unpinned. Throws if the kernel refuses.
void ApplyCpuAffinity(const CpuAffinity& affinity, int auto_cpu);

/// Applies --scheduling before any thread starts (DDS threads inherit it): SCHED_BATCH when
/// `batch`, else the process keeps normal scheduling. Throws if the kernel refuses.
void ApplyScheduling(bool batch);

/// --code-layout, resolved (`shared`): unless the process already runs so, turns address-space
/// randomization off (personality ADDR_NO_RANDOMIZE, as setarch -R), or back on where this
/// function turned it off, and runs the program again from the start in this process (same pid,
/// name, `argv`, environment but a marker, DSR_CODE_LAYOUT), where the call then returns at once. A layout fixed
/// by the user (setarch -R) is kept. Call it before the process opens anything (ports, files,
/// DDS). If the kernel refuses, says so in one line and goes on with the layout it has.
void ShareCodeLayout(const std::string& program, bool shared, char** argv);
/// Whether the command line alone asks the shared layout: no --config, no --code-layout random,
/// no --secure without --code-layout shared, nothing to run (--help, --version). Pure.
bool ArgumentsAskSharedLayout(char** argv);
/// ShareCodeLayout(program, true) first thing in main, before the options are parsed and the
/// scenario built, when ArgumentsAskSharedLayout (and no later call gave the randomization back): the program then runs those once, not twice
/// (grid:20x20's 400 agents started one by one: 17.7 s to spawn randomized, 24.8 s re-running
/// after the scenario). The call after parsing corrects a guess the options contradict.
void ShareCodeLayoutEarly(const std::string& program, char** argv);

/// How many nice levels the source and the monitor rise above the agents with `agents` agents.
/// Each serves every agent, so its share of the CPU must grow with n while the kernel's fair
/// share gives it 1/n of a saturated machine. Pure.
int HubNiceLevels(int agents);
/// Raises the calling process (before any thread starts: threads inherit it) by HubNiceLevels.
/// Without the privilege (CAP_SYS_NICE or RLIMIT_NICE) says so in one line and goes on.
void RaiseHubPriority(const std::string& program, int agents);

}  // namespace dsr::node
