#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Comparison figures of a batch of cloud missions (thesis 1.4.2) from DIR/batch.json.

Usage: plot_batch.py DIR     (writes DIR/figures/*.png; skyobs batch runs it)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def nan(v):
    return float("nan") if v is None else v


def main(folder):
    with open(os.path.join(folder, "batch.json")) as f:
        agg = json.load(f)
    out = os.path.join(folder, "figures")
    os.makedirs(out, exist_ok=True)
    names = list(agg)
    for key, label in [("rmse_w", "RMSE of w [m/s] (1.10)"), ("std_mean", "mean std [m/s] (1.11)"),
                       ("snd_std", "std of the standard normal deviate (1.12)"),
                       ("altitude", "mean altitude [m] (1.16)"), ("battery", "battery (1.17)")]:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for name in names:
            its = agg[name]["iterations"]
            t = [it["t"] for it in its]
            m = [nan(it[key]["mean"]) for it in its]
            s = [nan(it[key]["std"]) for it in its]
            line, = ax.plot(t, m, label=f"{name} ({agg[name]['runs']} runs)")
            ax.plot(t, [a - b for a, b in zip(m, s)], ls="--", color=line.get_color(), lw=0.8)
            ax.plot(t, [a + b for a, b in zip(m, s)], ls="--", color=line.get_color(), lw=0.8)
        ax.set(xlabel="planning time [s]", ylabel=label)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"{key}.png"), dpi=110)
        plt.close(fig)
    # Fig. 1.13: the error along the plans made at 100 s and 290 s, up to 20 s ahead.
    fig, axs = plt.subplots(2, 1, figsize=(6, 6))
    for ax, t0 in zip(axs, (100.0, 290.0)):
        for name in names:
            for it in agg[name]["iterations"]:
                if it["t"] == t0 and "error_ahead_w" in it:
                    dt = nan(it["error_ahead_dt"])
                    m = [nan(e["mean"]) for e in it["error_ahead_w"]]
                    ax.plot([k * dt for k in range(len(m))], m, "o-", ms=3, label=name)
        ax.set(xlabel="time ahead [s]", ylabel="|w error| [m/s]",
               title=f"1.13 along the plans made at t = {t0:.0f} s")
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_ahead.png"), dpi=110)
    plt.close(fig)
    # As the thesis draws them: a violin and a box per scenario, whiskers at the 9th and
    # 91st percentiles, the mean a red square.
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
    for ax, key, scale, ylabel, title in [
            (axs[0], "final_battery", 100, "battery left at the end [%]", "1.17 final battery"),
            (axs[1], "box_rmse_w", 1, "[m/s]", "1.18 box RMSE of w at the end")]:
        data = [[scale * v for v in agg[n][key] if v is not None] for n in names]
        shown = [k for k, d in enumerate(data) if d]
        if shown:
            ax.violinplot([data[k] for k in shown], positions=[k + 1 for k in shown],
                          showextrema=False)
            ax.boxplot([data[k] for k in shown], positions=[k + 1 for k in shown],
                       whis=(9, 91), showmeans=True, widths=0.25,
                       meanprops={"marker": "s", "markerfacecolor": "red",
                                  "markeredgecolor": "red"})
        ax.set_xticks(range(1, len(names) + 1))
        ax.set_xticklabels([f"{n} ({len(d)})" for n, d in zip(names, data)])
        ax.set(ylabel=ylabel, title=title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "final_battery_box_rmse.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
