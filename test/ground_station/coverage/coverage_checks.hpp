// SPDX-License-Identifier: MIT
// Checks shared by the coverage tests: the properties thesis 3.5.1 asks of a coverage plan.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "skyobs/coverage/coverage_planner.hpp"

namespace skyobs::coverage::testing {

using Polygon = std::vector<Eigen::Vector2d>;

inline bool inside(const Polygon& poly, const Eigen::Vector2d& q) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

inline double distance_to_boundary(const Polygon& poly, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i];
    const Eigen::Vector2d ab = poly[(i + 1) % poly.size()] - a;
    const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - q).norm());
  }
  return best;
}

// Number of legs whose images see q. Images are taken all along a straight leg by the
// nadir camera, its 800 px side across track: their union is the leg's rectangle widened by
// half the footprint length at both ends and half the footprint width on both sides.
inline int legs_seeing(const CoveragePlan& plan, const CoverageConfig& cfg,
                       const Eigen::Vector2d& q) {
  int count = 0;
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    if (plan.segment_leg[i] < 0) continue;
    const DubinsSegment& s = plan.segments[i];
    const Eigen::Vector2d dir(std::cos(s.start.psi), std::sin(s.start.psi));
    const Eigen::Vector2d perp(-dir.y(), dir.x());
    const double along = (q - s.start.p_W).dot(dir);
    const double across = (q - s.start.p_W).dot(perp);
    if (along >= -0.5 * cfg.footprint_length() &&
        along <= s.length + 0.5 * cfg.footprint_length() &&
        std::abs(across) <= 0.5 * cfg.footprint_width() + 1e-9) {
      ++count;
    }
  }
  return count;
}

// The path is continuous in position and heading, never turns tighter than the radius,
// skips legs as the radius needs, and its footprints cover the polygon at the overlap
// (sampled on a grid of `grid` metres).
inline void expect_valid_coverage(const Polygon& poly, const CoverageConfig& cfg,
                                  const CoveragePlan& plan, double grid) {
  const double radius = cfg.turn_radius;
  const double overlap = cfg.overlap;
  ASSERT_FALSE(plan.segments.empty());
  ASSERT_EQ(plan.segments.size(), plan.segment_leg.size());
  // Continuous in position and heading; every arc at least the turn radius.
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const DubinsSegment& s = plan.segments[i];
    EXPECT_GT(s.length, 0.0);
    if (!s.is_straight()) {
      EXPECT_GE(std::abs(s.turn_radius), radius - 1e-9);
    }
    if (i + 1 < plan.segments.size()) {
      const auto end = s.end();
      const DubinsSegment& n = plan.segments[i + 1];
      EXPECT_LT((end.p_W - n.start.p_W).norm(), 1e-5) << "segment " << i;
      EXPECT_LT(std::abs(wrap_angle(end.psi - n.start.psi)), 1e-7) << "segment " << i;
    }
  }

  // Adjacent sweep lines are spaced for the requested lateral overlap.
  EXPECT_NEAR(1.0 - plan.leg_spacing / cfg.footprint_width(), overlap, 1e-12);
  // Legs skipped for the radius: skip * spacing >= 2 R, and (skip - 1) * spacing < 2 R.
  EXPECT_GE(plan.skip * plan.leg_spacing, 2.0 * radius - 1e-9);
  EXPECT_LT((plan.skip - 1) * plan.leg_spacing, 2.0 * radius);
  // Within a cell, consecutive legs are at least 2 R apart except between passes (at most
  // skip - 1 times per cell).
  int close_turns = 0;
  for (std::size_t i = 0; i + 1 < plan.legs.size(); ++i) {
    if (plan.legs[i].cell != plan.legs[i + 1].cell) continue;
    if (std::abs(plan.legs[i].row - plan.legs[i + 1].row) * plan.leg_spacing < 2.0 * radius - 1e-9)
      ++close_turns;
  }
  EXPECT_LE(close_turns, (plan.skip - 1) * plan.num_cells);
  // Every leg of every sweep line is flown once.
  std::set<std::pair<int, int>> flown;
  for (const auto& leg : plan.legs) EXPECT_TRUE(flown.insert({leg.cell, leg.row}).second);

  // The union of footprints covers the area; away from the border every point is seen from
  // at least floor(1 / (1 - overlap)) legs, the multiplicity the overlap asks for.
  const int multiplicity = static_cast<int>(std::floor(1.0 / (1.0 - overlap) + 1e-9));
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& p : poly) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  int samples = 0;
  int interior = 0;
  for (double x = xmin + 0.5; x < xmax; x += grid) {
    for (double y = ymin + 0.5; y < ymax; y += grid) {
      const Eigen::Vector2d q(x, y);
      if (!inside(poly, q)) continue;
      ++samples;
      const int seen = legs_seeing(plan, cfg, q);
      ASSERT_GE(seen, 1) << "point " << q.transpose() << " not imaged";
      if (distance_to_boundary(poly, q) > cfg.footprint_width()) {
        ++interior;
        ASSERT_GE(seen, multiplicity) << "point " << q.transpose();
      }
    }
  }
  EXPECT_GT(samples, 1000);
  EXPECT_GT(interior, 100);
}

}  // namespace skyobs::coverage::testing
