// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <vector>

#include "skyobs/slam/map.hpp"
#include "skyobs/slam/vocabulary.hpp"

namespace skyobs::slam {

/// Ranges of the edge-feature histograms (covisibility_graph_t's *_hist_max).
struct EdgeFeatureRanges {
  static constexpr int kBins = 8;  // covisibility_edge_t::NUM_HIST_BINS
  double parallax_max = 0.35;      // [rad] ~20 deg
  double distance_max = 3.0;       // [map units] the initial map's median depth is 1
  double observations_max = 16.0;  // [-]
  double saliency_max = 8.0;       // [-] idf, at most ln(number of training images)

  /// @throws std::invalid_argument naming the field when a value is not positive.
  void validate() const;
};

/// The features X_ij of one covisibility edge from which the error model (thesis 3.3.1,
/// 3.4.1) learns its weight: over the landmarks both keyframes observe, histograms of
/// the parallax angle between the two camera centres, the mean distance to them, the number
/// of observations in other keyframes and the global saliency (idf of the landmark's word).
/// Bins are uniform over [0, max); values at or above max go to the last bin.
struct CovisibilityEdgeFeatures {
  long i = -1;  // keyframe ids, i < j
  long j = -1;
  int weight = 0;  // [-] covisibility weight (shared landmarks)
  std::array<int, EdgeFeatureRanges::kBins> parallax{};
  std::array<int, EdgeFeatureRanges::kBins> distance{};
  std::array<int, EdgeFeatureRanges::kBins> observations{};
  std::array<int, EdgeFeatureRanges::kBins> saliency{};
};

/// The features of every covisibility edge of the map (Map::covisibility_edges order).
/// @throws std::invalid_argument if ranges is invalid.
std::vector<CovisibilityEdgeFeatures> covisibility_edge_features(
    const Map& map, const Vocabulary& vocabulary,
    const EdgeFeatureRanges& ranges = EdgeFeatureRanges{});

}  // namespace skyobs::slam
