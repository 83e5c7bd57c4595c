// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::firmware {

/// [segments] default capacity of a PathFollower: a 4 km ring of the crop mission has a few
/// hundred segments (legs and their Dubins transitions).
inline constexpr int kDefaultMaxPathSegments = 2048;

/// One segment of a Dubins path (msgs/dubins_segment_t.lcm): a straight line
/// (turn_radius = +-inf) or a circular arc of signed radius, flown at the altitude of its
/// start. With n(psi) = (-sin psi, cos psi) the left normal:
///   straight: p(s) = p0 + s (cos psi0, sin psi0),             psi(s) = psi0
///   arc:      p(s) = c - r n(psi0 + s / r),  c = p0 + r n(psi0), psi(s) = psi0 + s / r
/// Both formulas hold for any s: outside [0, length] they continue the line or the circle.
struct PathSegment {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< [m] [ENU] start; z is the altitude to hold
  double psi = 0.0;                ///< [rad] heading at the start, from +x counter-clockwise
  double turn_radius = kStraight;  ///< [m] signed: > 0 left, < 0 right, +-inf straight
  double length = 0.0;             ///< [m] path length, > 0

  bool is_straight() const { return !std::isfinite(turn_radius); }
  /// [m] [ENU] horizontal point after s metres along the segment (or its continuation).
  Eigen::Vector2d point_at(double s) const noexcept;
  /// [rad] heading after s metres, wrapped to (-pi, pi].
  double heading_at(double s) const noexcept;
};

/// Configuration of PathFollower.
struct PathFollowerConfig {
  /// [m] L1, the distance from the aircraft to its reference point on the path (Park, Deyst
  /// & How 2004). About a straight path the law linearises to
  ///   e'' + 2 zeta omega e' + omega^2 e = 0,  omega = sqrt(2) V / L1,  zeta = 1 / sqrt(2),
  /// so 25 m at 15 m/s gives omega = 0.85 rad/s (a 7.4 s period): much faster than the
  /// von Karman gusts at 150 m (L_v / V = 19 s), slow against the 0.1 s command period and
  /// below the ~2 rad/s of a small aircraft's roll response (which the model leaves out).
  /// The price of its lookahead: it enters a turn of radius R early and cuts it by about
  /// L1^2 / (8 R), 2 m on the crop mission's 40 m turns. Must be below twice every turn
  /// radius of a path (else the L1 circle holds the whole turn).
  double l1_distance = 25.0;
  /// [s] altitude hold: the commanded climb rate is (h_ref - h) / tau, bounded by the power
  /// range of the aircraft (about -1.7 to +3.4 m/s for the Mako at cruise). 2 s is eight
  /// times the lag of the model's pull (0.15 s for 1 m/s of climb) plus the command period.
  double altitude_time_constant = 2.0;
  /// [m] largest gap allowed between a segment's end and the next segment's start.
  double continuity_tolerance = 0.5;
  /// [rad] largest heading jump allowed there.
  double heading_tolerance = 0.01;

  /// @throws std::invalid_argument naming the field if a value is not finite and positive.
  void validate() const;
};

/// What the path follower knows of the aircraft: the navigation estimate (GPS position and
/// ground velocity, heading from the attitude), or the simulator's truth.
struct NavigationState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    ///< [m] [ENU] position
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();  ///< [m/s] [ENU] ground velocity
  double psi = 0.0;  ///< [rad] heading of the air-relative velocity (yaw), from +x CCW
};

/// Why a path was refused (or kAccepted).
enum class PathStatus {
  kAccepted,
  kMalformed,      ///< no segment, a non-positive length, R = 0, or a negative path id
  kNotFinite,      ///< a NaN or infinite coordinate, heading, length or airspeed; a NaN radius
  kDiscontinuous,  ///< a segment does not start where the previous one ends
  kBreaksLimits,   ///< airspeed outside the limits, or |R| below R_min(V) or L1 / 2
  kTooLong,        ///< more segments than the follower's capacity
  kStale,          ///< (TrajectoryExecutor) path id not newer, or published too long ago
};

/// "accepted", "malformed", ...
const char* to_string(PathStatus status) noexcept;

/// Output of one guidance step.
struct PathGuidance {
  AircraftCommand command;      ///< turn radius, power and airspeed to fly (within the limits)
  int segment_index = -1;       ///< [-] segment tracked
  double along_track = 0.0;     ///< [m] progress on that segment, from its start
  double path_distance = 0.0;   ///< [m] progress from the start of the path
  double cross_track = 0.0;     ///< [m] signed distance to the segment, > 0 left of it
  double altitude_error = 0.0;  ///< [m] h - h_ref, > 0 above the path
  double lateral_acceleration = 0.0;  ///< [m/s^2] a of the L1 law, > 0 to the left, unclamped
  bool complete = false;              ///< the path's end was passed
};

