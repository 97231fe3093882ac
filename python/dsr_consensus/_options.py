"""Keyword arguments as the dsr-sim command line they stand for."""
import os
import tempfile

import numpy as np

from . import _core
from ._graph import Graph


def option_arguments(options):
    """`ramp_time=2` as `--ramp-time 2`, a True flag as `--allow-unstable`; None and False omit.

    A value starting with '-' goes as `--zd=-0.02`, so that it does not read as an option. Floats
    are written with repr, which reads back as the same double.
    """
    args = []
    for key, value in options.items():
        name = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(name)
        elif isinstance(value, (list, tuple)):
            for v in value:
                args += _pair(name, _text(v))
        else:
            args += _pair(name, _text(value))
    return args


def _pair(name, text):
    return [f"{name}={text}"] if text.startswith("-") else [name, text]


def _text(value):
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return str(int(value))
    return os.fspath(value) if hasattr(value, "__fspath__") else str(value)


class ScenarioFiles:
    """The files a scenario's Python objects stand for, in `directory` (a fresh temporary one by
    default, removed on exit): a Graph built from arrays as a graph file, a custom source
    as a csv: profile of (k dt, Zs[k]) rows, so both go through dsr-sim's own readers and checks."""

    def __init__(self, directory=None):
        self._temporary = None if directory else tempfile.TemporaryDirectory(prefix="dsr-consensus-")
        self.directory = directory or self._temporary.name

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._temporary:
            self._temporary.cleanup()

    def graph(self, graph):
        if graph is None:
            return None
        if isinstance(graph, Graph):
            if graph.spec is not None:
                return graph.spec
            path = os.path.join(self.directory, "graph.txt")
            graph.write(path)
            return path
        return os.fspath(graph)

    def profile(self, profile, options):
        """A numpy array of Zs[k] becomes a csv: profile whose rows are at t = k dt exactly, so
        the core's interpolation returns Zs[k] itself; `steps` defaults to its length - 1."""
        if profile is None or isinstance(profile, (str, os.PathLike)):
            return profile
        zs = np.asarray(profile, dtype=float)
        if zs.ndim != 1 or zs.size < 2:
            raise ValueError("--profile: a custom source is a 1-d array of Zs[k] with at least 2 values")
        if options.get("steps") is None:
            options["steps"] = zs.size - 1
        dt = float(options.get("dt") if options.get("dt") is not None else _core.PAPER_DT)
        path = os.path.join(self.directory, "source.csv")
        with open(path, "w") as f:
            f.write("time,value\n")
            for k, value in enumerate(zs):
                f.write(f"{float(k) * dt!r},{float(value)!r}\n")
        return "csv:" + path


def scenario_arguments(graph, options, files):
    """The dsr-sim argv of `graph` and the keyword options, with files written to `files`."""
    options = dict(options)
    if "graph" in options and graph is not None:
        raise TypeError("give the graph once: positionally or as graph=")
    graph = options.pop("graph", graph)
    options["profile"] = files.profile(options.get("profile"), options)
    args = option_arguments({"graph": files.graph(graph)})
    return args + option_arguments(options)
