#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""skyobs gp fit against scikit-learn's GaussianProcessRegressor, in one run.

For n = 300 and 600 samples of a smooth synthetic 4D wind field (a drifting, decaying
updraft and a travelling ripple) measured at 1 Hz by three UAVs along flight-like paths (15 m/s, a heading change
every 20 s, slow climbs), seeded, both fit one GP with the kernel of thesis eq. 1.3:
  sklearn: ConstantKernel * RBF(ARD) + WhiteKernel, the bounds of thesis 1.4.1.3
           (l in [1, e^5]; sigma_f^2, sigma_n^2 in [e^-20, e^20]), n_restarts_optimizer = 9;
  skyobs:  skyobs gp fit --restarts 9, from the same initial hyperparameters (basin-hopping
           restarts, the default; then again with sklearn's uniform restarts).
It prints both log marginal likelihoods, both times and their ratio, then the online step
(`--online`: warm start from the fit on all but the last 10 s of samples, 0 and 1 restart).

  ground_station/gp/bench/bench_vs_sklearn.py --skyobs build/tools/skyobs [--sizes 300 600]
Needs Debian's python3-sklearn. Prints figures; it is not a test.
"""
import argparse
import json
import os
import subprocess
import tempfile
import time
import warnings

import numpy as np
import sklearn
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

INITIAL = {"length_scales": [10.0, 10.0, 10.0, 10.0], "sigma_f": 1.0, "sigma_n": 0.1}
NUM_UAVS = 3


def wind_w(p, t):
    """Vertical wind [m/s]: a thermal of 60 m radius drifting east at 1 m/s and slowly
    weakening, layered in altitude, plus a travelling gravity-wave-like ripple."""
    x0, y0 = -50.0 + 1.0 * t, 20.0
    r2 = (p[0] - x0) ** 2 + (p[1] - y0) ** 2
    core = 3.0 * np.exp(-r2 / (2 * 60.0 ** 2)) * np.exp(-t / 600.0)
    return (core * np.sin(np.pi * (p[2] - 500.0) / 400.0)
            + 0.6 * np.sin(p[0] / 35.0 + p[2] / 50.0 + t / 20.0))


def dataset(n, seed):
    rng = np.random.RandomState(seed)
    rows = []
    per_uav = n // NUM_UAVS
    for uav in range(NUM_UAVS):
        p = np.array([rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(750, 900)])
        psi = rng.uniform(0, 2 * np.pi)
        climb = rng.uniform(-1.0, 1.0)
        for k in range(per_uav):
            if k % 20 == 0:
                psi += rng.uniform(-1.5, 1.5)
                climb = rng.uniform(-1.0, 1.0)
            p = p + np.array([15.0 * np.cos(psi), 15.0 * np.sin(psi), climb])
            t = float(k)
            rows.append((p[0], p[1], p[2], t, wind_w(p, t) + 0.25 * rng.randn()))
    rows.sort(key=lambda r: r[3])  # the mapper keeps samples in time order
    return np.array(rows)


def sklearn_fit(data, restarts, seed):
    X, y = data[:, :4], data[:, 4]
    kernel = (ConstantKernel(INITIAL["sigma_f"] ** 2, (np.exp(-20), np.exp(20)))
              * RBF(INITIAL["length_scales"], (1.0, np.exp(5)))
              + WhiteKernel(INITIAL["sigma_n"] ** 2, (np.exp(-20), np.exp(20))))
    gpr = GaussianProcessRegressor(kernel, n_restarts_optimizer=restarts, random_state=seed)
    start = time.perf_counter()
    gpr.fit(X, y)
    return gpr.log_marginal_likelihood_value_, time.perf_counter() - start, gpr.kernel_


def skyobs_fit(skyobs, csv, restarts, seed, init, strategy="basin", extra=()):
    h = init
    init_arg = ",".join(str(v) for v in h["length_scales"] + [h["sigma_f"], h["sigma_n"]])
    # `skyobs gp ...`, or the skyobs-gp executable it runs.
    sub = [] if os.path.basename(skyobs) == "skyobs-gp" else ["gp"]
    cmd = [skyobs] + sub + ["fit", "--samples", csv, "--restarts", str(restarts),
           "--seed", str(seed), "--init", init_arg, "--restart-strategy", strategy, *extra]
    start = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - start
    return json.loads(out), wall


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skyobs", required=True,
                        help="path to the skyobs command (or to build/tools/skyobs-gp)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[300, 600])
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--restarts", type=int, default=9)
    args = parser.parse_args()
    warnings.filterwarnings("ignore")  # sklearn's ConvergenceWarning at the l <= e^5 bound
    print(f"scikit-learn {sklearn.__version__}, numpy {np.__version__}; "
          f"{args.restarts} restarts; seed {args.seed}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            data = dataset(n, args.seed + n)
            csv = os.path.join(tmp, f"samples_{n}.csv")
            np.savetxt(csv, data, delimiter=",", header="x,y,z,t,value", comments="",
                       fmt="%.17g")
            lml_sk, t_sk, kernel_sk = sklearn_fit(data, args.restarts, args.seed)
            ours, wall = skyobs_fit(args.skyobs, csv, args.restarts, args.seed, INITIAL)
            print(f"n = {n}")
            print(f"  sklearn : log L = {lml_sk:12.4f}   {t_sk:8.3f} s   {kernel_sk}")
            h = ours["hyperparameters"]
            print(f"  skyobs  : log L = {ours['log_marginal_likelihood']:12.4f}   "
                  f"{ours['seconds']:8.3f} s (process {wall:.3f} s), "
                  f"{ours['evaluations']} evaluations, {ours['status']}; "
                  f"l = {np.round(h['length_scales'], 3).tolist()}, "
                  f"sigma_f = {h['sigma_f']:.4f}, sigma_n = {h['sigma_n']:.4f}")
            print(f"  delta log L (skyobs - sklearn) = "
                  f"{ours['log_marginal_likelihood'] - lml_sk:+.4f}; "
                  f"time ratio sklearn / skyobs = {t_sk / ours['seconds']:.1f}x")
            uni, _ = skyobs_fit(args.skyobs, csv, args.restarts, args.seed, INITIAL, "uniform")
            print(f"  skyobs, sklearn's uniform restarts: log L = "
                  f"{uni['log_marginal_likelihood']:12.4f}   {uni['seconds']:8.3f} s, "
                  f"{uni['evaluations']} evaluations; ratio {t_sk / uni['seconds']:.1f}x")
            # Online step: the previous optimum, 10 s (30 samples) older, as warm start, with
            # the mapper's options (`skyobs gp bench` gives the median of several).
            csv_prev = os.path.join(tmp, f"samples_{n}_prev.csv")
            np.savetxt(csv_prev, data[:-10 * NUM_UAVS], delimiter=",", fmt="%.17g")
            prev, _ = skyobs_fit(args.skyobs, csv_prev, args.restarts, args.seed, INITIAL)
            for restarts in (0, 1):
                online, _ = skyobs_fit(args.skyobs, csv, restarts, args.seed + 1,
                                       prev["hyperparameters"], extra=["--online"])
                print(f"  online  : warm start + {restarts} restart: log L = "
                      f"{online['log_marginal_likelihood']:12.4f}   {online['seconds']:.3f} s, "
                      f"{online['evaluations']} evaluations", flush=True)


if __name__ == "__main__":
    main()
