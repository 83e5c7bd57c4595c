// SPDX-License-Identifier: MIT
#include "skyobs/firmware/dubins.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using skyobs::math::kPi;
using skyobs::math::kTwoPi;
// [m] a candidate word must land within this distance of the goal (and kHeadingTol in
// heading); it rejects the tangent constructions that do not exist for this geometry.
constexpr double kEndTol = 1e-6;
constexpr double kHeadingTol = 1e-8;

double mod2pi(double a) {
  double r = std::fmod(a, kTwoPi);
  if (r < 0.0) r += kTwoPi;
  // An angle that is 2 pi up to rounding is a full turn that should be no turn at all.
  if (kTwoPi - r < 1e-12) r = 0.0;
  return r;
}

Eigen::Vector2d left_normal(double psi) {
  return {-std::sin(psi), std::cos(psi)};
}

// Centre of the turning circle of signed radius r (r > 0 left) through pose.
Eigen::Vector2d circle_centre(const Pose2& pose, double r) {
  return pose.p_W + r * left_normal(pose.psi);
}

// Heading of the tangent at point p of a circle of centre c, signed radius r:
// p = c - r n(psi)  =>  n(psi) = (c - p) / r.
double tangent_heading(const Eigen::Vector2d& c, const Eigen::Vector2d& p, double r) {
  const Eigen::Vector2d n = (c - p) / r;  // (-sin psi, cos psi)
  return std::atan2(-n.x(), n.y());
}

// Arc length turning from heading a to heading b on a circle of signed radius r.
double arc_length(double a, double b, double r) {
  return std::abs(r) * (r > 0.0 ? mod2pi(b - a) : mod2pi(a - b));
}

struct Word {
  std::array<DubinsSegment, 3> seg;
  double length = std::numeric_limits<double>::infinity();
};

// Fills a word from its three pieces and keeps it when it ends at `to`.
void consider(const Pose2& from, const Pose2& to, const std::array<double, 3>& radii,
              const std::array<double, 3>& lengths, Word& best) {
  Word w;
  Pose2 pose = from;
  double total = 0.0;
  for (int i = 0; i < 3; ++i) {
    w.seg[i].start = pose;
    w.seg[i].turn_radius = radii[i];
    w.seg[i].length = lengths[i];
    pose = w.seg[i].end();
    total += lengths[i];
  }
  if ((pose.p_W - to.p_W).norm() > kEndTol * std::max(1.0, total)) return;
  if (std::abs(wrap_angle(pose.psi - to.psi)) > kHeadingTol * std::max(1.0, total)) return;
  if (total < best.length) {
    w.length = total;
    best = w;
  }
}

}  // namespace

double wrap_angle(double a) {
  double r = std::fmod(a + kPi, kTwoPi);
  if (r <= 0.0) r += kTwoPi;
  return r - kPi;
}

Pose2 DubinsSegment::pose_at(double s) const {
  Pose2 out;
  if (is_straight()) {
    out.psi = start.psi;
    out.p_W = start.p_W + s * Eigen::Vector2d(std::cos(start.psi), std::sin(start.psi));
    return out;
  }
  const Eigen::Vector2d c = circle_centre(start, turn_radius);
  out.psi = start.psi + s / turn_radius;
  out.p_W = c - turn_radius * left_normal(out.psi);
  out.psi = wrap_angle(out.psi);
  return out;
}

double path_length(const std::vector<DubinsSegment>& path) {
  double total = 0.0;
  for (const DubinsSegment& s : path) total += s.length;
  return total;
}

DubinsPath::DubinsPath(std::vector<DubinsSegment> segments) : segments_(std::move(segments)) {
  if (segments_.empty()) throw std::invalid_argument("DubinsPath: the path has no segment");
  double total = 0.0;
  for (const DubinsSegment& seg : segments_) cumulative_.push_back(total += seg.length);
}

