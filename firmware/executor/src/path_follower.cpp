// SPDX-License-Identifier: MIT
#include "skyobs/firmware/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using skyobs::math::kPi;
// Relative slack on the aircraft limits, as TrajectoryExecutor's: a planner that clamps with
// the same model is not refused for the last bit of rounding.
constexpr double kLimitSlack = 1e-9;
// [m/s] below this ground speed the course is ill-defined: the heading stands in for it.
constexpr double kMinGroundSpeed = 1.0;
// [-] floor of cos(psi - chi): the crab angle stays far below 84 deg while the airspeed
// exceeds the wind; the floor only keeps R finite and signed in a wind that does not.
constexpr double kMinCrabCosine = 0.1;
// [m/s^2] a lateral acceleration below this is straight flight (R would exceed 2e8 m).
constexpr double kStraightAcceleration = 1e-6;

Eigen::Vector2d direction(double psi) {
  return {std::cos(psi), std::sin(psi)};
}
Eigen::Vector2d left_normal(double psi) {
  return {-std::sin(psi), std::cos(psi)};
}
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d arc_centre(const PathSegment& seg) {
  return seg.p_W.head<2>() + seg.turn_radius * left_normal(seg.psi);
}

// Angle in the direction of travel from the arc's start radius to the radius through p,
// in (-pi, pi].
double travel_angle(const PathSegment& seg, const Eigen::Vector2d& p) {
  const Eigen::Vector2d c = arc_centre(seg);
  const Eigen::Vector2d radial0 = seg.p_W.head<2>() - c;
  const Eigen::Vector2d m = p - c;
  const double ccw = std::atan2(cross(radial0, m), radial0.dot(m));
  return seg.turn_radius > 0.0 ? ccw : -ccw;
}

// Along-track coordinate of p on the segment, unclamped: the projection on the line, or the
// arc length of the angle around the centre, unwrapped to the value nearest `previous`.
double along_track(const PathSegment& seg, const Eigen::Vector2d& p, double previous) {
  if (seg.is_straight()) return (p - seg.p_W.head<2>()).dot(direction(seg.psi));
  const double rho = std::abs(seg.turn_radius);
  if ((p - arc_centre(seg)).norm() < 1e-9 * rho) return previous;  // at the centre: any angle
  const double phi_previous = previous / rho;
  return rho * (phi_previous + wrap_heading(travel_angle(seg, p) - phi_previous));
}

// Signed distance from p to the segment's line or circle, > 0 on its left.
double cross_track(const PathSegment& seg, const Eigen::Vector2d& p) {
  if (seg.is_straight()) return (p - seg.p_W.head<2>()).dot(left_normal(seg.psi));
  const double rho = std::abs(seg.turn_radius);
  // Left of a left turn is inside its circle; left of a right turn is outside.
  return std::copysign(1.0, seg.turn_radius) * (rho - (p - arc_centre(seg)).norm());
}

// The larger root u of |e + u t - p| = L, t a unit vector: the exit of the L circle around
// p along the line through e. Assumes |e - p| < L; returns the tangency point otherwise.
double line_exit(const Eigen::Vector2d& e, const Eigen::Vector2d& t, const Eigen::Vector2d& p,
                 double l) {
  const Eigen::Vector2d d = e - p;
  const double b = d.dot(t);
  return -b + std::sqrt(std::max(0.0, b * b - d.squaredNorm() + l * l));
}

}  // namespace

Eigen::Vector2d PathSegment::point_at(double s) const noexcept {
  if (is_straight()) return p_W.head<2>() + s * direction(psi);
  return arc_centre(*this) - turn_radius * left_normal(psi + s / turn_radius);
}

double PathSegment::heading_at(double s) const noexcept {
  return is_straight() ? wrap_heading(psi) : wrap_heading(psi + s / turn_radius);
}

const char* to_string(PathStatus status) noexcept {
  switch (status) {
    case PathStatus::kAccepted:
      return "accepted";
    case PathStatus::kMalformed:
      return "malformed";
    case PathStatus::kNotFinite:
      return "not finite";
    case PathStatus::kDiscontinuous:
      return "discontinuous";
    case PathStatus::kBreaksLimits:
      return "breaks the aircraft limits";
    case PathStatus::kTooLong:
      return "too long";
    case PathStatus::kStale:
      return "stale";
  }
  return "unknown";
}

