// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::planner {

/// Rows are sample points (x, y, z, t): [m] [ENU] position and [s] time, the layout of the
/// GP inputs (gp::Inputs is the same Eigen type).
using SamplePoints = Eigen::Matrix<double, Eigen::Dynamic, 4>;

/// The predicted wind the planner rolls its trajectories out in (the GP posterior mean in
/// the mission, thesis 1.3.2.1). Implementations must be deterministic and cheap: a plan
/// calls mean_wind N m times per evaluated trajectory set (about 6e4 times).
class WindModel {
 public:
  virtual ~WindModel() = default;
  /// [m/s] [ENU] mean wind at position p_W [m] [ENU] and time t [s].
  virtual Eigen::Vector3d mean_wind(const Eigen::Vector3d& p_W, double t) const = 0;
};

/// The information the fleet's next samples bring (thesis eq. 1.8).
class InformationModel {
 public:
  virtual ~InformationModel() = default;
  /// Called once before a plan with the fleet's start points (one row per UAV) and the
  /// largest distance [m] a UAV can fly over the horizon; lets an implementation focus
  /// on what the plan can reach. Default: nothing.
  virtual void prepare(const SamplePoints& starts, double reach) {
    (void)starts;
    (void)reach;
  }
  /// U_I in [0, 1] of the new samples X_new, taken jointly: `num_uavs` consecutive blocks
  /// of equal size, one per UAV, sampled at the fleet's sampling rate. 1 is as
  /// informative as the best rectilinear trajectory of one UAV on an empty model.
  virtual double utility(const SamplePoints& X_new, int num_uavs) const = 0;
};

}  // namespace skyobs::planner
