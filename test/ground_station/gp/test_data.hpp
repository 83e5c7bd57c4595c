// SPDX-License-Identifier: MIT
// Seeded training sets shared by the gp tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp::testing {

// Tolerance tiers.
inline constexpr double kExact = 1e-12;   // same arithmetic up to rounding
inline constexpr double kAlgebra = 1e-9;  // equal formulas computed differently
inline constexpr double kNumeric = 1e-5;  // central differences

// n samples at 1 Hz along `legs` straight legs (15 m/s, climbing or sinking), of a smooth
// field plus N(0, noise^2) noise, as a UAV would measure them.
inline void flight_samples(int n, unsigned seed, Inputs* X, Eigen::VectorXd* y, double noise = 0.2,
                           int legs = 3) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  X->resize(n, kInputDim);
  y->resize(n);
  const int per_leg = (n + legs - 1) / legs;
  for (int i = 0; i < n; ++i) {
    const int leg = i / per_leg;
    const int k = i % per_leg;
    const double heading = 0.7 + 2.1 * leg;
    const double t = static_cast<double>(k) + 0.3 * leg;
    const double px = 40.0 * leg + 15.0 * std::cos(heading) * k;
    const double py = -30.0 * leg + 15.0 * std::sin(heading) * k;
    const double pz = 800.0 + 10.0 * leg + (leg % 2 == 0 ? 1.0 : -1.0) * k;
    X->row(i) << px, py, pz, t;
    (*y)[i] = 2.0 * std::exp(-(px * px + py * py) / (2.0 * 80.0 * 80.0)) * std::cos(0.02 * t) +
              0.3 * std::sin(pz / 30.0) + noise * normal(rng);
  }
}

}  // namespace skyobs::gp::testing
