// SPDX-License-Identifier: MIT
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "skyobs/slam/frame.hpp"
#include "skyobs/slam/keyframe.hpp"
#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam {

/// Descriptor matching of ORB-SLAM's ORBmatcher, restricted to geometric windows (guided by a
/// predicted position, or by the vocabulary nodes of the features).
namespace matcher {

constexpr int kThLow = 50;    // [bit] strict Hamming threshold (initialisation, triangulation)
constexpr int kThHigh = 100;  // [bit] loose threshold (projection; the pose optimisation rejects)

/// Matches the keypoints of f1 to those of f2 within `window` px of prev_matched[i] (where
/// keypoint i of f1 was last matched, initially its own position), best distance < kThLow
/// and < ratio x the second best, one to one. Updates prev_matched with the new positions.
/// @return matches12[i] = index in f2 or -1; and the number of matches.
int search_for_initialization(const Frame& f1, const Frame& f2, double window, double ratio,
                              std::vector<Eigen::Vector2d>* prev_matched,
                              std::vector<int>* matches12);

/// Motion-model search (ORB-SLAM's SearchByProjection from the last frame): projects the
/// map points tracked in `last` into f (pose f.X_CM) and matches each to the closest
/// keypoint within radius x (scale of its level in last) px, at that level +- 1, Hamming
/// < kThHigh; then keeps only the matches of consistent keypoint rotation. Sets
/// f.map_points (f must have none yet).
/// @return number of matches.
int search_from_last_frame(Frame* f, const Frame& last, const PinholeCamera& cam, double radius);

/// Local-map search: projects `points` into f (pose f.X_CM) and matches each, at the pyramid
/// level predicted from its distance (and the one below), to the best free keypoint within
/// radius x (scale of that level) px, Hamming < kThHigh and < ratio x the second best of the
/// same level. Points already matched in f or seen more than 60 deg off their mean viewing
/// direction are skipped. Sets f.map_points.
/// @param visible  if not null, receives the points that fell in the frustum.
/// @return number of new matches.
int search_by_projection(Frame* f, const std::vector<MapPoint*>& points, const PinholeCamera& cam,
                         double radius, double ratio, std::vector<MapPoint*>* visible = nullptr);

/// Fusion search (ORB-SLAM's Fuse): projects `points` into kf at its pose and pairs each with
/// the keypoint of least Hamming distance (< kThLow) within radius x (scale of the predicted
/// level) px, at that level or the one below, whose reprojection error passes chi2 (2 dof,
/// 95 %) at its own level. Unlike search_by_projection the keypoint may already observe a map
/// point: that is a duplicate to fuse. Points kf already observes, behind it or seen more than
/// 60 deg off their mean viewing direction are skipped; several points may pair with one
/// keypoint.
/// @return (keypoint index in kf, point) pairs, in the order of `points`.
std::vector<std::pair<int, MapPoint*>> search_for_fusion(const KeyFrame& kf,
                                                         const std::vector<MapPoint*>& points,
                                                         const PinholeCamera& cam, double radius);

/// Pairs of keypoints of k1 and k2 that observe no map point, lie within
/// sqrt(3.84) sigma of the epipolar segment of depths [min_depth, max_depth] in k1, and are
/// each other's best (Hamming < kThLow and < 0.8 x the second best).
std::vector<std::pair<int, int>> search_for_triangulation(const KeyFrame& k1, const KeyFrame& k2,
                                                          const PinholeCamera& cam,
                                                          double min_depth, double max_depth);

/// Matching by bag of words (ORB-SLAM's SearchByBoW): the keypoints of kf that observe a
/// map point against those of f (both with compute_bow done) that fall under the same
/// vocabulary node, best Hamming < kThLow and < ratio x the second best, one to one.
/// @return per keypoint of f, the map point matched or nullptr; and the count in *count.
std::vector<MapPoint*> search_by_bow(const KeyFrame& kf, const Frame& f, double ratio, int* count);

}  // namespace matcher
}  // namespace skyobs::slam
