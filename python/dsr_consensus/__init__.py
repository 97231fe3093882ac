"""dsr_consensus: accelerated consensus through delayed self reinforcement, from Python.

A thin binding of the project's core library: every option is dsr-sim's, with its defaults,
checks and messages (bad input raises ValueError with the line dsr-sim prints after
"dsr-sim: "). See docs/python.md.

    import dsr_consensus as dsr
    r = dsr.simulate("grid:5x5", beta=0.95, steps=2000)
    r.metrics["settling_steps"]   # 151
    r.z                           # numpy, steps+1 by n: Z_i[k]
"""
import json

from . import _core
from ._graph import Graph
from ._options import ScenarioFiles, scenario_arguments
from ._result import Result
from ._run import run
from ._sweep import sweep

__all__ = ["Graph", "Result", "simulate", "tune", "stability", "sweep", "run"]


def simulate(graph=None, **options):
    """The reference simulation of dsr-sim for `graph` (a Graph, a spec or a file) and dsr-sim's
    scenario options as keywords (beta, gamma, zd, profile, ramp_time, dt, steps, delay_steps,
    delay_dist, loss, seed, allow_unstable). `profile` may be a numpy array of Zs[k]."""
    with ScenarioFiles() as files:
        out = _core.simulate_args(scenario_arguments(graph, options, files))
    return Result(out["t"], out["zs"], out["z"], json.loads(out["metrics_json"]))


def tune(graph=None, **options):
    """What dsr-sim --tune prints, as a dict: gamma_bar, the standard law's, the chosen and the
    best beta's gains with their spectral radius and predicted 2% steps, and the heavy-ball and
    Nesterov optima (best_gains instead with a delay). beta defaults to 0 here, stable under
    every delay, since the best beta does not depend on the chosen one."""
    options.setdefault("beta", 0.0)
    with ScenarioFiles() as files:
        return _core.tune_args(scenario_arguments(graph, options, files))


def stability(graph, gamma, beta, delay_steps=0):
    """The spectral radius of the recursion with neighbours' states delay_steps late, whether it
    is stable (< 1), and the largest stable beta for this gamma (None when beta = 0 is
    unstable already or, with stable_below_one, when every beta in [0, 1) is stable)."""
    with ScenarioFiles() as files:
        return _core.stability(files.graph(graph), float(gamma), float(beta), int(delay_steps))
