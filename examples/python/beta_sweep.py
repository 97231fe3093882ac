#!/usr/bin/env python3
"""Settling steps against beta on rings, grids and tori of several sizes (dsr_consensus.sweep),
with the best beta of dsr_consensus.tune marked. Writes beta_sweep.png.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/beta_sweep.py --out /tmp/figures
"""
import argparse
import os

import matplotlib.pyplot as plt
import numpy as np

import dsr_consensus as dsr

FAMILIES = {"ring": ["ring:9", "ring:16", "ring:25"],
            "grid": ["grid:3x3", "grid:4x4", "grid:5x5"],
            "torus": ["torus:3x3", "torus:4x4", "torus:5x5"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="directory of beta_sweep.png")
    parser.add_argument("--steps", type=int, default=6000, help="horizon of every point")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4), sharey=True)
    for ax, (family, graphs) in zip(axes, FAMILIES.items()):
        rows = dsr.sweep(graph=None, sweep=["beta=0:0.95:0.05", "graph=" + ",".join(graphs)],
                         steps=args.steps, as_array=True)
        for graph in graphs:
            mine = rows[rows["graph"] == graph]
            line, = ax.plot(mine["beta"], mine["settling_steps"], "o-", markersize=3, label=graph)
            best = dsr.tune(graph)["best_beta"]
            ax.axvline(best["beta"], color=line.get_color(), linestyle=":", linewidth=1)
            print(f"{graph}: fewest settling steps {np.nanmin(mine['settling_steps']):.0f}, "
                  f"best beta (spectral radius) {best['beta']:.3f}")
        ax.set_title(f"{family}: settling steps against beta")
        ax.set_xlabel("beta (dotted: tune()'s best)")
        ax.set_yscale("log")
        ax.grid(True, which="both")
        ax.legend()
    axes[0].set_ylabel("settling steps k_Ts")
    fig.tight_layout()
    path = os.path.join(args.out, "beta_sweep.png")
    fig.savefig(path, dpi=100)
    print(path)


if __name__ == "__main__":
    main()