void PathFollowerConfig::validate() const {
  auto positive = [](double value, const char* name) {
    if (!std::isfinite(value) || !(value > 0.0)) {
      std::ostringstream os;
      os << "PathFollowerConfig." << name << " = " << value << ": expected finite and > 0";
      throw std::invalid_argument(os.str());
    }
  };
  positive(l1_distance, "l1_distance");
  positive(altitude_time_constant, "altitude_time_constant");
  positive(continuity_tolerance, "continuity_tolerance");
  positive(heading_tolerance, "heading_tolerance");
}

PathFollower::PathFollower(const AircraftModel& model, const PathFollowerConfig& config,
                           int max_segments)
    : model_(model), config_(config), capacity_(max_segments) {
  config_.validate();
  if (max_segments < 1) {
    throw std::invalid_argument("PathFollower: max_segments = " + std::to_string(max_segments) +
                                ": expected >= 1");
  }
  segments_.reserve(static_cast<std::size_t>(max_segments));
  start_distance_.reserve(static_cast<std::size_t>(max_segments));
  airspeed_ = model_.params().cruise_airspeed;
}

PathStatus PathFollower::check(const PathSegment* segments, int n, double v) noexcept {
  char* msg = message_.data();
  const std::size_t size = message_.size();
  if (n < 1 || segments == nullptr) {
    std::snprintf(msg, size, "no segment (%d given)", n);
    return PathStatus::kMalformed;
  }
  if (n > capacity_) {
    std::snprintf(msg, size, "%d segments, more than the capacity %d", n, capacity_);
    return PathStatus::kTooLong;
  }
  if (!std::isfinite(v)) {
    std::snprintf(msg, size, "airspeed %g m/s is not finite", v);
    return PathStatus::kNotFinite;
  }
  for (int i = 0; i < n; ++i) {
    const PathSegment& s = segments[i];
    if (!s.p_W.allFinite() || !std::isfinite(s.psi) || !std::isfinite(s.length) ||
        std::isnan(s.turn_radius)) {
      std::snprintf(msg, size,
                    "segment %d is not finite: start (%g, %g, %g) m, psi %g rad, R %g m, "
                    "length %g m",
                    i, s.p_W.x(), s.p_W.y(), s.p_W.z(), s.psi, s.turn_radius, s.length);
      return PathStatus::kNotFinite;
    }
    if (!(s.length > 0.0) || s.turn_radius == 0.0) {
      std::snprintf(msg, size, "segment %d has length %g m and R %g m: expected > 0 and R != 0", i,
                    s.length, s.turn_radius);
      return PathStatus::kMalformed;
    }
  }
  const AircraftParams& p = model_.params();
  if (v < p.min_airspeed * (1 - kLimitSlack) || v > p.max_airspeed * (1 + kLimitSlack)) {
    std::snprintf(msg, size, "airspeed %g m/s outside [%g, %g] m/s", v, p.min_airspeed,
                  p.max_airspeed);
    return PathStatus::kBreaksLimits;
  }
  const double r_min =
      std::max(model_.min_turn_radius(std::clamp(v, p.min_airspeed, p.max_airspeed)),
               0.5 * config_.l1_distance);
  for (int i = 0; i < n; ++i) {
    const double r = segments[i].turn_radius;
    if (std::abs(r) < r_min * (1 - kLimitSlack)) {
      std::snprintf(msg, size,
                    "segment %d turn radius %g m below %g m (R_min %g m at %g m/s, L1 / 2 = "
                    "%g m)",
                    i, r, r_min, model_.min_turn_radius(v), v, 0.5 * config_.l1_distance);
      return PathStatus::kBreaksLimits;
    }
  }
  for (int i = 1; i < n; ++i) {
    const PathSegment& a = segments[i - 1];
    const PathSegment& b = segments[i];
    const double gap = (a.point_at(a.length) - b.p_W.head<2>()).norm();
    const double turn = std::abs(wrap_heading(a.heading_at(a.length) - b.psi));
    if (gap > config_.continuity_tolerance || turn > config_.heading_tolerance) {
      std::snprintf(msg, size,
                    "segment %d starts %g m and %g rad from the end of segment %d (tolerance "
                    "%g m, %g rad)",
                    i, gap, turn, i - 1, config_.continuity_tolerance, config_.heading_tolerance);
      return PathStatus::kDiscontinuous;
    }
  }
  return PathStatus::kAccepted;
}

