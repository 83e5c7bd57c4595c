// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_planner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include "skyobs/math/constants.hpp"

namespace skyobs::coverage {
namespace {

using skyobs::math::kPi;
// [m] interval ends closer than this are the same point (rounding of the intersections).
constexpr double kGeomEps = 1e-9;
// [-] sample lines across a leg's footprint band, besides the polygon vertices in it.
constexpr int kBandSamples = 16;

void throw_if(bool bad, const std::string& what) {
  if (bad) throw std::invalid_argument("CoverageConfig: " + what);
}

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

// Intervals of the line y = c inside the polygon given in sweep coordinates (x along the
// legs, y across), sorted. The half-open rule (y_i <= c) != (y_j <= c) counts a vertex
// on the line once.
std::vector<Interval> line_intervals(const std::vector<Eigen::Vector2d>& poly, double c) {
  std::vector<double> xs;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % n];
    if ((a.y() <= c) != (b.y() <= c)) {
      xs.push_back(a.x() + (c - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
    }
  }
  std::sort(xs.begin(), xs.end());
  std::vector<Interval> out;
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) out.push_back({xs[i], xs[i + 1]});
  return out;
}

bool overlaps(const Interval& a, const Interval& b) {
  return a.lo <= b.hi + kGeomEps && b.lo <= a.hi + kGeomEps;
}

// The legs of one sweep line: its intervals, each widened to the polygon's extent along the
// legs over the footprint band [c - w/2, c + w/2], so that the images of the leg cover the
// polygon inside the band. Extents are found from the intervals of sample lines across the
// band and of the lines through the vertices in it (the extent of a polygon piece over a
// band is reached at a vertex or on a band edge); intervals whose extents meet are merged.
std::vector<Interval> band_legs(const std::vector<Eigen::Vector2d>& poly, double c, double w,
                                double ymin, double ymax) {
  const double lo = std::max(ymin, c - 0.5 * w);
  const double hi = std::min(ymax, c + 0.5 * w);
  std::vector<double> lines;
  for (int i = 0; i <= kBandSamples; ++i) lines.push_back(lo + (hi - lo) * i / kBandSamples);
  for (const Eigen::Vector2d& v : poly) {
    if (v.y() >= lo && v.y() <= hi) {
      lines.push_back(v.y() - 1e-7);  // both sides of the vertex: the rule above drops one
      lines.push_back(v.y() + 1e-7);
    }
  }
  std::vector<Interval> pieces;
  for (const double y : lines) {
    for (const Interval& iv : line_intervals(poly, std::clamp(y, ymin + 1e-9, ymax - 1e-9)))
      pieces.push_back(iv);
  }
  std::vector<Interval> legs = line_intervals(poly, c);
  // Grow each leg by the pieces it meets until nothing changes, then merge touching legs.
  bool changed = true;
  while (changed) {
    changed = false;
    for (Interval& leg : legs) {
      for (const Interval& p : pieces) {
        if (overlaps(leg, p) && (p.lo < leg.lo - kGeomEps || p.hi > leg.hi + kGeomEps)) {
          leg.lo = std::min(leg.lo, p.lo);
          leg.hi = std::max(leg.hi, p.hi);
          changed = true;
        }
      }
    }
    std::sort(legs.begin(), legs.end(),
              [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
    std::vector<Interval> merged;
    for (const Interval& leg : legs) {
      if (!merged.empty() && overlaps(merged.back(), leg)) {
        merged.back().hi = std::max(merged.back().hi, leg.hi);
        changed = true;
      } else {
        merged.push_back(leg);
      }
    }
    legs = merged;
  }
  return legs;
}

double signed_area(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// Width of the polygon across the direction theta.
double width_across(const std::vector<Eigen::Vector2d>& poly, double theta) {
  const Eigen::Vector2d n(-std::sin(theta), std::cos(theta));
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Eigen::Vector2d& p : poly) {
    lo = std::min(lo, n.dot(p));
    hi = std::max(hi, n.dot(p));
  }
  return hi - lo;
}

struct Cell {
  std::vector<std::pair<int, Interval>> rows;  // (sweep line, leg interval), ascending lines
};

}  // namespace

double CoverageConfig::footprint_width() const {
  return 2.0 * altitude * std::tan(0.5 * hfov);
}
double CoverageConfig::footprint_length() const {
  return footprint_width() * height_px / width_px;
}
double CoverageConfig::leg_spacing() const {
  return footprint_width() * (1.0 - overlap);
}

void CoverageConfig::validate() const {
  std::ostringstream v;
  v << "altitude " << altitude << " m, hfov " << hfov << " rad, image " << width_px << "x"
    << height_px << " px, overlap " << overlap << ", turn_radius " << turn_radius << " m";
  throw_if(!(altitude > 0.0) || !std::isfinite(altitude),
           "altitude must be finite and > 0 (" + v.str() + ")");
  throw_if(!(hfov > 0.0 && hfov < kPi), "hfov must be in (0, pi) rad (" + v.str() + ")");
  throw_if(width_px <= 0 || height_px <= 0, "image size must be positive (" + v.str() + ")");
  // Overlap 0.95 still gives a spacing of 9 m at 150 m; beyond, the leg count explodes.
  throw_if(!(overlap >= 0.0 && overlap <= 0.95), "overlap must be in [0, 0.95] (" + v.str() + ")");
  throw_if(!(turn_radius > 0.0) || !std::isfinite(turn_radius),
           "turn_radius must be finite and > 0 (" + v.str() + ")");
}

CoveragePlan plan_coverage(const std::vector<Eigen::Vector2d>& polygon_W,
                           const CoverageConfig& config) {
  config.validate();
  if (polygon_W.size() < 3) {
    throw std::invalid_argument("plan_coverage: polygon has " + std::to_string(polygon_W.size()) +
                                " vertices, expected >= 3");
  }
  for (const Eigen::Vector2d& p : polygon_W) {
    if (!p.allFinite())
      throw std::invalid_argument("plan_coverage: polygon has a non-finite vertex");
  }
  if (std::abs(signed_area(polygon_W)) < 1.0) {
    throw std::invalid_argument("plan_coverage: polygon area " +
                                std::to_string(signed_area(polygon_W)) +
                                " m^2 is degenerate, expected >= 1 m^2");
  }

  CoveragePlan plan;
  double theta = config.sweep_angle;
  if (std::isnan(theta)) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < polygon_W.size(); ++i) {
      const Eigen::Vector2d e = polygon_W[(i + 1) % polygon_W.size()] - polygon_W[i];
      if (e.norm() < kGeomEps) continue;
      const double t = std::atan2(e.y(), e.x());
      const double w = width_across(polygon_W, t);
      if (w < best - 1e-6) {
        best = w;
        theta = t;
      }
    }
    // Legs along +x' or -x' are the same lines; keep the angle in (-pi/2, pi/2].
    if (theta > 0.5 * kPi) theta -= kPi;
    if (theta <= -0.5 * kPi) theta += kPi;
  }
  plan.sweep_angle = theta;
  const Eigen::Vector2d u(std::cos(theta), std::sin(theta));   // along the legs
  const Eigen::Vector2d n(-std::sin(theta), std::cos(theta));  // across
  std::vector<Eigen::Vector2d> poly;
  for (const Eigen::Vector2d& p : polygon_W) poly.emplace_back(u.dot(p), n.dot(p));
  double ymin = std::numeric_limits<double>::infinity();
  double ymax = -ymin;
  for (const Eigen::Vector2d& p : poly) {
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }

