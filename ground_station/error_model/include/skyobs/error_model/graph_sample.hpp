// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include <Eigen/Core>

namespace skyobs::error_model {

/// One edge of a covisibility graph: keyframes i and j share landmarks; x is the feature
/// vector X_ij of thesis 3.4.1 (see EdgeFeatures::to_vector()).
struct CovisibilityEdge {
  int i = 0;
  int j = 0;
  Eigen::VectorXd x;
};

/// A snapshot of a SLAM covisibility graph with its ground truth: the input the error model
/// learns from (thesis 3.5.1: dumped every hundred keyframes). The SLAM snapshots fill it;
/// tests fill it with synthetic graphs.
///
/// p_WK_estimate[k] is the SLAM estimate of keyframe k's position, already expressed in the
/// world frame W (ENU) by the caller (the monocular map frame M aligned on W, similarity
/// included); p_WK_truth[k] is its true position. Both in metres.
struct GraphSample {
  std::vector<Eigen::Vector3d> p_WK_estimate;
  std::vector<Eigen::Vector3d> p_WK_truth;
  std::vector<CovisibilityEdge> edges;
  /// [m] Optional, for evaluation only: the Hessian baseline's sigma_kl of every pair
  /// (hessian_baseline.hpp), n x n, symmetric, zero diagonal, > 0 off it; empty when the
  /// snapshot carries none. The model never reads it.
  Eigen::MatrixXd baseline_sigma;

  bool has_baseline() const { return baseline_sigma.size() > 0; }
  int num_keyframes() const { return static_cast<int>(p_WK_truth.size()); }
};

/// Checks a sample: at least 2 keyframes, as many estimates as truths, edge ends in range
/// and distinct, every feature vector of size num_features, finite values, and a connected
/// graph (the resistance distance is infinite between components).
/// @throws std::invalid_argument naming the offending keyframe or edge.
void validate(const GraphSample& sample, int num_features);

/// True when the undirected graph on n nodes with these edges is connected.
bool is_connected(int n, const std::vector<CovisibilityEdge>& edges);

/// Keeps the largest connected component of the sample's graph (ties: the one with the
/// smallest keyframe index), its keyframes renumbered in their order, the edges between
/// them, and the baseline's rows and columns if any. A sample whose edge ends are out of
/// range is left for validate() to name.
/// @return for each keyframe index before, its index after, or -1 if it was dropped.
std::vector<int> keep_largest_component(GraphSample* sample);

/// Relative position error norm of every pair, thesis eq. 3.5:
/// e_kl = || (p^_k - p^_l) - (p_k - p_l) ||; symmetric n x n, zero diagonal.
Eigen::MatrixXd relative_errors(const GraphSample& sample);

}  // namespace skyobs::error_model
