// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

namespace skyobs::firmware {

/// A planar pose: position in the world ENU plane and heading psi from +x (east)
/// counter-clockwise (frame conventions: docs/architecture.md; thesis eq. 1.41).
struct Pose2 {
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  // [m] [ENU]
  double psi = 0.0;                               // [rad]
};

/// One segment of a Dubins path, as dubins_segment_t: a straight line (turn_radius = +inf)
/// or a circular arc of signed radius (> 0 left, counter-clockwise; < 0 right).
struct DubinsSegment {
  Pose2 start;
  double turn_radius = std::numeric_limits<double>::infinity();  // [m] signed
  double length = 0.0;                                           // [m] > 0

  bool is_straight() const { return !std::isfinite(turn_radius); }
  /// The pose after travelling s metres along the segment, 0 <= s <= length.
  ///   straight: p(s) = p0 + s (cos psi0, sin psi0), psi(s) = psi0
  ///   arc:      c = p0 + r n(psi0), n(psi) = (-sin psi, cos psi),
  ///             psi(s) = psi0 + s / r, p(s) = c - r n(psi(s))
  Pose2 pose_at(double s) const;
  Pose2 end() const { return pose_at(length); }
};

/// Wraps an angle to (-pi, pi].
double wrap_angle(double a);

/// The shortest path of bounded curvature from `from` to `to` (Dubins 1957): the best of
/// the six words LSL, RSR, LSR, RSL, LRL, RLR, built geometrically from the tangents of the
/// turning circles and each checked by integrating it to `to`. Zero-length pieces are left
/// out, so the result may have one to three segments (none when from == to).
/// @param radius  [m] minimum turn radius, > 0.
/// @throws std::invalid_argument if radius is not finite and positive.
std::vector<DubinsSegment> shortest_dubins_path(const Pose2& from, const Pose2& to, double radius);

/// Total length of a path [m].
double path_length(const std::vector<DubinsSegment>& path);

/// A path of consecutive segments read by arc length.
class DubinsPath {
 public:
  /// @throws std::invalid_argument if the path is empty.
  explicit DubinsPath(std::vector<DubinsSegment> segments);
  double length() const { return cumulative_.back(); }
  /// The pose at arc length s, clamped to [0, length()].
  Pose2 at(double s) const;
  /// [1/m] signed curvature at arc length s (> 0 turning left, 0 straight).
  double curvature(double s) const;
  const std::vector<DubinsSegment>& segments() const { return segments_; }

 private:
  std::size_t index(double s) const;
  std::vector<DubinsSegment> segments_;
  std::vector<double> cumulative_;  // cumulative_[i]: arc length at the end of segment i
};

}  // namespace skyobs::firmware
