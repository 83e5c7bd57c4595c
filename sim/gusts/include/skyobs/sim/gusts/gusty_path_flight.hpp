// SPDX-License-Identifier: MIT
#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "skyobs/firmware/dubins.hpp"
#include "skyobs/sim/gusts/von_karman_gusts.hpp"

namespace skyobs::sim::gusts {

/// One sample of the flown trajectory: the camera mount's pose (sim::camera::camera_pose).
struct FlightSample {
  double t = 0.0;                                 // [s] since the start of the path
  double distance = 0.0;                          // [m] arc length reached along the path
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // [m] [ENU]
  double roll = 0.0;   // [rad] FLU, residual of the roll/pitch-stabilised mount
  double pitch = 0.0;  // [rad]
  double yaw = 0.0;    // [rad] from +x counter-clockwise
};

/// The flight of thesis 3.5.1: "following the Dubins trajectory perfectly, but with added
/// noise from perturbations, using the von Karman wind gust model", the camera "stabilized
/// in roll and pitch, barring small perturbations of a few degrees".
///
/// The thesis gives no perturbation model; this one (an engineering choice, kept simple and
/// tested) flies the path at constant airspeed V through the frozen gust field g = (u, v, w):
///   ds/dt = V + u                           (ground speed along the path)
///   dy/dt = v - y / tau,  dz/dt = w - z / tau  (offsets left of and above the path, pulled
///                                               back by the path-following with time tau)
///   beta = atan(v / V), alpha = atan(w / V)   (gust sideslip and angle of attack)
///   yaw = psi_path(s) - beta  (the aircraft crabs into the lateral gust)
///   roll = beta, pitch = -alpha  (what the stabilised mount does not cancel)
/// integrated exactly for the offsets over fixed substeps, so the samples do not depend on
/// how often they are asked for beyond the rate given.
class GustyPathFlight {
 public:
  /// @param altitude      [m] of the path above the ground.
  /// @param airspeed      [m/s] > 0.
  /// @param tracking_time [s] tau, > 0.
  /// @throws std::invalid_argument on a bad value.
  GustyPathFlight(firmware::DubinsPath path, double altitude, double airspeed,
                  const VonKarmanGusts& gusts, double tracking_time = 5.0);

  /// Samples at rate_hz from t = 0 until the end of the path or max_duration.
  /// @throws std::invalid_argument if rate_hz is not positive.
  std::vector<FlightSample> fly(
      double rate_hz, double max_duration = std::numeric_limits<double>::infinity()) const;

 private:
  firmware::DubinsPath path_;
  double altitude_;
  double airspeed_;
  const VonKarmanGusts& gusts_;
  double tau_;
};

}  // namespace skyobs::sim::gusts
