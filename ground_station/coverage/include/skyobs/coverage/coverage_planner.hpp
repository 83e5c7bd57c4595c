// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "skyobs/firmware/dubins.hpp"

namespace skyobs::coverage {

// A coverage plan is a path of the firmware's geometry: the names are re-exported here so
// that planner code and its users read coverage::DubinsPath.
using firmware::DubinsPath;
using firmware::DubinsSegment;
using firmware::path_length;
using firmware::Pose2;
using firmware::shortest_dubins_path;
using firmware::wrap_angle;

/// Parameters of the coverage of thesis 3.5.1: a down-looking camera at constant altitude,
/// its 800 px side across track, and the Dubins turn radius of the UAV.
struct CoverageConfig {
  double altitude = 150.0;                              // [m] above the ground plane, thesis 3.5.1
  double hfov = 61.0 * 3.14159265358979323846 / 180.0;  // [rad] horizontal FOV, thesis 3.5.1
  int width_px = 800;                                   // [px] across track
  int height_px = 600;                                  // [px] along track
  double overlap = 0.6;       // [-] lateral ground overlap of adjacent legs, thesis: 0.3-0.9
  double turn_radius = 40.0;  // [m] minimum turn radius, thesis: 35-50 m
  /// [rad] direction of the legs from +x counter-clockwise; NaN chooses the polygon edge
  /// direction that minimises the width across the legs (fewest legs).
  double sweep_angle = std::numeric_limits<double>::quiet_NaN();

  /// [m] ground width of the image across track: 2 h tan(hfov / 2) (pinhole camera).
  double footprint_width() const;
  /// [m] ground length of the image along track: footprint_width * height_px / width_px.
  double footprint_length() const;
  /// [m] distance between adjacent parallel legs: footprint_width * (1 - overlap).
  double leg_spacing() const;
  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// One observation leg: flown straight from `start` to `end`.
struct CoverageLeg {
  Eigen::Vector2d start;  // [m] [ENU]
  Eigen::Vector2d end;    // [m] [ENU]
  int cell = 0;           // [-] cell of the decomposition the leg belongs to
  int row = 0;            // [-] index of its sweep line (0 = lowest offset across the legs)
};

/// A coverage path: Dubins segments in flight order; observation legs are straight
/// segments, the transitions between them shortest Dubins paths.
struct CoveragePlan {
  std::vector<DubinsSegment> segments;
  std::vector<int> segment_leg;   // per segment: index into legs, or -1 for a transition
  std::vector<CoverageLeg> legs;  // in flight order
  double sweep_angle = 0.0;       // [rad]
  double leg_spacing = 0.0;       // [m]
  int skip = 1;                   // [-] legs are flown `skip` sweep lines apart in a pass
  int num_cells = 0;

  double length() const { return path_length(segments); }
};

/// Dubins boustrophedon coverage of a polygon (thesis 3.5.1, after [Holvoet 2018]).
///
/// The polygon is cut by parallel sweep lines `leg_spacing` apart (overlap ratio of the
/// camera footprint); the lines' intervals inside the polygon are grouped into cells where
/// the topology does not change (a boustrophedon decomposition on the sweep lines). Each
/// leg spans the polygon over the whole footprint band it images, so the legs' footprints
/// cover the polygon. In a cell, when adjacent legs are closer than 2 R (no U-turn fits),
/// legs are skipped: a pass flies every `skip`-th line with skip * spacing >= 2 R, and the
/// skipped lines are flown on the way back (thesis: "the UAV circles back to complete the
/// observation legs that were skipped"). Each leg's direction is the one with the shorter
/// Dubins transition, and cells are visited nearest first. The path starts at the start of
/// the first leg (the transit from take-off is not part of the coverage).
///
/// @param polygon_W  [m] [ENU] vertices of a simple polygon (either orientation), >= 3.
/// @throws std::invalid_argument on a bad config or a degenerate polygon.
CoveragePlan plan_coverage(const std::vector<Eigen::Vector2d>& polygon_W,
                           const CoverageConfig& config);

}  // namespace skyobs::coverage
