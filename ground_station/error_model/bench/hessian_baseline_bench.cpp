// SPDX-License-Identifier: MIT
// Prints figures (not a test): time of the Hessian baseline (Ceres covariance of a
// bundle adjustment) on a synthetic boustrophedon scene.
// Usage: hessian_baseline_bench [num_keyframes=300] [num_points=4000]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "skyobs/error_model/hessian_baseline.hpp"

namespace em = skyobs::error_model;

int main(int argc, char** argv) {
  em::SyntheticBundleAdjustmentConfig cfg;
  cfg.num_keyframes = argc > 1 ? std::atoi(argv[1]) : 300;
  cfg.num_points = argc > 2 ? std::atoi(argv[2]) : 4000;
  cfg.keyframes_per_leg = 25;
  const em::BundleAdjustmentDescription ba = em::make_synthetic_bundle_adjustment(cfg, 1);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const em::HessianBaseline baseline = em::compute_hessian_baseline(ba);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Eigen::MatrixXd sigma = baseline.sigma();
  std::printf(
      "%d keyframes, %zu landmarks, %zu observations: Hessian baseline %.2f s (CPU %.2f s), "
      "sigma(0, last) %.3f m\n",
      cfg.num_keyframes, ba.p_M_points.size(), ba.observations.size(), wall, cpu,
      sigma(0, cfg.num_keyframes - 1));
  return 0;
}
