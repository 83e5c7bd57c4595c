// SPDX-License-Identifier: MIT
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/firmware/dubins.hpp"
#include "skyobs/firmware/trajectory_executor.hpp"
#include "skyobs/sim/gusts/gusty_path_flight.hpp"
#include "skyobs/sim/gusts/von_karman_gusts.hpp"

namespace skyobs::mission {

using sim::gusts::FlightSample;
using sim::gusts::VonKarmanGusts;

/// The coverage path as the firmware's path-following input: the same segments at a
/// constant altitude [m] (as firmware::to_message writes coverage_plan_t).
std::vector<firmware::PathSegment> to_path_segments(
    const std::vector<firmware::DubinsSegment>& segments, double altitude);

/// Settings of GuidedPathFlight.
struct GuidedFlightConfig {
  /// [s] guidance period: the firmware's actuator command period (0.1 s).
  double control_period = 0.1;
  /// [s] integration substep of the aircraft through the gusts.
  double max_substep = 0.01;
  /// The firmware executor, whose path-following mode flies the path.
  firmware::ExecutorConfig executor;
  /// [m] [ENU] start of the aircraft relative to the path's start (0: on it).
  Eigen::Vector3d initial_offset = Eigen::Vector3d::Zero();
  /// [rad] its heading relative to the path's first heading.
  double initial_heading_offset = 0.0;

  /// @throws std::invalid_argument naming the field on a non-finite or non-positive period,
  /// a substep above the period, or a non-finite offset.
  void validate() const;
};

/// One guidance step of the flight, as the firmware's path follower saw it.
struct TrackingSample {
  double t = 0.0;                                 // [s]
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // [m] [ENU] true position
  int segment = 0;                                // [-] segment tracked
  bool arc = false;                               // that segment is a turn
  double path_distance = 0.0;                     // [m] progress along the path
  double cross_track = 0.0;                       // [m] signed, > 0 left of the segment
  double altitude_error = 0.0;                    // [m] > 0 above the path
  double turn_radius = 0.0;                       // [m] commanded (signed, +inf straight)
  double p_in = 0.0;                              // [W] commanded
};

/// Cross-track and altitude figures of a flight, over its guidance steps.
struct TrackingStats {
  int steps = 0;                 // [-] guidance steps while following the path
  double cross_track_rms = 0.0;  // [m] over all steps
  double straight_max = 0.0;     // [m] max |cross track| on straight segments
  double turn_max = 0.0;         // [m] max |cross track| on arcs
  double altitude_rms = 0.0;     // [m]
  double altitude_max = 0.0;     // [m] max |altitude error|
  int num_segments = 0;          // [-] of the path
  int segments_reached = 0;      // [-] highest segment index tracked + 1
  /// The segment index never went back, and it only ever moved past a segment (more than
  /// one per step) when that segment was shorter than twice a step's flight at V + 10 m/s.
  bool in_order = true;
  bool complete = false;  // the path's end was passed

  /// "cross-track rms 0.41 m, max 1.2 m on straight segments, max 2.9 m in turns;
  /// altitude rms 0.8 m, max 2.6 m; 187/187 segments in order, complete".
  std::string summary() const;
};

/// A flight through the von Karman gusts with the path follower in the loop.
struct GuidedFlight {
  std::vector<FlightSample> samples;  // camera mount poses at the requested rate
  std::vector<TrackingSample> track;  // one per guidance step
  TrackingStats stats;
};

/// Closed-loop flight of a Dubins path through frozen von Karman turbulence: the firmware's
/// TrajectoryExecutor in path-following mode (L1 guidance, firmware/executor) commands the
/// Mako model (firmware/aircraft) every control period from the true state (a perfect
/// navigation estimate); the aircraft flies the command through the gusts.
///
/// The gust g = (u, v, w) met after t seconds is the frozen field at the air-relative
/// distance V t (Taylor's hypothesis, as VonKarmanGusts reads it), its u along the
/// aircraft's heading psi and v to its left, so the wind is g rotated by psi. Over each
/// substep h the model's closed form is taken with the wind at the substep's midpoint
/// (as sim::FlightTruth does), second order in the gusts' variation.
///
/// Camera mount samples (sim::camera::camera_pose): the aircraft's position, yaw = psi (it
/// crabs into the gusts by itself now), and the residual roll/pitch of the stabilised mount
/// as GustyPathFlight's: roll = atan(v / V), pitch = -atan(w / V). `distance` is the path
/// progress as of the last guidance step.
class GuidedPathFlight {
 public:
  /// @param airspeed [m/s] V to hold.
  /// @throws std::invalid_argument if `config` is bad or the executor refuses the path (its
  /// message says why).
  GuidedPathFlight(const firmware::AircraftModel& model, std::vector<firmware::PathSegment> path,
                   double airspeed, const VonKarmanGusts& gusts,
                   const GuidedFlightConfig& config = {});

  /// Flies from t = 0 until the path's end is passed or max_duration [s]; mount samples at
  /// t = k / rate_hz.
  /// @throws std::invalid_argument if rate_hz is not finite and positive.
  GuidedFlight fly(double rate_hz,
                   double max_duration = std::numeric_limits<double>::infinity()) const;

 private:
  firmware::AircraftModel model_;
  std::vector<firmware::PathSegment> path_;
  double airspeed_;
  const VonKarmanGusts& gusts_;
  GuidedFlightConfig config_;
};

}  // namespace skyobs::mission
