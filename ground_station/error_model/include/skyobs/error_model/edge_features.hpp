// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skyobs::error_model {

/// Pinhole intrinsics of the down-looking camera, in pixels. Camera frame C is the optical
/// one: x right, y down, z along the optical axis.
struct CameraIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  int width = 0;
  int height = 0;
};

/// A landmark seen by both keyframes of an edge.
struct CovisibleLandmark {
  Eigen::Vector3d p_WL = Eigen::Vector3d::Zero();  ///< [m] landmark position (estimate)
  int num_observations = 0;  ///< keyframes observing it, the two of the edge included
  double saliency = 0.0;     ///< inverse document frequency of its visual word, >= 0
};

/// The raw data of one covisibility edge from which its features are computed.
struct EdgeRawData {
  std::vector<CovisibleLandmark> landmarks;
  Eigen::Isometry3d X_WCi = Eigen::Isometry3d::Identity();  ///< pose of keyframe i's camera
  Eigen::Isometry3d X_WCj = Eigen::Isometry3d::Identity();  ///< pose of keyframe j's camera
  CameraIntrinsics intrinsics;
};

/// Per-edge features of thesis 3.4.1. Histograms count the covisible landmarks per bin and
/// are normalised to fractions (they sum to 1, or are all zero without landmarks), so that
/// the count itself is carried by num_covisible only. Bins are half-open [lo, hi); the last
/// one is unbounded above. Fixed bin edges (kept small in number so that f stays small):
///  - parallax, the angle between the rays from the two camera centres to the landmark,
///    degrees: 0, 0.5, 1, 2, 4, 8, 16, inf;
///  - distance, mean of the landmark's distances to the two camera centres, metres:
///    0, 50, 100, 150, 200, 300, 500, inf (the crop mission flies at 150 m);
///  - other observations, keyframes other than i and j observing it: 0, 1, 2, 3, 5, 8, 13,
///    inf;
///  - global saliency (idf): 0, 1, 2, 3, 4, 5, 6, inf.
///
/// Beyond the thesis, for the calibration on held-out areas, two attitude features: the angle
/// of the rotation between the two cameras, and their mean tilt off the nadir. On the crop
/// missions the flights differ most in how much of them is spent turning (a 50 m turn radius
/// at 15 m/s banks the strapdown camera about 25 degrees, and the image turns under it):
/// short legs (the ring's 450 m) turn every half minute, long ones (the hammer's) seldom.
/// Monocular drift grows in the turns, and none of the thesis' landmark features sees them.
struct EdgeFeatures {
  static constexpr int kBins = 7;
  static constexpr std::array<double, kBins> kParallaxEdgesDeg{0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0};
  static constexpr std::array<double, kBins> kDistanceEdges{0.0,   50.0,  100.0, 150.0,
                                                            200.0, 300.0, 500.0};
  static constexpr std::array<double, kBins> kOtherObservationEdges{0.0, 1.0, 2.0, 3.0,
                                                                    5.0, 8.0, 13.0};
  static constexpr std::array<double, kBins> kSaliencyEdges{0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  /// Size of the thesis' part of to_vector(): count, four histograms, overlap.
  static constexpr int kThesisSize = 1 + 4 * kBins + 1;
  /// Size of to_vector(): the thesis' part, then relative rotation and tilt.
  static constexpr int kSize = kThesisSize + 2;
  static constexpr double kAreaScale = 1.0e4;  // [m^2] one hectare, scale of the overlap

  int num_covisible = 0;
  std::array<double, kBins> parallax{};
  std::array<double, kBins> distance{};
  std::array<double, kBins> other_observations{};
  std::array<double, kBins> saliency{};
  double overlap_area = 0.0;           ///< [m^2] ground area seen by both images
  double relative_rotation_deg = 0.0;  ///< [deg] angle of R_CiCj, in [0, 180]
  double tilt_deg = 0.0;  ///< [deg] mean angle of the two optical axes off the downward vertical

  /// X_ij: [log(1 + num_covisible), parallax, distance, other_observations, saliency,
  /// overlap_area / kAreaScale, relative_rotation_deg / 180, tilt_deg / 90]; the log and the
  /// scales keep the inputs of f near unity.
  Eigen::VectorXd to_vector() const;
};

/// Index of the bin [edges[b], edges[b+1]) holding value (last bin unbounded).
/// @throws std::invalid_argument when value is below edges[0] or not finite.
int bin_index(const std::array<double, EdgeFeatures::kBins>& edges, double value);

/// Footprint of a camera on the flat ground z = 0 (W): the image corners' rays intersected
/// with the ground, counter-clockwise seen from above.
/// @throws std::invalid_argument when a corner's ray does not reach the ground (points at
///   or above the horizon, or the camera is at or below the ground).
std::vector<Eigen::Vector2d> ground_footprint(const Eigen::Isometry3d& X_WC,
                                              const CameraIntrinsics& intrinsics);

/// Area of the intersection of two convex polygons (counter-clockwise vertices), m^2.
double convex_intersection_area(const std::vector<Eigen::Vector2d>& a,
                                const std::vector<Eigen::Vector2d>& b);

/// The features of one edge (thesis 3.4.1) from its raw data.
/// @throws std::invalid_argument on bad intrinsics, a landmark with fewer than 2
///   observations, a negative saliency, a landmark at a camera centre, or a footprint that
///   does not reach the ground.
EdgeFeatures compute_edge_features(const EdgeRawData& raw);

}  // namespace skyobs::error_model