std::size_t DubinsPath::index(double s) const {
  const auto it = std::lower_bound(cumulative_.begin(), cumulative_.end(), s);
  return std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_.begin()),
                               segments_.size() - 1);
}

Pose2 DubinsPath::at(double s) const {
  s = std::clamp(s, 0.0, length());
  const std::size_t i = index(s);
  const double start = i == 0 ? 0.0 : cumulative_[i - 1];
  return segments_[i].pose_at(std::clamp(s - start, 0.0, segments_[i].length));
}

double DubinsPath::curvature(double s) const {
  const DubinsSegment& seg = segments_[index(std::clamp(s, 0.0, length()))];
  return seg.is_straight() ? 0.0 : 1.0 / seg.turn_radius;
}

std::vector<DubinsSegment> shortest_dubins_path(const Pose2& from, const Pose2& to, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    std::ostringstream msg;
    msg << "shortest_dubins_path: turn radius " << radius << " m must be finite and > 0";
    throw std::invalid_argument(msg.str());
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double R = radius;
  Word best;
  for (const double r0 : {R, -R}) {
    for (const double r1 : {R, -R}) {
      const Eigen::Vector2d c0 = circle_centre(from, r0);
      const Eigen::Vector2d c1 = circle_centre(to, r1);
      const Eigen::Vector2d d = c1 - c0;
      const double D = d.norm();
      const double theta = std::atan2(d.y(), d.x());
      // C S C: the straight piece is a common tangent of the two circles.
      double h = 0.0;
      double straight = 0.0;
      if (r0 * r1 > 0.0) {  // outer tangent, parallel to the line of centres
        h = D > 0.0 ? theta : from.psi;
        straight = D;
      } else if (D >= 2.0 * R) {  // inner tangent: c1 - c0 = l u(h) -+ 2R n(h)
        straight = std::sqrt(D * D - 4.0 * R * R);
        h = theta + (r0 > 0.0 ? 1.0 : -1.0) * std::atan2(2.0 * R, straight);
      } else {
        h = kInf;
      }
      if (std::isfinite(h)) {
        consider(from, to, {r0, kInf, r1},
                 {arc_length(from.psi, h, r0), straight, arc_length(h, to.psi, r1)}, best);
      }
      // C C C: same-direction circles joined by a third circle of opposite direction tangent
      // to both; its centre is 2R from c0 and from c1.
      if (r0 * r1 > 0.0 && D > 0.0 && D <= 4.0 * R) {
        const double half = 0.5 * D;
        const double off = std::sqrt(std::max(0.0, 4.0 * R * R - half * half));
        const Eigen::Vector2d u = d / D;
        const Eigen::Vector2d perp(-u.y(), u.x());
        for (const double side : {1.0, -1.0}) {
          const Eigen::Vector2d cm = c0 + half * u + side * off * perp;
          const Eigen::Vector2d q0 = 0.5 * (c0 + cm);  // contact points
          const Eigen::Vector2d q1 = 0.5 * (cm + c1);
          const double h0 = tangent_heading(c0, q0, r0);
          const double h1 = tangent_heading(c1, q1, r1);
          consider(
              from, to, {r0, -r0, r1},
              {arc_length(from.psi, h0, r0), arc_length(h0, h1, -r0), arc_length(h1, to.psi, r1)},
              best);
        }
      }
    }
  }
  if (!std::isfinite(best.length)) {
    // Every pair of poses has a Dubins path; reaching here is a bug in the constructions.
    std::ostringstream msg;
    msg << "shortest_dubins_path: no word found from (" << from.p_W.transpose() << ", " << from.psi
        << ") to (" << to.p_W.transpose() << ", " << to.psi << ") with radius " << R;
    throw std::logic_error(msg.str());
  }
  std::vector<DubinsSegment> out;
  for (const DubinsSegment& s : best.seg) {
    if (s.length > 1e-9) out.push_back(s);
  }
  return out;
}

}  // namespace skyobs::firmware
