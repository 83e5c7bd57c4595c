// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "skyobs/error_model/error_distribution.hpp"
#include "skyobs/error_model/graph_sample.hpp"

namespace skyobs::error_model {

/// Synthetic covisibility graphs whose true error law is known, to test the learning
/// before the SLAM produces real ones.
///
/// Keyframes lie along a boustrophedon of legs (spacing 20 m along a leg, 40 m between
/// legs); edges join consecutive keyframes, keyframes two apart with probability 1/2, and
/// neighbours on adjacent legs with probability cross_leg_probability. Each edge gets
/// random EdgeFeatures (count 10-200, random histograms, overlap area) and a true
/// conductance
///   a*_e = (num_covisible / 50) (0.25 + h_e),  h_e = parallax mass at >= 2 degrees,
/// a function of its features. The position errors are, per axis,
///   d ~ N(0, error_scale^2 (L*+ + J/n)),   L* the Laplacian of a*,
/// so that d_k - d_l ~ N(0, error_scale^2 R*_kl I_3): e_kl is Maxwell with
/// sigma*_kl = error_scale sqrt(R*_kl) (or half-normal, one axis, if asked). With
/// kStudentT the whole graph's d is further divided by sqrt(w / dof), w ~ chi2_dof drawn once
/// per graph (a run's drift scale, as measured on the crop dataset): each e_kl is then the
/// 3-D Student t's norm with scale sigma*_kl, the pairs of one graph sharing w.
struct SyntheticGraphConfig {
  int min_keyframes = 20;
  int max_keyframes = 40;
  int keyframes_per_leg = 8;
  double cross_leg_probability = 0.4;
  double error_scale = 0.5;  ///< [m]
  ErrorDistribution distribution = ErrorDistribution::kMaxwell;
  double dof = 5.0;  ///< kStudentT only: an integer nu
};

struct SyntheticGraph {
  GraphSample sample;
  Eigen::MatrixXd true_sigma;  ///< [m] sigma*_kl, n x n
};

/// One graph from its seed. @throws std::invalid_argument on a bad config.
SyntheticGraph make_synthetic_graph(const SyntheticGraphConfig& config, std::uint64_t seed);

/// count graphs with seeds derived from seed.
std::vector<SyntheticGraph> make_synthetic_dataset(const SyntheticGraphConfig& config, int count,
                                                   std::uint64_t seed);

}  // namespace skyobs::error_model
