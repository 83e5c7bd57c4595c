#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Reference values of the wind GP from scikit-learn (Debian python3-sklearn), for
test/ground_station/gp/sklearn_reference_test.cpp.

Writes, from a small fixed dataset (24 samples along two seeded flight-like legs):
  sklearn_reference_samples.csv  x,y,z,t,value
  sklearn_reference.json         log marginal likelihood and its gradient at fixed
                                 hyperparameters, posterior mean and std at test points,
                                 and the optimum sklearn reaches from those hyperparameters.
The kernel is ConstantKernel * RBF(ARD) + WhiteKernel, the model of thesis eq. 1.3, with
alpha = 0 so that nothing is added to the diagonal beyond the WhiteKernel.

Run once; commit its outputs:
  ground_station/gp/bench/make_sklearn_reference.py test/ground_station/gp/data
"""
import json
import sys

import numpy as np
import sklearn
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

LENGTH_BOUNDS = (1.0, np.exp(5.0))
# sklearn's ConstantKernel and WhiteKernel hold variances: sigma in [e^-10, e^10].
VARIANCE_BOUNDS = (np.exp(-20.0), np.exp(20.0))


def dataset():
    rng = np.random.RandomState(7)
    rows = []
    for leg, (p0, heading, climb) in enumerate([((0.0, 0.0, 800.0), 0.3, 1.0),
                                                ((60.0, -40.0, 830.0), 2.0, -0.5)]):
        for k in range(12):
            t = 2.0 * k + 0.5 * leg
            x = p0[0] + 15.0 * np.cos(heading) * 2.0 * k
            y = p0[1] + 15.0 * np.sin(heading) * 2.0 * k
            z = p0[2] + climb * 2.0 * k
            w = 2.0 * np.exp(-((x - 40.0) ** 2 + (y + 10.0) ** 2) / (2 * 60.0 ** 2)) \
                * np.cos(0.03 * t) + 0.2 * rng.randn()
            rows.append((x, y, z, t, w))
    return np.array(rows)


def kernel(l, sigma_f, sigma_n):
    return (ConstantKernel(sigma_f ** 2, VARIANCE_BOUNDS) * RBF(l, LENGTH_BOUNDS)
            + WhiteKernel(sigma_n ** 2, VARIANCE_BOUNDS))


def to_ours(theta):
    """sklearn theta = log(sigma_f^2, l_x.. l_t, sigma_n^2) -> ours log(l.., sigma_f, sigma_n)."""
    return np.concatenate([theta[1:5], [0.5 * theta[0], 0.5 * theta[5]]])


def main():
    out_dir = sys.argv[1]
    data = dataset()
    X, y = data[:, :4], data[:, 4]
    np.savetxt(f"{out_dir}/sklearn_reference_samples.csv", data, delimiter=",",
               header="x,y,z,t,value", comments="", fmt="%.17g")

    l0, sf0, sn0 = [30.0, 40.0, 20.0, 15.0], 1.5, 0.3
    fixed = GaussianProcessRegressor(kernel(l0, sf0, sn0), alpha=0.0, optimizer=None).fit(X, y)
    lml, grad = fixed.log_marginal_likelihood(fixed.kernel_.theta, eval_gradient=True)
    # d/dlog sigma = 2 d/dlog sigma^2.
    grad_ours = np.concatenate([grad[1:5], [2.0 * grad[0], 2.0 * grad[5]]])
    X_test = np.array([[10.0, 5.0, 805.0, 3.0], [50.0, -20.0, 825.0, 12.0],
                       [200.0, 100.0, 900.0, 40.0], [30.0, 10.0, 810.0, 8.0]])
    mean, std = fixed.predict(X_test, return_std=True)

    fitted = GaussianProcessRegressor(kernel(l0, sf0, sn0), alpha=0.0,
                                      n_restarts_optimizer=0).fit(X, y)
    theta_opt = to_ours(fitted.kernel_.theta)

    ref = {
        "generator": "ground_station/gp/bench/make_sklearn_reference.py",
        "sklearn_version": sklearn.__version__,
        "samples_csv": "sklearn_reference_samples.csv",
        "hyperparameters": {"length_scales": l0, "sigma_f": sf0, "sigma_n": sn0},
        "log_marginal_likelihood": lml,
        "log_marginal_likelihood_gradient": grad_ours.tolist(),
        "test_inputs": X_test.tolist(),
        # sklearn's std includes the WhiteKernel noise: std^2 = var_f + sigma_n^2.
        "predictive_mean": mean.tolist(),
        "predictive_std_with_noise": std.tolist(),
        "fitted_log_hyperparameters": theta_opt.tolist(),
        "fitted_log_marginal_likelihood": fitted.log_marginal_likelihood_value_,
    }
    with open(f"{out_dir}/sklearn_reference.json", "w") as f:
        json.dump(ref, f, indent=2)
        f.write("\n")
    print(json.dumps(ref, indent=2))


if __name__ == "__main__":
    main()