  // Sweep lines: the fewest at spacing d whose bands of width w cover [ymin, ymax], centred.
  const double w = config.footprint_width();
  const double d = config.leg_spacing();
  const double height = ymax - ymin;
  const int num_lines = height <= w ? 1 : static_cast<int>(std::ceil((height - w) / d - 1e-9)) + 1;
  const double first = ymin + 0.5 * (height - (num_lines - 1) * d);
  plan.leg_spacing = d;
  plan.skip = std::max(1, static_cast<int>(std::ceil(2.0 * config.turn_radius / d - 1e-9)));

  // Boustrophedon decomposition on the sweep lines: an interval continues the cell of the
  // interval on the previous line when they overlap one-to-one; any split or merge of the
  // polygon's pieces starts new cells.
  std::vector<Cell> cells;
  std::vector<std::pair<Interval, int>> open;  // previous line: (center interval, cell)
  for (int k = 0; k < num_lines; ++k) {
    const double c = std::clamp(first + k * d, ymin + 1e-9, ymax - 1e-9);
    const std::vector<Interval> legs = band_legs(poly, c, w, ymin, ymax);
    std::vector<std::pair<Interval, int>> next;
    for (const Interval& leg : legs) {
      int match = -1;
      int count = 0;
      for (const auto& [prev, cell] : open) {
        if (overlaps(prev, leg)) {
          match = cell;
          ++count;
        }
      }
      if (count == 1) {
        int back = 0;  // how many of this line's legs meet that previous interval
        for (const auto& [prev, cell] : open) {
          if (cell != match) continue;
          for (const Interval& other : legs) back += overlaps(prev, other) ? 1 : 0;
        }
        if (back != 1) match = -1;
      } else {
        match = -1;
      }
      if (match < 0) {
        match = static_cast<int>(cells.size());
        cells.emplace_back();
      }
      cells[match].rows.emplace_back(k, leg);
      next.emplace_back(leg, match);
    }
    open = next;
  }
  plan.num_cells = static_cast<int>(cells.size());

