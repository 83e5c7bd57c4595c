#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Figure of one crop mission (like thesis fig. 3.6) from DIR/graph.json and DIR/report.json.

Usage: plot_crop.py DIR     (writes DIR/figures/covisibility.png; skyobs crop runs it)

The covisibility graph of the final map drawn over the ground truth: keyframes at their SLAM
positions aligned on W (Sim3), the reference keyframe (the first) and every hundredth marked,
edges shaded by their covisibility weight (solid blue: most shared landmarks, pale grey:
fewest; the thesis shades by the error model's learned weights, which the SLAM does not
have), loop edges in red, the true keyframe trajectory in black. Coordinates in km.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def main(folder):
    with open(os.path.join(folder, "graph.json")) as f:
        g = json.load(f)
    with open(os.path.join(folder, "report.json")) as f:
        r = json.load(f)
    out = os.path.join(folder, "figures")
    os.makedirs(out, exist_ok=True)
    kfs = g["keyframes"]
    fig, ax = plt.subplots(figsize=(7, 6))
    if kfs:
        truth = [(k["truth"][0] / 1e3, k["truth"][1] / 1e3) for k in kfs]
        est = [(k["aligned"][0] / 1e3, k["aligned"][1] / 1e3) for k in kfs]
        ax.plot([p[0] for p in truth], [p[1] for p in truth], "-", color="black", lw=0.8,
                label="ground truth")
        edges = sorted(g["edges"], key=lambda e: e[2])
        if edges:
            wmax = max(e[2] for e in edges)
            wmin = min(e[2] for e in edges)
            span = max(1, wmax - wmin)
            segs, colours = [], []
            for i, j, w in edges:
                a = (w - wmin) / span
                segs.append([est[i], est[j]])
                # pale grey (lowest weight) to solid blue (highest)
                colours.append((0.8 * (1 - a), 0.8 * (1 - a), 0.8 + 0.2 * a, 0.3 + 0.7 * a))
            ax.add_collection(LineCollection(segs, colors=colours, linewidths=0.8))
        loops = [[est[i], est[j]] for i, j in g.get("loop_edges", [])]
        if loops:
            ax.add_collection(LineCollection(loops, colors="red", linewidths=1.5, label="loop edges"))
        ax.plot([p[0] for p in est], [p[1] for p in est], ".", color="tab:blue", ms=3,
                label="keyframes (aligned)")
        ax.plot(est[0][0], est[0][1], "o", color="tab:orange", ms=8, label="reference keyframe")
        hundred = [est[k] for k in range(100, len(est), 100)]
        if hundred:
            ax.plot([p[0] for p in hundred], [p[1] for p in hundred], "*", color="tab:green",
                    ms=10, label="every 100th keyframe")
    ate = r.get("ate_rmse_m")
    title = f"{r['mission']} seed {r['seed']}: {r['keyframes']} keyframes"
    if ate is not None:
        title += f", ATE {ate:.2f} m ({r['ate_percent_of_length']:.2f} %)"
    ax.set(xlabel="x [km] (east)", ylabel="y [km] (north)", title=title)
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "covisibility.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
