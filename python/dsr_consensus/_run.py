"""run(): the distributed network over DDS, through launch/run.sh (installed: dsr-run).

run.sh forks one dsr-agent per agent, dsr-source and dsr-monitor, leases a DDS domain of its
own (launch/lib.sh), writes RUNS_DIR/NAME/ and compares the trajectory with dsr-sim's. It runs
in a process group of its own; on KeyboardInterrupt the group gets SIGINT, as a terminal's
Ctrl-C would give it, and run.sh stops every process it started, removes what they left in
/dev/shm and keeps what the monitor recorded.
"""
import csv
import itertools
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from . import _core, _paths
from ._options import ScenarioFiles, option_arguments, scenario_arguments
from ._result import Result

_names = itertools.count(1)
_STOP_TIMEOUT_S = 30  # run.sh's own stop takes up to 5 s per group of processes (dsr_stop)


def _launcher(build_dir):
    """The run.sh command: the source tree's with this build's programs, else the installed."""
    if build_dir is not None or _paths.RUN_SCRIPT is not None:
        script = _paths.RUN_SCRIPT
        if script is None:
            raise ValueError("build_dir: the installed dsr_consensus runs the installed programs (dsr-run)")
        return [script, "--no-build", "--build-dir", os.fspath(build_dir or _paths.BUILD_DIR)]
    here = os.path.dirname(os.path.abspath(__file__))
    return [os.path.normpath(os.path.join(here, _paths.BIN_FROM_PACKAGE, "dsr-run"))]


def run(graph=None, *, runs_dir=None, name=None, timeout=600, plots=False, build_dir=None, **options):
    """The network as processes over DDS, for `graph` and dsr-sim's options (and the distributed
    ones of docs/, e.g. domain=, on_fault=). Returns the Result of the monitor's trajectory.csv
    and metrics.json, with bit_identical (run.sh's comparison with dsr-sim; None in real time)
    and run_dir. `runs_dir` defaults to a fresh temporary directory, kept afterwards; run.sh's
    output is in RUNS_DIR/NAME.out and NAME.err."""
    runs_dir = os.fspath(runs_dir) if runs_dir is not None else tempfile.mkdtemp(prefix="dsr-runs-")
    name = name or f"py-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}-{next(_names)}"
    files = ScenarioFiles(os.path.join(runs_dir, name + ".inputs"))
    os.makedirs(files.directory, exist_ok=True)
    args = scenario_arguments(graph, options, files)
    _core.check_args(args)  # dsr-sim's checks and messages, before any process starts
    command = _launcher(build_dir) + ["--runs-dir", runs_dir, "--name", name]
    command += [] if plots else ["--no-plots"]
    run_dir = os.path.join(runs_dir, name)
    out_path, err_path = os.path.join(runs_dir, name + ".out"), os.path.join(runs_dir, name + ".err")
    with open(out_path, "w") as out_file, open(err_path, "w") as err_file:
        process = subprocess.Popen(command + args, stdout=out_file, stderr=err_file,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        process.wait(timeout=timeout)
    except KeyboardInterrupt:
        _stop(process)
        print(f"dsr_consensus.run: stopped; what was recorded is in {run_dir}", file=sys.stderr)
        raise
    except subprocess.TimeoutExpired:
        _stop(process)
        raise TimeoutError(f"run: not done in {timeout} s; stopped, what was recorded is in {run_dir}")
    with open(out_path) as o, open(err_path) as e:
        out, err = o.read(), e.read()
    return _result(process.returncode, out, err, run_dir)


def _stop(process):
    """SIGINT to run.sh's group, as Ctrl-C; SIGKILL to what is left after _STOP_TIMEOUT_S."""
    _signal_group(process.pid, signal.SIGINT)
    try:
        process.wait(timeout=_STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        _signal_group(process.pid, signal.SIGKILL)
        process.wait(timeout=_STOP_TIMEOUT_S)
    # run.sh has ended; the last of its group (the tees of the monitor's output) end as they see
    # their input close. What is still there after 5 s did not stop on its own.
    if not _group_ended(process.pid, timeout_s=5):
        _signal_group(process.pid, signal.SIGKILL)


def _group_ended(pgid, timeout_s):
    """Polls (bounded) until no process of the group is left: nothing else tells."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def _signal_group(pgid, sig):
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        pass


def _result(status, out, err, run_dir):
    lines = [line for line in err.splitlines() if line.strip()]
    if status == 2:  # run.sh's and the programs' bad input: one line
        raise ValueError(_message(lines[-1] if lines else f"run.sh exited with status 2"))
    differs = any("DIFFERS from dsr-sim" in line for line in lines)
    if status != 0 and not differs:
        raise RuntimeError(f"run: run.sh exited with status {status}: " + " / ".join(lines[-3:]))
    if "bit-identical to dsr-sim" in out:
        identical = True
    elif differs:
        identical = False
    else:
        identical = None  # real time, or no reference asked for
    t, zs, z = _read_trajectory(os.path.join(run_dir, "trajectory.csv"))
    with open(os.path.join(run_dir, "metrics.json")) as f:
        metrics = json.load(f)
    return Result(t, zs, z, metrics, bit_identical=identical, run_dir=run_dir)


def _message(line):
    for prefix in ("dsr-sim: ", "run.sh: ", "dsr-run: "):
        if line.startswith(prefix):
            return line[len(prefix):]
    return line


def _read_trajectory(path):
    """step,t,zs,z1..zn rows, each number read by float(): the same doubles the file holds."""
    with open(path) as f:
        rows = list(csv.reader(f))[1:]
    values = np.array([[float(v) for v in row[1:]] for row in rows], dtype=float).reshape(len(rows), -1)
    return values[:, 0].copy(), values[:, 1].copy(), values[:, 2:].copy()