PathStatus PathFollower::set_path(const PathSegment* segments, int num_segments,
                                  double airspeed) noexcept {
  const PathStatus status = check(segments, num_segments, airspeed);
  if (status != PathStatus::kAccepted) return status;
  segments_.clear();
  start_distance_.clear();
  double distance = 0.0;
  for (int i = 0; i < num_segments; ++i) {  // within the reserved capacity: no allocation
    segments_.push_back(segments[i]);
    start_distance_.push_back(distance);
    distance += segments[i].length;
  }
  length_ = distance;
  airspeed_ = airspeed;
  message_[0] = '\0';
  restart();
  return PathStatus::kAccepted;
}

void PathFollower::restart() noexcept {
  index_ = 0;
  local_ = 0.0;
  complete_ = false;
  last_ = PathGuidance{};
}

bool PathFollower::find_exit(const PathSegment& seg, const Eigen::Vector2d& p, double s_from,
                             Eigen::Vector2d* exit) const noexcept {
  const double l1 = config_.l1_distance;
  const Eigen::Vector2d from = seg.point_at(s_from);
  if ((from - p).norm() >= l1) {  // only after a gap within the continuity tolerance
    *exit = from;
    return true;
  }
  double s_exit = 0.0;
  if (seg.is_straight()) {
    s_exit = line_exit(seg.p_W.head<2>(), direction(seg.psi), p, l1);
  } else {
    // |c + rho u(phi) - p|^2 = rho^2 + |m|^2 - 2 rho |m| cos(phi - theta_m), m = p - c and
    // theta_m the travel angle of m: inside the L1 circle where cos(phi - theta_m) > k.
    const double rho = std::abs(seg.turn_radius);
    const double m = (p - arc_centre(seg)).norm();
    if (m < 1e-9 * rho) return false;  // at the centre: the whole circle is within L1
    const double k = (rho * rho + m * m - l1 * l1) / (2.0 * rho * m);
    if (k <= -1.0) return false;  // the whole circle is within L1
    const double alpha = std::acos(std::min(k, 1.0));
    const double phi_from = s_from / rho;
    const double delta = wrap_heading(phi_from - travel_angle(seg, p));  // |delta| < alpha
    s_exit = rho * (phi_from + std::max(0.0, alpha - delta));
  }
  if (s_exit > seg.length) return false;
  *exit = seg.point_at(std::max(s_exit, s_from));
  return true;
}

PathSegment PathFollower::extension() const noexcept {
  const PathSegment& last = segments_.back();
  PathSegment ext;
  const Eigen::Vector2d end = last.point_at(last.length);
  ext.p_W = Eigen::Vector3d(end.x(), end.y(), last.p_W.z());
  ext.psi = last.heading_at(last.length);
  ext.turn_radius = kStraight;
  ext.length = std::numeric_limits<double>::infinity();
  return ext;
}

Eigen::Vector2d PathFollower::reference_point(const Eigen::Vector2d& p) const noexcept {
  const PathSegment ext = extension();
  // Past the end the path goes on along its last tangent.
  const PathSegment& current = complete_ ? ext : segments_[static_cast<std::size_t>(index_)];
  const double s_local = complete_ ? along_track(ext, p, 0.0) : local_;
  const double s0 = std::clamp(s_local, 0.0, current.length);
  const Eigen::Vector2d closest = current.point_at(s0);
  if ((closest - p).norm() >= config_.l1_distance) return closest;
  Eigen::Vector2d exit;
  if (find_exit(current, p, s0, &exit)) return exit;
  for (int j = index_ + 1; j < num_segments(); ++j) {
    if (find_exit(segments_[static_cast<std::size_t>(j)], p, 0.0, &exit)) return exit;
  }
  find_exit(ext, p, 0.0, &exit);  // an endless line always leaves the L1 circle
  return exit;
}

