"""sweep(): dsr-sim --sweep's rows, as dicts or a numpy structured array."""
import csv
import io

import numpy as np

from . import _core
from ._options import ScenarioFiles, scenario_arguments


def sweep(graph=None, sweep=(), *, as_array=False, **options):
    """One row per point of `sweep` (dsr-sim's NAME=from:to:step or NAME=v1,v2,...; a list for
    several axes), with the columns of dsr-sim --sweep-csv: the swept values, status, then
    the metrics JSON's keys. Numbers are floats (None, or NaN in the array, where empty)."""
    axes = [sweep] if isinstance(sweep, str) else list(sweep)
    options["sweep"] = axes
    with ScenarioFiles() as files:
        text = _core.sweep_args(scenario_arguments(graph, options, files))
    rows = [{key: _value(v) for key, v in row.items()} for row in csv.DictReader(io.StringIO(text))]
    return _structured(rows) if as_array else rows


def _value(text):
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def _structured(rows):
    if not rows:
        return np.zeros(0)
    names = list(rows[0])
    def kind(name):
        values = [r[name] for r in rows if r[name] is not None]
        if all(isinstance(v, bool) for v in values):
            return bool
        if all(isinstance(v, float) for v in values):
            return float
        return "U" + str(max((len(str(v)) for v in values), default=1))
    dtype = [(name, kind(name)) for name in names]
    def cell(name, kind_, value):
        if value is None:
            return np.nan if kind_ is float else ("" if kind_ not in (bool,) else False)
        return value
    return np.array([tuple(cell(n, k, r[n]) for n, k in dtype) for r in rows], dtype=dtype)