  // Flight order. Legs are poses in the world; a transition is a shortest Dubins path.
  const auto to_world = [&](double x, int row) -> Eigen::Vector2d {
    const double y = first + row * d;
    return x * u + y * n;
  };
  std::vector<bool> visited(cells.size(), false);
  bool started = false;
  Pose2 pose;
  for (std::size_t done = 0; done < cells.size(); ++done) {
    // Nearest unvisited cell, entered from its lowest or its highest line.
    int best_cell = -1;
    bool best_up = true;
    double best_dist = std::numeric_limits<double>::infinity();
    for (std::size_t ci = 0; ci < cells.size(); ++ci) {
      if (visited[ci]) continue;
      if (!started) {
        best_cell = static_cast<int>(ci);
        break;
      }
      for (const bool up : {true, false}) {
        const auto& [row, iv] = up ? cells[ci].rows.front() : cells[ci].rows.back();
        for (const double x : {iv.lo, iv.hi}) {
          const double dist = (to_world(x, row) - pose.p_W).norm();
          if (dist < best_dist) {
            best_dist = dist;
            best_cell = static_cast<int>(ci);
            best_up = up;
          }
        }
      }
    }
    visited[best_cell] = true;
    const Cell& cell = cells[best_cell];
    const int m = static_cast<int>(cell.rows.size());
    // Passes over the cell: pass p flies the rows i = p (mod skip), forwards when p is even,
    // backwards (on the way back) when p is odd.
    std::vector<int> order;
    for (int p = 0; p < plan.skip && p < m; ++p) {
      std::vector<int> pass;
      for (int i = p; i < m; i += plan.skip) pass.push_back(i);
      if (p % 2 == 1) std::reverse(pass.begin(), pass.end());
      order.insert(order.end(), pass.begin(), pass.end());
    }
    if (!best_up) {
      for (int& i : order) i = m - 1 - i;
    }
    for (const int i : order) {
      const auto& [row, iv] = cell.rows[i];
      const Eigen::Vector2d a = to_world(iv.lo, row);
      const Eigen::Vector2d b = to_world(iv.hi, row);
      CoverageLeg leg;
      leg.cell = best_cell;
      leg.row = row;
      leg.start = a;
      leg.end = b;
      std::vector<DubinsSegment> transition;
      if (started) {
        // The direction of the leg with the shorter transition from the current pose.
        const Pose2 fwd{a, theta};
        const Pose2 bwd{b, wrap_angle(theta + kPi)};
        std::vector<DubinsSegment> tf = shortest_dubins_path(pose, fwd, config.turn_radius);
        std::vector<DubinsSegment> tb = shortest_dubins_path(pose, bwd, config.turn_radius);
        if (path_length(tb) < path_length(tf)) {
          std::swap(leg.start, leg.end);
          transition = std::move(tb);
        } else {
          transition = std::move(tf);
        }
      }
      for (const DubinsSegment& s : transition) {
        plan.segments.push_back(s);
        plan.segment_leg.push_back(-1);
      }
      DubinsSegment straight;
      const Eigen::Vector2d dir = leg.end - leg.start;
      straight.start.p_W = leg.start;
      straight.start.psi = (dir.dot(u) >= 0.0) ? theta : wrap_angle(theta + kPi);
      straight.length = dir.norm();
      plan.legs.push_back(leg);
      if (straight.length > 1e-9) {
        plan.segments.push_back(straight);
        plan.segment_leg.push_back(static_cast<int>(plan.legs.size()) - 1);
      }
      pose = {leg.end, straight.start.psi};
      started = true;
    }
  }
  return plan;
}

}  // namespace skyobs::coverage
