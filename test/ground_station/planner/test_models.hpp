// SPDX-License-Identifier: MIT
// Synthetic wind and information models for the planner tests.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "skyobs/planner/models.hpp"

namespace skyobs::planner::testing {

/// A uniform wind plus an optional Gaussian updraft w_z = w0 exp(-r^2 / (2 radius^2))
/// centred on (x0, y0).
class SyntheticWind : public WindModel {
 public:
  Eigen::Vector3d uniform = Eigen::Vector3d::Zero();  // [m/s]
  double updraft = 0.0;                               // [m/s] w0
  double radius = 50.0;                               // [m]
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();   // [m]
  Eigen::Vector3d mean_wind(const Eigen::Vector3d& p_W, double) const override {
    const double r2 = (p_W.head<2>() - centre).squaredNorm();
    return uniform + Eigen::Vector3d(0, 0, updraft * std::exp(-r2 / (2 * radius * radius)));
  }
};

/// The synthetic utility map of thesis fig. 1.5, in 2D: a sample at (x, y) is worth
/// map(x, y) = 1 / (1 + (|p| / scale)^2) (more toward the origin), discounted by its
/// proximity to the samples other UAVs took before it (or at the same time, lower index),
///   U = 1/(N m) sum_s map(p_s) prod_{q before s, other UAV} (1 - exp(-|p_s - p_q|^2 / (2 rho^2))),
/// so visiting a place the fleet already visited is worth little. In [0, 1].
class CoverageMap : public InformationModel {
 public:
  double scale = 400.0;  // [m]
  double rho = 30.0;     // [m]
  double utility(const SamplePoints& X, int num_uavs) const override {
    const int m = static_cast<int>(X.rows()) / num_uavs;
    double sum = 0.0;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < num_uavs; ++j) {
        const Eigen::Vector2d p = X.row(j * m + i).head<2>().transpose();
        double value = 1.0 / (1.0 + p.squaredNorm() / (scale * scale));
        for (int i2 = 0; i2 <= i; ++i2) {
          for (int j2 = 0; j2 < num_uavs; ++j2) {
            if (i2 == i && j2 >= j) break;
            if (j2 == j) continue;
            const Eigen::Vector2d q = X.row(j2 * m + i2).head<2>().transpose();
            value *= 1.0 - std::exp(-(p - q).squaredNorm() / (2 * rho * rho));
          }
        }
        sum += value;
      }
    }
    return sum / X.rows();
  }
};

}  // namespace skyobs::planner::testing