/// L1 nonlinear path-following guidance (S. Park, J. Deyst and J. P. How, "A new nonlinear
/// guidance logic for trajectory tracking", AIAA GNC 2004) on a Dubins path, with altitude
/// hold, commanding the Mako model (turn radius, power, airspeed; thesis appendix 1.B).
///
/// Each update():
///  1. Progress. The aircraft's along-track coordinate on the current segment (its
///     projection on the line, or its angle around the arc's centre, unwrapped from the
///     previous step so an arc may turn more than pi) moves the follower to the next segment
///     once it passes the current segment's end. Only the current segment and, once that
///     end is passed, the next one are ever considered: a boustrophedon's legs are parallel
///     and closer than the aircraft may stray, and a nearest-point search over the whole
///     path would jump between them.
///  2. Reference point: the first point ahead of the aircraft's projection, along the
///     current and following segments (and past the path's end, along its last tangent), at
///     distance L1 from the aircraft; the projection itself when the aircraft is L1 or more
///     away from the path.
///  3. Lateral acceleration (Park et al. eq. 1): a = 2 V_g^2 sin(eta) / L1, eta the angle
///     from the ground velocity to the line of sight to the reference point, |eta| capped
///     at pi / 2 (a full turn towards the path when flying away from it). On a circle of
///     radius R flown exactly, sin(eta) = L1 / (2 R) and a = V_g^2 / R: the law holds an
///     arc with no steady error and, using the ground velocity, in a steady wind too.
///  4. Turn radius. The model turns the air velocity, psi_dot = V_a / R, so the course chi
///     of the ground velocity turns at chi_dot = V_a psi_dot cos(psi - chi) / V_g; the
///     course rate a / V_g asks for R = V_a^2 cos(psi - chi) / a (the crab angle psi - chi
///     is a few degrees in gusts; the flight-path angle, below 0.25 rad, is neglected).
///     R is then held to |R| >= R_min(V_a) by AircraftModel::clamp.
///  5. Altitude hold: V_climb = (h_ref - h) / tau, P_in = P_level(V_a, R) + W V_climb / eta_p
///     (eq. 1.23 solved for P_in), clamped to [P_min, P_max].
///
/// Every method but the constructor is noexcept and allocation-free: the path is copied
/// into storage reserved at construction.
class PathFollower {
 public:
  /// Reserves room for `max_segments` segments (the only allocation).
  /// @throws std::invalid_argument if `config` fails validate() or max_segments < 1.
  PathFollower(const AircraftModel& model, const PathFollowerConfig& config,
               int max_segments = kDefaultMaxPathSegments);

  /// Checks the path, then copies it and restarts at its first segment. A refused path
  /// changes nothing; last_message() says why, e.g. "segment 4 starts 3.2 m from the end of
  /// segment 3 (tolerance 0.5 m)". Checks, in order: count in [1, capacity], finite values,
  /// length > 0 and R != 0, airspeed within the limits, |R| >= max(R_min(V), L1 / 2),
  /// continuity.
  PathStatus set_path(const PathSegment* segments, int num_segments, double airspeed) noexcept;

  /// One guidance step from the navigation state (see the class comment). A non-finite
  /// estimate changes nothing and returns the last step's output again (straight and level
  /// before the first).
  /// @pre a path was set (otherwise: a straight level command at cruise, complete = true).
  PathGuidance update(const NavigationState& nav) noexcept;

  /// Restarts the current path at its first segment.
  void restart() noexcept;

  bool has_path() const { return !segments_.empty(); }
  int num_segments() const { return static_cast<int>(segments_.size()); }
  int capacity() const { return capacity_; }
  /// @pre 0 <= i < num_segments()
  const PathSegment& segment(int i) const { return segments_[static_cast<std::size_t>(i)]; }
  /// [m] total length of the path.
  double length() const { return length_; }
  double airspeed() const { return airspeed_; }
  /// The last update()'s output.
  const PathGuidance& last_guidance() const { return last_; }
  /// Why the last set_path() refused a path, or "" after an accepted one.
  const char* last_message() const { return message_.data(); }
  const PathFollowerConfig& config() const { return config_; }

 private:
  PathStatus check(const PathSegment* segments, int num_segments, double airspeed) noexcept;
  // The first point of `seg` at or after s_from at distance L1 from p, if any.
  bool find_exit(const PathSegment& seg, const Eigen::Vector2d& p, double s_from,
                 Eigen::Vector2d* exit) const noexcept;
  // The endless line along the path's last tangent, from its end.
  PathSegment extension() const noexcept;
  Eigen::Vector2d reference_point(const Eigen::Vector2d& p) const noexcept;

  AircraftModel model_;
  PathFollowerConfig config_;
  int capacity_;
  std::vector<PathSegment> segments_;   // capacity_ reserved: never reallocates
  std::vector<double> start_distance_;  // [m] arc length at the start of each segment
  double length_ = 0.0;
  double airspeed_ = 15.0;
  int index_ = 0;       // current segment
  double local_ = 0.0;  // [m] along-track coordinate on it, unclamped
  bool complete_ = false;
  PathGuidance last_;
  std::array<char, 160> message_{};
};

}  // namespace skyobs::firmware
