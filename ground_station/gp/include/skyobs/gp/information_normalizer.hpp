// SPDX-License-Identifier: MIT
#pragma once

#include "skyobs/gp/hyperparameters.hpp"
#include "skyobs/gp/se_ard_kernel.hpp"

namespace skyobs::gp {

/// The normalisation of the information utility, thesis 1.2.3 and eq. 1.8:
///
///   U_I(v) = max(0, min(1, (v + v_Tb - 2 v_Tp) / (2 (v_Tb - v_Tp)))),
///
/// so U_I(v_Tb) = 1 and U_I(v_Tp) = 1/2, where v_Tb and v_Tp are the T-optimality values
/// (eq. 1.6) of m samples, one per sample_period, along straight trajectories at airspeed V
/// on an empty model with the current hyperparameters:
/// - best (v_Tb): along the shortest spatial length scale. A fixed-wing aircraft cannot fly
///   vertically: when l_z is the shortest, the trajectory climbs at max_climb_rate with its
///   horizontal speed sqrt(V^2 - V_z^2) along the shorter of l_x, l_y (thesis 1.2.3);
/// - passable (v_Tp): along the longest spatial length scale; when that is l_z, the same
///   climbing trajectory with its horizontal part along the longer of l_x, l_y (the thesis
///   leaves this case open; this is the feasible trajectory nearest to vertical).
/// Samples are taken at (p_k, t_k) = (k dt v, k dt), k = 0..m-1: time runs too.
///
/// When the two anchors coincide (isotropic spatial length scales: every straight line is
/// as good as another), eq. 1.8 divides by zero. Then the passable anchor is a stationary
/// sampler, m samples at one place (the least informative sampling at that rate), so that
/// U_I stays defined; this departs from the thesis only in that degenerate case.
class InformationNormalizer {
 public:
  struct Options {
    double airspeed = 15.0;       ///< [m/s] V, thesis 1.4.1.3
    double sample_period = 1.0;   ///< [s] dt between samples, thesis 1.4.1.3
    int num_samples = 20;         ///< [-] m, samples per trajectory (20 s horizon)
    double max_climb_rate = 0.0;  ///< [m/s] V_z max of the aircraft model, in (0, V); required
  };

  /// @throws std::invalid_argument on bad options or hyperparameters.
  InformationNormalizer(const Hyperparameters& hyperparameters, const Options& options);

  double v_best() const { return v_best_; }          ///< v_Tb
  double v_passable() const { return v_passable_; }  ///< v_Tp
  /// U_I(v), eq. 1.8, in [0, 1].
  double utility(double v_t) const;

  /// [m/s] [ENU] velocity of the best and passable trajectories.
  const Eigen::Vector3d& v_best_W() const { return v_best_W_; }
  const Eigen::Vector3d& v_passable_W() const { return v_passable_W_; }

 private:
  double t_optimality_along(const SeArdKernel& kernel, const Eigen::Vector3d& v_W) const;

  Options options_;
  Eigen::Vector3d v_best_W_;
  Eigen::Vector3d v_passable_W_;
  double v_best_ = 0.0;
  double v_passable_ = 0.0;
};

}  // namespace skyobs::gp
