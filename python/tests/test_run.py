"""dsr_consensus.run: processes over DDS, bit-identical to simulate, stopped by Ctrl-C cleanly.

run.sh leases each run's DDS domain (launch/lib.sh dsr_lease_domain); ctest serialises this
file with the other tests of processes (RESOURCE_LOCK dsr_processes)."""
import os
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import dsr_consensus as dsr

sys.path.insert(0, os.path.dirname(__file__))
import reference  # noqa: E402
from test_simulate import cli_error, random_network, same_bits  # noqa: E402

LAUNCH = os.path.join(os.path.dirname(__file__), "..", "..", "launch")


def test_grid_3x3_is_bit_identical(tmp_path):
    r = dsr.run("grid:3x3", steps=300, runs_dir=tmp_path)
    assert r.bit_identical is True
    assert os.path.isdir(r.run_dir)
    s = dsr.simulate("grid:3x3", steps=300)
    assert same_bits(r.z, s.z) and same_bits(r.zs, s.zs) and same_bits(r.t, s.t)
    assert r.metrics["settling_steps"] == s.metrics["settling_steps"]


def test_a_graph_of_arrays_equals_the_numpy_reference(tmp_path):
    g = random_network(5, 21)
    r = dsr.run(g, beta=0.6, steps=250, runs_dir=tmp_path)
    assert r.bit_identical is True
    z = reference.simulate(g.K, g.B, g.initial, r.metrics["gamma"], 0.6, r.zs)
    assert same_bits(r.z, z)


def test_bad_input_starts_nothing(tmp_path):
    with pytest.raises(ValueError) as error:
        dsr.run("grid:3x3", beta=1.5, runs_dir=tmp_path)
    assert str(error.value) == cli_error("--graph", "grid:3x3", "--beta", "1.5")
    assert not any(p.is_dir() and not p.name.endswith(".inputs") for p in tmp_path.iterdir())


def processes_of(run_id):
    """PIDs whose command line names the run (every program gets --run-id NAME)."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                if run_id.encode() in f.read():
                    found.append(int(pid))
        except OSError:
            pass
    return found


# A data-sharing segment names no domain, so shm-left-behind.sh DOMAIN lists those of every run of
# the host, other tests' beside this one too; its name holds the writer's GUID prefix, whose
# bytes 4 and 5 are the low 16 bits of the writer's PID (little-endian, Fast DDS 2.x).
DATASHARING = re.compile(r"fast_datasharing_(?:[0-9a-f]{2}\.){4}([0-9a-f]{2})\.([0-9a-f]{2})\.")


def of_run(entry, pids):
    """Whether an entry shm-left-behind.sh DOMAIN lists is the run's: a data-sharing segment of
    one of its processes, or any other entry (those name the domain's ports)."""
    match = DATASHARING.match(entry)
    if match is None:
        return True
    return int(match.group(2) + match.group(1), 16) in {pid & 0xFFFF for pid in pids}


def wait_for(condition, timeout_s):
    """Polls `condition` (bounded): the run's progress is seen only in its files."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.1)
    return False


def test_keyboard_interrupt_stops_every_process_and_keeps_the_record(tmp_path):
    shm_before = "\n".join(sorted(os.listdir("/dev/shm"))) + "\n"
    name = f"py-interrupt-{os.getpid()}"
    run_dir = tmp_path / name
    monitor_log = run_dir / "monitor.log"

    ours = set()

    def interrupt_once_running():
        # The monitor's readout shows steps going by ("step K of N", K >= 1000, as
        # tests/integration/launch_test.sh waits): every process is up.
        steps_done = re.compile(rb"step [0-9]{4,} of ")
        if wait_for(lambda: monitor_log.exists() and steps_done.search(monitor_log.read_bytes()), 120):
            ours.update(processes_of(name))
            os.kill(os.getpid(), signal.SIGINT)

    watcher = threading.Thread(target=interrupt_once_running, daemon=True)
    watcher.start()
    with pytest.raises(KeyboardInterrupt):
        dsr.run("grid:3x3", steps=10_000_000, runs_dir=tmp_path, name=name, timeout=300)
    watcher.join(timeout=10)
    assert processes_of(name) == []
    domain = re.search(r"in domain (\d+)", (tmp_path / (name + ".out")).read_text()).group(1)
    left = subprocess.run([os.path.join(LAUNCH, "shm-left-behind.sh"), domain], input=shm_before,
                          capture_output=True, text=True, timeout=60).stdout
    assert ours and [entry for entry in left.split() if of_run(entry, ours)] == []
    # What the monitor recorded is kept, and is the start of the run dsr-sim computes.
    kept = (run_dir / "trajectory.csv").read_text().splitlines()
    assert len(kept) > 1000
    reference_csv = tmp_path / "reference.csv"
    subprocess.run([os.environ.get("DSR_SIM", "dsr-sim"), "--graph", "grid:3x3", "--steps", str(len(kept) - 2),
                    "--csv", str(reference_csv)], check=True, stdout=subprocess.DEVNULL, timeout=60)
    assert kept == reference_csv.read_text().splitlines()
