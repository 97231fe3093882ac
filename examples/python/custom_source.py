#!/usr/bin/env python3
"""A custom source signal, a numpy array of Zs[k]: a staircase with a sinusoid on its last
step, followed by grid:5x5 with and without DSR. Writes custom_source.png.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/custom_source.py --out /tmp/figures
"""
import argparse
import os

import matplotlib.pyplot as plt
import numpy as np

import dsr_consensus as dsr

DT = 7.5131e-4  # the paper's dt, dsr-sim's default


def source(steps):
    k = np.arange(steps + 1)
    zs = 0.01 * (k >= 1) + 0.01 * (k >= steps // 3)
    late = k >= 2 * steps // 3
    return zs + late * 0.004 * np.sin(2 * np.pi * (k - 2 * steps // 3) * DT / 0.3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="directory of custom_source.png")
    out = parser.parse_args().out
    os.makedirs(out, exist_ok=True)
    zs = source(3000)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, beta in zip(axes, (0.0, 0.95)):
        r = dsr.simulate("grid:5x5", profile=zs, beta=beta)  # steps: len(zs) - 1
        assert np.array_equal(r.zs, zs)  # each Zs[k] is used as given
        ax.plot(r.t, r.z, linewidth=0.8)
        ax.plot(r.t, r.zs, "k--", linewidth=2, label="$Z_s$ (numpy array)")
        lag = np.abs(r.z - r.zs[:, None]).max(axis=1)[int(0.9 * len(zs)):].max()
        ax.set_title(f"grid:5x5, beta {beta:g}: largest |Z - Zs| late on {lag:.2e}")
        ax.set_xlabel("time t [s]")
        ax.grid(True)
        ax.legend(loc="lower right")
        print(f"beta {beta:g}: largest |Z_i - Zs| over the last 10% {lag:.3e}")
    axes[0].set_ylabel("Z [m/s]")
    fig.tight_layout()
    path = os.path.join(out, "custom_source.png")
    fig.savefig(path, dpi=100)
    print(path)


if __name__ == "__main__":
    main()