PathGuidance PathFollower::update(const NavigationState& nav) noexcept {
  PathGuidance g;
  const double v_air = airspeed_;
  if (segments_.empty()) {
    g.command.airspeed = v_air;
    g.command.turn_radius = kStraight;
    g.command.p_in = model_.level_flight_power(v_air, kStraight);
    g.command = model_.clamp(g.command);
    g.complete = true;
    last_ = g;
    return g;
  }
  if (!nav.p_WB.allFinite() || !nav.v_WB_W.allFinite() || !std::isfinite(nav.psi)) {
    // A broken estimate must not corrupt the progress (an arc's unwrapped angle would stay
    // NaN): hold the last command.
    if (last_.segment_index < 0) {  // none yet: straight and level
      last_.command.airspeed = v_air;
      last_.command.turn_radius = kStraight;
      last_.command.p_in = model_.level_flight_power(v_air, kStraight);
      last_.command = model_.clamp(last_.command);
      last_.segment_index = index_;
    }
    return last_;
  }
  const Eigen::Vector2d p = nav.p_WB.head<2>();

  // 1. Progress: only the current segment, then the next once its end is passed.
  local_ = along_track(segments_[static_cast<std::size_t>(index_)], p, local_);
  while (local_ >= segments_[static_cast<std::size_t>(index_)].length &&
         index_ + 1 < num_segments()) {
    ++index_;
    local_ = along_track(segments_[static_cast<std::size_t>(index_)], p, 0.0);
  }
  const PathSegment& seg = segments_[static_cast<std::size_t>(index_)];
  if (index_ + 1 == num_segments() && local_ >= seg.length) complete_ = true;
  g.segment_index = index_;
  g.path_distance =
      start_distance_[static_cast<std::size_t>(index_)] + std::clamp(local_, 0.0, seg.length);
  if (complete_) {  // measured on the last tangent, which the follower now tracks
    const PathSegment ext = extension();
    g.along_track = seg.length + along_track(ext, p, 0.0);
    g.cross_track = cross_track(ext, p);
  } else {
    g.along_track = local_;
    g.cross_track = cross_track(seg, p);
  }
  g.altitude_error = nav.p_WB.z() - seg.p_W.z();
  g.complete = complete_;

  // 2-3. Reference point and the L1 lateral acceleration (Park, Deyst & How 2004, eq. 1).
  const Eigen::Vector2d ref = reference_point(p);
  Eigen::Vector2d v_ground = nav.v_WB_W.head<2>();
  double speed = v_ground.norm();
  if (speed < kMinGroundSpeed) {
    v_ground = v_air * direction(nav.psi);
    speed = v_air;
  }
  const Eigen::Vector2d u = v_ground / speed;
  const Eigen::Vector2d los = ref - p;
  const double eta = los.norm() > 0.0 ? std::atan2(cross(u, los), u.dot(los)) : 0.0;
  const double sin_eta = std::abs(eta) > 0.5 * kPi ? std::copysign(1.0, eta) : std::sin(eta);
  const double a = 2.0 * speed * speed * sin_eta / config_.l1_distance;
  g.lateral_acceleration = a;

  // 4. The air-relative turn radius that gives the course rate a / V_g.
  const double chi = std::atan2(u.y(), u.x());
  const double cos_crab = std::max(kMinCrabCosine, std::cos(wrap_heading(nav.psi - chi)));
  AircraftCommand c;
  c.airspeed = v_air;
  c.turn_radius = std::abs(a) < kStraightAcceleration ? kStraight : v_air * v_air * cos_crab / a;
  c = model_.clamp(c);  // |R| >= R_min(V)

  // 5. Altitude hold through the power balance, eq. 1.23: V_climb = (eta_p P_in - P_aero) / W.
  const double climb = -g.altitude_error / config_.altitude_time_constant;
  c.p_in = model_.level_flight_power(c.airspeed, c.turn_radius) +
           model_.weight() * climb / model_.params().propulsion_efficiency;
  g.command = model_.clamp(c);
  last_ = g;
  return g;
}

}  // namespace skyobs::firmware
