// SPDX-License-Identifier: MIT
#include "skyobs/planner/spsa.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::planner {

void SpsaOptions::validate(int dimension) const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("planner::SpsaOptions: " + what);
  };
  if (iterations < 0) fail("iterations = " + std::to_string(iterations) + ", expected >= 0");
  if (!(alpha > 0.0 && alpha <= 1.0))
    fail("alpha = " + std::to_string(alpha) + ", expected in (0, 1]");
  if (!(gamma > 0.0 && gamma < alpha)) {
    fail("gamma = " + std::to_string(gamma) + ", expected in (0, alpha)");
  }
  if (c.size() != dimension || !(c.array() > 0.0).all() || !c.allFinite()) {
    fail("c has size " + std::to_string(c.size()) + ", expected " + std::to_string(dimension) +
         " finite values > 0");
  }
  if (!(initial_step > 0.0 && std::isfinite(initial_step))) {
    fail("initial_step = " + std::to_string(initial_step) + ", expected finite and > 0");
  }
  if (gain_estimates < 1) {
    fail("gain_estimates = " + std::to_string(gain_estimates) + ", expected >= 1");
  }
}

SpsaSummary maximize_spsa(const std::function<double(const Eigen::VectorXd&)>& objective,
                          const std::function<void(Eigen::VectorXd*)>& project,
                          const Eigen::VectorXd& x0, double f0, const SpsaOptions& options,
                          Rng* rng) {
  options.validate(static_cast<int>(x0.size()));
  if (rng == nullptr) throw std::invalid_argument("planner::maximize_spsa: null rng");
  const Eigen::Index p = x0.size();

  SpsaSummary summary;
  summary.x = x0;
  summary.value = f0;
  Eigen::VectorXd delta(p), plus(p), minus(p), gradient(p);

  // One two-sided estimate at x with perturbation c_k (eq. 1.13); also keeps the best
  // feasible point evaluated.
  auto estimate = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& c_k) {
    for (Eigen::Index i = 0; i < p; ++i) delta[i] = rng->sign();
    plus = x + c_k.cwiseProduct(delta);
    minus = x - c_k.cwiseProduct(delta);
    project(&plus);
    project(&minus);
    const double f_plus = objective(plus);
    const double f_minus = objective(minus);
    summary.evaluations += 2;
    if (f_plus > summary.value) {
      summary.value = f_plus;
      summary.x = plus;
    }
    if (f_minus > summary.value) {
      summary.value = f_minus;
      summary.x = minus;
    }
    gradient = ((f_plus - f_minus) * 0.5) * (c_k.cwiseProduct(delta)).cwiseInverse();
  };

  // a from the first gradient estimates at x0 (thesis 1.3.2.2): the first step a g_hat
  // should move the variables by about their perturbation c.
  double mean_abs_gradient = 0.0;
  for (int e = 0; e < options.gain_estimates; ++e) {
    estimate(x0, options.c);
    mean_abs_gradient += gradient.cwiseAbs().mean();
  }
  mean_abs_gradient /= options.gain_estimates;
  summary.a =
      mean_abs_gradient > 0.0 ? options.initial_step * options.c.mean() / mean_abs_gradient : 0.0;
  if (summary.a == 0.0) return summary;  // flat around x0: nothing to climb

  Eigen::VectorXd x = x0;
  for (int k = 0; k < options.iterations; ++k) {
    const double a_k = summary.a / std::pow(k + 1.0, options.alpha);
    const Eigen::VectorXd c_k = options.c / std::pow(k + 1.0, options.gamma);
    estimate(x, c_k);
    x += a_k * gradient;  // ascent, eq. 1.12
    project(&x);
  }
  const double f_final = objective(x);
  ++summary.evaluations;
  if (f_final > summary.value) {
    summary.value = f_final;
    summary.x = x;
  }
  return summary;
}

}  // namespace skyobs::planner
