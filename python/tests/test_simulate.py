"""dsr_consensus.simulate and friends against dsr-sim's own files and a numpy reference."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import dsr_consensus as dsr

sys.path.insert(0, os.path.dirname(__file__))
import reference  # noqa: E402

DSR_SIM = os.environ.get("DSR_SIM", "dsr-sim")
DIRECTED = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "directed6.txt")


def dsr_sim(tmp_path, *args):
    """dsr-sim's trajectory (step,t,zs,z1..zn read by float()) and metrics JSON."""
    csv, metrics = tmp_path / "t.csv", tmp_path / "m.json"
    subprocess.run([DSR_SIM, *args, "--csv", str(csv), "--metrics-json", str(metrics)],
                   check=True, stdout=subprocess.DEVNULL, timeout=120)
    rows = [[float(v) for v in line.split(",")] for line in csv.read_text().splitlines()[1:]]
    return np.array(rows), json.loads(metrics.read_text())


def same_bits(a, b):
    a, b = np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("options, args", [
    ({}, []),  # the paper's grid:5x5, beta 0.95, 2000 steps
    ({"graph": DIRECTED, "beta": 0.5, "steps": 600}, ["--graph", DIRECTED, "--beta", "0.5", "--steps", "600"]),
    ({"graph": "ring:8", "beta": 0.3, "delay_steps": 2, "steps": 800},
     ["--graph", "ring:8", "--beta", "0.3", "--delay-steps", "2", "--steps", "800"]),
    ({"profile": "ramp", "ramp_time": 0.5, "loss": 0.2, "seed": 7, "beta": 0.6},
     ["--profile", "ramp", "--ramp-time", "0.5", "--loss", "0.2", "--seed", "7", "--beta", "0.6"]),
])
def test_simulate_equals_dsr_sim_to_the_last_bit(tmp_path, options, args):
    r = dsr.simulate(**options)
    table, metrics = dsr_sim(tmp_path, *args)
    assert same_bits(r.t, table[:, 1])
    assert same_bits(r.zs, table[:, 2])
    assert same_bits(r.z, table[:, 3:])
    assert r.metrics == metrics


def test_paper_grid_settles_at_151():
    assert dsr.simulate("grid:5x5", beta=0.95, steps=2000).metrics["settling_steps"] == 151


def random_network(n, seed):
    """A weighted digraph: a directed ring (so every agent is reached) plus random chords."""
    rng = np.random.default_rng(seed)
    A = np.where(rng.random((n, n)) < 0.3, rng.uniform(0.2, 1.5, (n, n)), 0.0)
    for i in range(n):
        A[i, (i - 1) % n] = rng.uniform(0.5, 1.5)
    np.fill_diagonal(A, 0.0)
    B = np.zeros(n)
    B[0] = 1.2
    return dsr.Graph.from_adjacency(A, B, initial=rng.uniform(-0.01, 0.01, n))


@pytest.mark.parametrize("graph, options", [
    ("torus:3x4", {"beta": 0.9}),
    ("digraph:7:0.5:3", {"beta": 0.5, "steps": 500}),
    ("geometric:12:0.45:5", {"beta": 0.8, "profile": "ramp"}),
    ("star:6", {"beta": 0.2, "delay_steps": 3}),
    (random_network(9, 11), {"beta": 0.4, "steps": 700}),
    (random_network(6, 12), {"beta": 0.2, "delay_steps": 1, "steps": 700}),
])
def test_simulate_equals_the_numpy_reference_exactly(graph, options):
    g = graph if isinstance(graph, dsr.Graph) else dsr.Graph(graph)
    r = dsr.simulate(g, **options)
    z = reference.simulate(g.K, g.B, g.initial, r.metrics["gamma"], r.metrics["beta"], r.zs,
                           options.get("delay_steps", 0))
    assert same_bits(r.z, z)


def test_custom_source_is_used_step_by_step():
    k = np.arange(401)
    zs = 0.02 * np.sin(k / 40.0) ** 2
    r = dsr.simulate("grid:3x3", profile=zs, beta=0.7)
    assert r.z.shape == (401, 9)
    assert same_bits(r.zs, zs)
    g = dsr.Graph("grid:3x3")
    assert same_bits(r.z, reference.simulate(g.K, g.B, g.initial, r.metrics["gamma"], 0.7, zs))


