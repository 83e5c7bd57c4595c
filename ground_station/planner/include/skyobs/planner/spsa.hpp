// SPDX-License-Identifier: MIT
#pragma once

#include <functional>

#include <Eigen/Core>

#include "skyobs/planner/feasible_set.hpp"

namespace skyobs::planner {

/// Settings of constrained SPSA (thesis 1.3.2.2, [Spall 1998]).
struct SpsaOptions {
  int iterations = 400;  ///< k = 0..iterations-1, thesis 1.4.1.4
  double alpha = 0.602;  ///< decay of a_k, eq. 1.15
  double gamma = 0.101;  ///< decay of c_k, eq. 1.15
  /// c of eq. 1.15 per variable: the initial perturbation magnitude (thesis: about 5 % of
  /// each variable's range).
  Eigen::VectorXd c;
  /// Gradient estimates at x0 used to set a (thesis: "a few initial iterations"):
  ///   a = initial_step mean_i c_i / mean_{k,i} |g_hat_k,i(x0)|,
  /// so that the first steps move each variable by about initial_step times its
  /// perturbation. Extra cost: 2 evaluations each.
  int gain_estimates = 4;
  /// The first step over the perturbation c. The thesis sets them "at same order". 2 is
  /// the default: SPSA's estimate of each gradient component carries the other components
  /// as noise, so |g_hat| overstates the useful slope by about sqrt(p) and a step of c
  /// converges slowly; beyond 2 there is no clear gain (docs/results/slam_tuning.md).
  double initial_step = 2.0;
  void validate(int dimension) const;  ///< @throws std::invalid_argument
};

/// What maximize_spsa did.
struct SpsaSummary {
  Eigen::VectorXd x;    ///< best feasible point evaluated (x0 if nothing beat it)
  double value = 0.0;   ///< objective at x
  double a = 0.0;       ///< the gain a that was set from the first gradient estimates
  int evaluations = 0;  ///< objective calls
};

/// Maximises `objective` over the set `project` maps into by constrained SPSA:
///
///   g_hat_k,i = (U(x_k + c_k Delta_k) - U(x_k - c_k Delta_k)) / (2 c_k,i Delta_k,i)  (1.13)
///   x_(k+1)   = Pi(x_k + a_k g_hat_k)                                                (1.12)
///   a_k = a / (k + 1)^alpha,  c_k = c / (k + 1)^gamma                                (1.15)
///
/// with Delta_k symmetric Bernoulli +-1. The two perturbed points are projected before
/// they are evaluated (the objective is only defined on the feasible set); g_hat still
/// divides by the unprojected perturbation, as in [Sadegh 1997]. Because the iterates of
/// SPSA are not monotone, the best point evaluated (perturbed points included, each
/// feasible) is returned, and x0 unless something beats f0.
///
/// @param x0 feasible start, @param f0 objective(x0). Deterministic given `rng`'s state.
/// @throws std::invalid_argument on bad options.
SpsaSummary maximize_spsa(const std::function<double(const Eigen::VectorXd&)>& objective,
                          const std::function<void(Eigen::VectorXd*)>& project,
                          const Eigen::VectorXd& x0, double f0, const SpsaOptions& options,
                          Rng* rng);

}  // namespace skyobs::planner
