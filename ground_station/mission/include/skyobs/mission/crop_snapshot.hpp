// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <Eigen/Geometry>

#include "skyobs/error_model/graph_sample.hpp"
#include "skyobs/slam/monocular_slam.hpp"

namespace skyobs::mission {

/// An error-model sample of the SLAM map (thesis 3.5.1: "every hundred new generated
/// keyframes, the covisibility graph with computed features as well as the SLAM and ground
/// truth poses are dumped").
struct CropGraphSampleResult {
  error_model::GraphSample sample;
  int dropped_edges = 0;  ///< edges whose features could not be computed (footprint off the ground)
  bool ok = false;        ///< the sample is valid (error_model::validate)
  std::string message;    ///< why not
};

/// The map's keyframes (by id, index k in the sample) and covisibility edges as an
/// error_model::GraphSample: the map frame M aligned on W by the Sim3 (Umeyama) that best
/// maps the keyframe positions, and a point along each keyframe's optical axis, onto their
/// ground truth (truth, by image utime), so that
/// positions, landmarks and distances are in metres; each edge's features
/// (error_model::compute_edge_features, thesis 3.4.1) from the landmarks both keyframes
/// observe (aligned position, observation count, saliency of their word) and the aligned
/// camera poses. An edge whose features throw (an aligned footprint that misses the ground)
/// is dropped and counted; a sample that is then invalid (disconnected, fewer than 3
/// keyframes) has ok = false and says why. Never throws on the map's content.
/// @throws std::logic_error if a keyframe has no truth.
CropGraphSampleResult CropGraphSample(const slam::MonocularSlam& slam,
                                      const std::map<std::int64_t, Eigen::Isometry3d>& truth);

}  // namespace skyobs::mission