def test_graph_attributes():
    g = dsr.Graph("grid:3x3")
    assert g.n == 9 and g.pinned.tolist() == [i + 1 for i in np.nonzero(g.B)[0]] != []
    assert g.K.shape == (9, 9) and g.B.shape == (9,)
    assert np.allclose(g.K.sum(axis=1), g.B)  # K = L + diag(B), L's rows sum to 0
    copy = dsr.Graph.from_adjacency(np.diag(np.diag(g.K)) - g.K, g.B)  # A = -K off the diagonal
    assert same_bits(copy.K, g.K)


def cli_error(*args):
    """The line dsr-sim prints for bad input, without its "dsr-sim: "."""
    p = subprocess.run([DSR_SIM, *args], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stderr.count("\n") == 1
    return p.stderr.strip().removeprefix("dsr-sim: ")


@pytest.mark.parametrize("options, args", [
    ({"graph": "grid:0x5"}, ["--graph", "grid:0x5"]),
    ({"beta": 1.5}, ["--beta", "1.5"]),
    ({"gamma": 10.0}, ["--gamma", "10.0"]),
    ({"steps": -3}, ["--steps", "-3"]),
    ({"profile": "sawtooth"}, ["--profile", "sawtooth"]),
    ({"graph": "ring:8", "delay_steps": 4}, ["--graph", "ring:8", "--delay-steps", "4"]),
    ({"loss": 2}, ["--loss", "2"]),
    ({"no_such_option": 1}, ["--no-such-option", "1"]),
])
def test_bad_input_is_value_error_with_dsr_sims_line(options, args):
    with pytest.raises(ValueError) as error:
        dsr.simulate(**options)
    assert str(error.value) == cli_error(*args)


def test_bad_arrays_are_value_errors():
    with pytest.raises(ValueError, match="square"):
        dsr.Graph.from_adjacency(np.zeros((2, 3)), np.zeros(2))
    with pytest.raises(ValueError, match="source weights"):
        dsr.Graph.from_adjacency(np.zeros((3, 3)), np.zeros(2))
    with pytest.raises(ValueError):  # no agent reaches the source: Assumption 1
        dsr.Graph.from_adjacency(np.zeros((3, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="custom source"):
        dsr.simulate("ring:4", profile=np.zeros((2, 2)))


def test_tune_and_stability_agree():
    t = dsr.tune("grid:5x5")
    s = dsr.stability("grid:5x5", t["chosen"]["gamma"], t["best_beta"]["beta"], 0)
    assert s["stable"] and s["radius"] == t["best_beta"]["radius"]
    assert t["heavy_ball"] is not None and 0 < t["best_beta"]["beta"] < 1
    delayed = dsr.stability("ring:8", t["chosen"]["gamma"], 0.95, 3)
    assert not delayed["stable"]
    assert 0 <= delayed["largest_stable_beta"] < 0.95
    assert dsr.stability("ring:8", t["chosen"]["gamma"], delayed["largest_stable_beta"], 3)["stable"]


def test_sweep_rows_and_array():
    rows = dsr.sweep("grid:5x5", "beta=0,0.5,0.95")
    assert [r["beta"] for r in rows] == [0.0, 0.5, 0.95]
    assert rows[2]["settling_steps"] == 151 and rows[2]["status"] == "ok"
    array = dsr.sweep("grid:5x5", ["beta=0,0.95", "graph=ring:6,grid:3x3"], as_array=True)
    assert array.shape == (4,) and array["settling_steps"].dtype == float
    with pytest.raises(ValueError):
        dsr.sweep("grid:5x5", "nonsense")


@pytest.mark.parametrize("spec", ["grid:3x4", "torus:3x3", "ring:7", "line:5", "complete:4", "star:5",
                                  "geometric:10:0.5:2", "digraph:6:0.4:9", DIRECTED])
def test_every_generator_and_a_file(tmp_path, spec):
    g = dsr.Graph(spec)
    assert g.K.shape == (g.n, g.n) and g.B.shape == (g.n,) and len(g.pinned) >= 1
    path = tmp_path / "copy.txt"
    g.write(path)
    copy = dsr.Graph(path)  # the graph file reads back bit for bit
    assert same_bits(copy.K, g.K) and same_bits(copy.B, g.B) and same_bits(copy.initial, g.initial)
