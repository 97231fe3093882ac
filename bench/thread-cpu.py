#!/usr/bin/env python3
"""Where a running network's CPU goes, thread by thread.

Samples /proc/PID/task/TID/schedstat (CPU time in ns) and the voluntary context switches of every
thread of the dsr-agent, dsr-source and dsr-monitor processes, twice, SECONDS apart, and prints
per second the CPU and the switches of each kind of thread: an agent's threads by the order they
were started in (thread 0 is its main thread; with the defaults the data-sharing listener that
makes the step is the last one Fast DDS starts), and the hubs' by process. With --steps-per-s,
also per agent-step (the run's rate over the window, e.g. from bench/wakeups.sh).

  bench/thread-cpu.py [--seconds S] [--steps-per-s R]   (while launch/run.sh runs)
"""
import argparse
import collections
import os
import sys
import time

PROGRAMS = ("dsr-agent", "dsr-source", "dsr-monitor")
with open("/proc/sys/kernel/pid_max") as f:
    PID_MAX = int(f.read())  # thread ids are handed out upwards from the process's and wrap here


def programs_running():
    """{pid: program} of the programs; the dsr-agent that forked the others as its own kind."""
    found, parents = {}, set()
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        program = stat[stat.index("(") + 1:stat.rindex(")")]
        if program in PROGRAMS:
            found[pid] = program
            if program == "dsr-agent":
                parents.add(stat[stat.rindex(")") + 2:].split()[1])  # its parent's pid
    return {pid: ("dsr-agent (the forking parent)" if pid in parents else program) for pid, program in found.items()}


def read_threads():
    """{(pid, tid): (program, thread index, cpu ns, voluntary switches)} of the programs' threads."""
    threads = {}
    for pid, program in programs_running().items():
        try:
            tids = sorted(os.listdir(f"/proc/{pid}/task"), key=lambda tid: (int(tid) - int(pid)) % PID_MAX)
            for index, tid in enumerate(tids):
                with open(f"/proc/{pid}/task/{tid}/schedstat") as f:
                    cpu_ns = int(f.read().split()[0])
                with open(f"/proc/{pid}/task/{tid}/status") as f:
                    switches = next(int(line.split()[1]) for line in f if line.startswith("voluntary_ctxt_switches"))
                threads[(pid, tid)] = (program, index, cpu_ns, switches)
        except (OSError, StopIteration, ValueError):
            continue  # a process or thread that ended while read
    return threads


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="the window (default 10)")
    parser.add_argument("--steps-per-s", type=float, help="the run's steps/s over the window: adds per agent-step")
    args = parser.parse_args()
    if not args.seconds > 0:
        sys.exit("thread-cpu.py: --seconds must be > 0")
    before = read_threads()
    start = time.monotonic()
    time.sleep(args.seconds)
    after = read_threads()
    window = time.monotonic() - start
    agents = len({pid for (pid, _), (program, *_) in after.items() if program == "dsr-agent"})
    if not agents:
        sys.exit("thread-cpu.py: no dsr-agent running")
    rows = collections.defaultdict(lambda: [0, 0.0, 0])  # kind -> [threads, cpu s, switches]
    for key, (program, index, cpu_ns, switches) in after.items():
        if key not in before:
            continue
        kind = f"agent thread {index}" if program == "dsr-agent" else program
        row = rows[kind]
        row[0] += 1
        row[1] += (cpu_ns - before[key][2]) / 1e9
        row[2] += switches - before[key][3]
    agent_steps = args.steps_per_s * agents if args.steps_per_s else None
    print(f"{agents} agents, {window:.1f} s")
    print("| threads | count | CPU ms/s | switches/s |" + (" CPU us/agent-step | switches/agent-step |" if agent_steps else ""))
    for kind, (count, cpu, switches) in sorted(rows.items(), key=lambda kv: -kv[1][1]):
        line = f"| {kind} | {count} | {cpu / window * 1e3:.1f} | {switches / window:.0f} |"
        if agent_steps:
            line += f" {cpu / window / agent_steps * 1e6:.2f} | {switches / window / agent_steps:.3f} |"
        print(line)


if __name__ == "__main__":
    main()
