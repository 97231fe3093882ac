#!/usr/bin/env python3
"""The paper's figures 3 and 4 side by side: grid:5x5, the ramp of launch/scenarios/paper-grid.ini,
the standard law (beta = 0, figure 3) and DSR (beta = 0.95, figure 4). Writes figure3.png.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/figure3.py --out /tmp/figures
"""
import argparse
import os

import matplotlib.pyplot as plt

import dsr_consensus as dsr

PAPER = dict(graph="grid:5x5", profile="ramp", ramp_time=0.543178, zd=0.02, steps=2000)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="directory of figure3.png")
    out = parser.parse_args().out
    os.makedirs(out, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, beta, title in zip(axes, (0.0, 0.95), ("Fig. 3: standard consensus", "Fig. 4: with DSR")):
        r = dsr.simulate(beta=beta, **PAPER)
        ax.plot(r.t, r.z, linewidth=0.8)
        ax.plot(r.t, r.zs, "k--", linewidth=2, label="$Z_s$")
        settled = r.metrics["settling_time"]
        ax.set_title(f"{title} (beta {beta:g}): $T_s$ = "
                     + (f"{settled:.3f} s" if settled is not None else "not settled"))
        ax.set_xlabel("time t [s]")
        ax.grid(True)
        ax.legend(loc="lower right")
        print(f"beta {beta:g}: settling_steps {r.metrics['settling_steps']}, delta_star {r.metrics['delta_star']}")
    axes[0].set_ylabel("Z [m/s]")
    fig.tight_layout()
    path = os.path.join(out, "figure3.png")
    fig.savefig(path, dpi=100)
    print(path)


if __name__ == "__main__":
    main()
