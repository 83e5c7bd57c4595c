#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Figures of one cloud mission (thesis figs. 1.10-1.19) from DIR/report.json.

Usage: plot_cloud.py DIR     (writes DIR/figures/*.png; skyobs cloud runs it)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def nan(v):
    return float("nan") if v is None else v


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


def main(folder):
    with open(os.path.join(folder, "report.json")) as f:
        r = json.load(f)
    timing = {}
    if os.path.exists(os.path.join(folder, "timing.json")):
        with open(os.path.join(folder, "timing.json")) as f:
            timing = json.load(f)
    out = os.path.join(folder, "figures")
    os.makedirs(out, exist_ok=True)
    its = r["iterations"]
    t = [it["t"] for it in its]
    n = r["uavs"]
    title = f"{r['mission']} / {r['scenario']} / seed {r['seed']}"

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, [nan(it["rmse_w"]) for it in its], "o-", label="RMSE of w")
    ax.plot(t, [nan(it["std_mean"]) for it in its], "s--", label="mean predicted std (1.11)")
    ax.axhline(0.6, color="grey", lw=0.8, ls=":", label="target 0.6 m/s")
    ax.set(xlabel="planning time [s]", ylabel="[m/s]", title="1.10-1.11 " + title)
    ax.legend()
    save(fig, out, "rmse_w.png")

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, [nan(it["snd_mean"]) for it in its], "o-", label="mean")
    ax.plot(t, [nan(it["snd_std"]) for it in its], "s-", label="std")
    ax.axhline(1.4, color="grey", lw=0.8, ls=":", label="std 1.4")
    ax.set(xlabel="planning time [s]", ylabel="(w - w*) / std", title="1.12 standard normal deviate")
    ax.legend()
    save(fig, out, "snd.png")

    fig, axs = plt.subplots(1, 2, figsize=(8, 3.5))
    for i in range(n):
        axs[0].plot(t, [nan(it["pos_err_xy"][i]) for it in its], ".-", label=f"uav {i}")
        axs[1].plot(t, [nan(it["pos_err_z"][i]) for it in its], ".-", label=f"uav {i}")
    axs[0].set(xlabel="planning time [s]", ylabel="[m]", title="1.14 xy error after open loop")
    axs[1].set(xlabel="planning time [s]", ylabel="[m]", title="z error")
    axs[0].legend()
    save(fig, out, "position_error.png")

    fig, axs = plt.subplots(2, 3, figsize=(10, 5.5))
    names = ["l_x", "l_y", "l_z", "l_t", "sigma_f", "sigma_n"]
    comps = ["u", "v", "w"]
    for k, name in enumerate(names):
        ax = axs.flat[k]
        for c in range(3):
            vals = []
            for it in its:
                h = it["hyperparameters"][c]
                vals.append(h["l"][k] if k < 3 else h[name])
            ax.semilogy(t, vals, ".-", label=comps[c])
        ax.set(title=name, xlabel="t [s]")
    axs.flat[0].legend()
    fig.suptitle("1.15 hyperparameters")
    save(fig, out, "hyperparameters.png")

    s = r["series"]
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
    for i in range(n):
        axs[0].plot(s["t"], [nan(z[i]) for z in s["altitude"]], label=f"uav {i}")
        axs[1].plot(s["t"], [100 * nan(b[i]) for b in s["battery"]], label=f"uav {i}")
    axs[0].axhspan(r["box"]["lower"][2], r["box"]["upper"][2], color="green", alpha=0.15, label="box")
    axs[0].set(xlabel="t [s]", ylabel="altitude [m]", title="1.16 altitudes")
    axs[1].set(xlabel="t [s]", ylabel="battery [%]", title="1.17 battery")
    axs[0].legend()
    save(fig, out, "altitude_battery.png")

    cdf = r["end"]["cov_cdf_50_100s"]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogx(cdf["thresholds"], [100 * f for f in cdf["fraction"]], "o-")
    ax.set(xlabel="k / sigma_f^2", ylabel="values below [%]",
           title="1.19 CDF of covariance values, 50-100 s")
    save(fig, out, "cov_cdf.png")

    fig, ax = plt.subplots(figsize=(5, 3.5))
    e = r["end"]
    ax.bar(["box RMSE w", "box mean std"], [nan(e.get("box_rmse_w")), nan(e.get("box_std_mean"))])
    ax.set(ylabel="[m/s]", title=f"1.18 box at t = {e.get('box_t', float('nan')):.0f} s")
    save(fig, out, "box_rmse.png")

    if timing:
        fig, ax = plt.subplots(figsize=(5, 3.5))
        parts = ["gp_fit_s", "planning_s", "simulation_s", "report_s", "figures_s"]
        vals = [timing.get(p, 0.0) for p in parts]
        ax.bar([p[:-2] for p in parts], vals)
        ax.set(ylabel="wall [s]", title=f"where the {timing.get('wall_s', 0):.1f} s went")
        save(fig, out, "timing.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
