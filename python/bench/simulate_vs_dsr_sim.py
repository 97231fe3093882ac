#!/usr/bin/env python3
"""Benchmark rows: a 2000-step grid:5x5 simulate() from Python against dsr-sim, same scenario.

Rows, taken in turn in every round (so a slower moment of the machine falls on all of them):
  dsr-sim                 the program, started and waited for (wall time), metrics only
  dsr-sim --csv           the same writing its trajectory CSV, the form a script reads it in
  simulate() call         dsr_consensus.simulate in a running interpreter: numpy t, zs, z, metrics
  python3 -c simulate()   a fresh interpreter: start, import dsr_consensus (numpy), one call
Prints a Markdown table: the median and the fastest of each row, and the median's ratio to
dsr-sim's. Usage (the build tree's module and program):
  PYTHONPATH=build/python /usr/bin/python3 python/bench/simulate_vs_dsr_sim.py \
      --dsr-sim build/sim/dsr-sim --rounds 20
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import dsr_consensus as dsr

SCENARIO = ["--graph", "grid:5x5", "--beta", "0.95", "--steps", "2000"]


def timed_process(command):
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, timeout=120)
    return time.perf_counter() - start


def timed_call():
    start = time.perf_counter()
    dsr.simulate("grid:5x5", beta=0.95, steps=2000)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description="simulate() against dsr-sim, grid:5x5, 2000 steps")
    parser.add_argument("--dsr-sim", required=True, help="the dsr-sim program of the same build")
    parser.add_argument("--rounds", type=int, default=20)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="dsr-bench-python-") as scratch:
        csv = os.path.join(scratch, "trajectory.csv")
        fresh = [sys.executable, "-c",
                 "import dsr_consensus; dsr_consensus.simulate('grid:5x5', beta=0.95, steps=2000)"]
        rows = {
            "dsr-sim": lambda: timed_process([args.dsr_sim, *SCENARIO]),
            "dsr-sim --csv": lambda: timed_process([args.dsr_sim, *SCENARIO, "--csv", csv]),
            "simulate() call": timed_call,
            "python3 -c simulate()": lambda: timed_process(fresh),
        }
        for measure in rows.values():  # warm the page cache and the spectrum cache once
            measure()
        times = {name: [] for name in rows}
        for _ in range(args.rounds):
            for name, measure in rows.items():
                times[name].append(measure())
    base = statistics.median(times["dsr-sim"])
    print(f"grid:5x5, beta 0.95, 2000 steps; {args.rounds} rounds, rows in turn\n")
    print("| row | median [ms] | fastest [ms] | median / dsr-sim |")
    print("|---|---|---|---|")
    for name, values in times.items():
        median = statistics.median(values)
        print(f"| {name} | {1e3 * median:.2f} | {1e3 * min(values):.2f} | {median / base:.2f} |")


if __name__ == "__main__":
    main()
