#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Figures of `skyobs errmodel eval` (thesis 3.5.3-3.5.4), drawn from REPORT_DIR:

  calibration.png          fig. 3.22: fraction of pairs within k sigma, k = 1..6, realized
                           (model, Hessian baseline) against expected
  hist_error.png           fig. 3.18: histogram of the true relative error e [m]
  hist_sigma.png           fig. 3.19: histogram of the predicted sigma [m] (and the baseline's)
  hist_ratio.png           fig. 3.20: histogram of e / sigma with the density the model assumes
  hist_ratio_distance.png  fig. 3.21: 2-D histogram of e / sigma against |p_k - p_l| [m]
  example_errors.png       fig. 3.7: e_0l and the 1-sigma band of one graph, against l
  example_matrices.png     fig. 3.8: e_kl and sigma_kl of that graph, each normalised by its max

Inputs (written by the command): report.json, figures.json, pairs.f32, example.f32.
Usage: plot_errmodel.py REPORT_DIR
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def expected_density(distribution, u):
    """Density of e / sigma under the law the model assumes (error_distribution.hpp)."""
    if distribution == "maxwell":
        return math.sqrt(2.0 / math.pi) * u**2 * np.exp(-0.5 * u**2)
    return math.sqrt(2.0 / math.pi) * np.exp(-0.5 * u**2)  # half-normal


def calibration_figure(report, out):
    model = report["calibration"]
    base = report.get("baseline_calibration")
    k = np.array([r["sigma"] for r in model])
    fig, (ax, tab) = plt.subplots(2, 1, figsize=(7, 6), gridspec_kw={"height_ratios": [3, 1.3]})
    width = 0.27
    ax.bar(k - width, [r["expected"] for r in model], width, label="expected", color="0.6")
    ax.bar(k, [r["realized"] for r in model], width, label="model", color="tab:orange")
    if base:
        ax.bar(k + width, [r["realized"] for r in base], width, label="Hessian baseline",
               color="tab:blue")
    ax.set_xlabel("k (pairs with e <= k sigma)")
    ax.set_ylabel("fraction of pairs")
    ax.set_xticks(k)
    ax.set_ylim(0, 1.05)
    title = "Calibration ({} law, {} pairs)".format(report["distribution"], report["pairs"])
    if not base:
        title += ": no baseline in the data"
    ax.set_title(title)
    ax.legend(loc="lower right")
    rows = [["expected"] + ["%.4f" % r["expected"] for r in model],
            ["model"] + ["%.4f" % r["realized"] for r in model]]
    if base:
        rows.append(["baseline"] + ["%.4f" % r["realized"] for r in base])
    tab.axis("off")
    tab.table(cellText=rows, colLabels=[""] + ["%d sigma" % v for v in k], loc="center")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "calibration.png"), dpi=100)
    plt.close(fig)


def histogram(values, labels, xlabel, title, path, density=None):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    finite = [v[np.isfinite(v)] for v in values]
    hi = max(np.percentile(v, 99.5) for v in finite if v.size)
    bins = np.linspace(0.0, hi if hi > 0 else 1.0, 80)
    for v, label in zip(finite, labels):
        ax.hist(v, bins=bins, density=density is not None, histtype="step", linewidth=1.5,
                label=label)
    if density is not None:
        u = np.linspace(0.0, bins[-1], 400)
        ax.plot(u, density(u), "k--", label="assumed density")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("density" if density is not None else "pairs")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_errmodel.py REPORT_DIR")
    out = sys.argv[1]
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    with open(os.path.join(out, "figures.json")) as f:
        meta = json.load(f)
    pairs = np.fromfile(os.path.join(out, meta["pairs_file"]), dtype="<f4").reshape(-1, 4)
    e, sigma, base, dist = pairs.T
    has_base = meta["has_baseline"]
    law = report["distribution"]
    note = " (every {}th pair)".format(meta["stride"]) if meta["stride"] > 1 else ""

    calibration_figure(report, out)
    histogram([e], ["true error"], "e [m]", "Relative error" + note,
              os.path.join(out, "hist_error.png"))
    histogram([sigma, base] if has_base else [sigma],
              ["model", "Hessian baseline"] if has_base else ["model"], "sigma [m]",
              "Predicted standard deviation" + note, os.path.join(out, "hist_sigma.png"))
    histogram([e / sigma, e / base] if has_base else [e / sigma],
              ["model", "Hessian baseline"] if has_base else ["model"], "e / sigma",
              "Error over predicted sigma" + note, os.path.join(out, "hist_ratio.png"),
              density=lambda u: expected_density(law, u))

    panels = [("model", e / sigma)] + ([("Hessian baseline", e / base)] if has_base else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.5), squeeze=False)
    for ax, (label, ratio) in zip(axes[0], panels):
        ok = np.isfinite(ratio)
        top = max(float(np.percentile(ratio[ok], 99.5)), 1e-6)
        h = ax.hist2d(dist[ok], ratio[ok], bins=[60, 60], range=[[0, dist.max() or 1], [0, top]],
                      norm=LogNorm(), cmap="viridis")
        fig.colorbar(h[3], ax=ax, label="pairs")
        ax.set_xlabel("|p_k - p_l| [m]")
        ax.set_ylabel("e / sigma")
        ax.set_title(label + note)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hist_ratio_distance.png"), dpi=100)
    plt.close(fig)

    ex = meta["example"]
    n = ex["n"]
    mats = np.fromfile(os.path.join(out, ex["file"]), dtype="<f4").reshape(-1, n, n)
    named = dict(zip(ex["matrices"], mats))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    l = np.arange(n)
    ax.fill_between(l, 0, named["sigma"][0], color="tab:orange", alpha=0.4,
                    label="model: 1 sigma")
    if "baseline_sigma" in named:
        ax.plot(l, named["baseline_sigma"][0], color="tab:blue", label="Hessian baseline sigma")
    ax.plot(l, named["e"][0], "k", label="true error e_0l")
    ax.set_xlabel("keyframe l")
    ax.set_ylabel("[m]")
    ax.set_title("Relative error to keyframe 0, graph " + ex["name"])
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "example_errors.png"), dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(named), figsize=(5 * len(named), 4.5), squeeze=False)
    titles = {"e": "true error e / max", "sigma": "model sigma / max",
              "baseline_sigma": "baseline sigma / max"}
    for ax, name in zip(axes[0], ex["matrices"]):
        m = named[name]
        im = ax.imshow(m / max(float(m.max()), 1e-12), cmap="viridis", vmin=0, vmax=1)
        ax.set_title(titles[name])
        ax.set_xlabel("l")
        ax.set_ylabel("k")
        fig.colorbar(im, ax=ax)
    fig.suptitle("Graph " + ex["name"] + " (%d keyframes)" % n)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "example_matrices.png"), dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
