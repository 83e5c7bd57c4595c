// SPDX-License-Identifier: MIT
#include "skyobs/gp/information_normalizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyobs/gp/information_metrics.hpp"

namespace skyobs::gp {
namespace {

// Relative difference of the anchors below which eq. 1.8 is treated as degenerate.
constexpr double kDegenerateAnchors = 1e-9;  // [-]

// Velocity of a straight trajectory along spatial axis `axis` (0 x, 1 y, 2 z); along z,
// climbing at vz with the horizontal part along `horizontal_axis`.
Eigen::Vector3d velocity(int axis, int horizontal_axis, double airspeed, double vz) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (axis != 2) {
    v[axis] = airspeed;
  } else {
    v[2] = vz;
    v[horizontal_axis] = std::sqrt(airspeed * airspeed - vz * vz);
  }
  return v;
}

}  // namespace

InformationNormalizer::InformationNormalizer(const Hyperparameters& hyperparameters,
                                             const Options& options)
    : options_(options) {
  if (!(options.airspeed > 0.0) || !(options.sample_period > 0.0) || options.num_samples < 1 ||
      !(options.max_climb_rate > 0.0 && options.max_climb_rate < options.airspeed)) {
    throw std::invalid_argument(
        "gp::InformationNormalizer::Options: airspeed = " + std::to_string(options.airspeed) +
        " m/s, sample_period = " + std::to_string(options.sample_period) +
        " s, num_samples = " + std::to_string(options.num_samples) +
        ", max_climb_rate = " + std::to_string(options.max_climb_rate) +
        " m/s, expected V > 0, dt > 0, m >= 1 and 0 < max_climb_rate < V");
  }
  const SeArdKernel kernel(hyperparameters);
  const Eigen::Vector3d l = hyperparameters.length_scales.head<3>();
  int shortest = 0;
  int longest = 0;
  for (int d = 1; d < 3; ++d) {  // ties go to the lower axis, deterministically
    if (l[d] < l[shortest]) shortest = d;
    if (l[d] > l[longest]) longest = d;
  }
  const int shorter_horizontal = l[1] < l[0] ? 1 : 0;
  const int longer_horizontal = l[1] > l[0] ? 1 : 0;
  v_best_W_ = velocity(shortest, shorter_horizontal, options.airspeed, options.max_climb_rate);
  v_passable_W_ = velocity(longest, longer_horizontal, options.airspeed, options.max_climb_rate);
  v_best_ = t_optimality_along(kernel, v_best_W_);
  v_passable_ = t_optimality_along(kernel, v_passable_W_);
  if (std::abs(v_best_ - v_passable_) <= kDegenerateAnchors * std::abs(v_best_)) {
    v_passable_W_.setZero();
    v_passable_ = t_optimality_along(kernel, v_passable_W_);
  }
}

double InformationNormalizer::utility(double v_t) const {
  if (!std::isfinite(v_t)) {
    throw std::invalid_argument("gp::InformationNormalizer::utility: v_T = " + std::to_string(v_t) +
                                ", expected a finite value");
  }
  const double u = (v_t + v_best_ - 2.0 * v_passable_) / (2.0 * (v_best_ - v_passable_));
  return std::clamp(u, 0.0, 1.0);
}

double InformationNormalizer::t_optimality_along(const SeArdKernel& kernel,
                                                 const Eigen::Vector3d& v_W) const {
  Inputs X(options_.num_samples, kInputDim);
  for (int k = 0; k < options_.num_samples; ++k) {
    const double t = k * options_.sample_period;
    X.row(k) << (t * v_W).transpose(), t;
  }
  return t_optimality(kernel.matrix(X, X), kernel.hyperparameters().sigma_n);
}

}  // namespace skyobs::gp
