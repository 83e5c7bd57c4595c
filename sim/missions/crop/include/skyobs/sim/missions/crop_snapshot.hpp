// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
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
  /// keyframes left out of the sample: outside the largest component of the covisibility
  /// graph once the dropped edges are gone
  int dropped_keyframes = 0;
  bool ok = false;      ///< the sample is valid (error_model::validate)
  std::string message;  ///< why not
  /// The Hessian baseline was computed (sample.baseline_sigma filled), or why not.
  bool baseline = false;
  std::string baseline_message;
};

/// The map's keyframes (by id, index k in the sample) and covisibility edges as an
/// error_model::GraphSample: the map frame M aligned on W by the Sim3 (Umeyama) that best
/// maps the keyframe positions, and a point along each keyframe's optical axis, onto their
/// ground truth (truth, by image utime), so that
/// positions, landmarks and distances are in metres; each edge's features
/// (error_model::compute_edge_features, thesis 3.4.1) from the landmarks both keyframes
/// observe (aligned position, observation count, saliency of their word) and the aligned
/// camera poses. An edge whose features throw (an aligned footprint that misses the ground)
/// is dropped and counted. Only the largest connected part of the graph is kept (the others'
/// keyframes, left without covisible neighbours by the map or cut off by dropped edges, are
/// counted in dropped_keyframes); a sample that is then invalid (fewer than 3 keyframes)
/// has ok = false and says why. Never throws on the map's content.
///
/// With hessian_baseline, also the Hessian baseline (error_model::compute_hessian_baseline)
/// on the map's bundle adjustment as it stands: the keyframes, the good landmarks seen by two
/// of them or more, every such observation weighted as the SLAM's BA weights it (sigma =
/// 1.2^level px), expressed in W by the same alignment as p_WK_estimate. A baseline that
/// cannot be computed (rank deficient, ill conditioned) leaves baseline_sigma empty and says
/// why in baseline_message; the sample stays usable. So does one of more than
/// baseline_max_keyframes keyframes, whose dense baseline would cost too much (its message
/// says so).
/// @throws std::logic_error if a keyframe has no truth.
CropGraphSampleResult crop_graph_sample(
    const slam::MonocularSlam& slam, const std::map<std::int64_t, Eigen::Isometry3d>& truth,
    bool hessian_baseline = false, int baseline_max_keyframes = std::numeric_limits<int>::max());

}  // namespace skyobs::mission
