"""Graph: a network of the core, from a generator spec, a graph file or numpy arrays."""
import os

import numpy as np

from . import _core


class Graph:
    """A network: `Graph("grid:5x5")`, `Graph("ring:8")`, `Graph("my-network.txt")`, ...

    Attributes: n (agents), pinned (the ids, 1-based, of the agents listening to the source),
    K (the pinned Laplacian, n by n), B (the source weights, n) and initial (Z[0]), numpy arrays.
    """

    def __init__(self, spec_or_path, *, _text=None, _name=None):
        if _text is None:
            self.spec = os.fspath(spec_or_path)
            info = _core.load_graph(self.spec)
        else:
            self.spec = None
            info = _core.parse_graph(_text, _name)
        self.n = info["n"]
        self.name = info["name"]
        self.K = info["K"]
        self.B = info["B"]
        self.pinned = np.asarray(info["pinned"], dtype=int)
        self.initial = info["initial"]
        self.text = info["text"]

    @classmethod
    def from_adjacency(cls, A, B, initial=None, name="adjacency"):
        """The network whose agent i listens to agent j with weight A[i, j] (row i: its
        in-neighbours) and to the source with weight B[i]; `initial` the states Z_i[0] (zero by
        default). A networkx graph G: Graph.from_adjacency(networkx.to_numpy_array(G), B)."""
        A = np.asarray(A, dtype=float)
        B = np.asarray(B, dtype=float)
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ValueError(f"A: expected a square matrix, got shape {A.shape}")
        n = A.shape[0]
        if B.shape != (n,):
            raise ValueError(f"B: expected {n} source weights, got shape {B.shape}")
        if np.any(np.diag(A) != 0.0):
            raise ValueError("A: the diagonal must be zero (an agent does not listen to itself)")
        lines = [f"agents {n}"]
        for i, j in zip(*np.nonzero(A)):
            lines.append(f"edge {i + 1} {j + 1} {float(A[i, j])!r}")
        lines += [f"source {i + 1} {float(B[i])!r}" for i in np.nonzero(B)[0]]
        if initial is not None:
            initial = np.asarray(initial, dtype=float)
            if initial.shape != (n,):
                raise ValueError(f"initial: expected {n} states, got shape {initial.shape}")
            lines += [f"initial {i + 1} {float(initial[i])!r}" for i in np.nonzero(initial)[0]]
        return cls(None, _text="\n".join(lines) + "\n", _name=name)

    def write(self, path):
        """The graph file, which Graph(path) and --graph PATH read back bit for bit."""
        with open(path, "w") as f:
            f.write(self.text)

    def __repr__(self):
        return f"Graph({self.spec or self.name!r}: n={self.n}, pinned={self.pinned.tolist()})"
