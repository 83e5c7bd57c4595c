// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include "skyobs/slam/map.hpp"
#include "skyobs/slam/optimizer.hpp"
#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam {

/// Parameters of the local mapping.
struct LocalMapperConfig {
  int triangulation_neighbours = 10;  // [-] covisible keyframes searched for new points
  double min_baseline_ratio = 0.01;   // [-] baseline / median depth below which a pair is skipped
  double max_cos_parallax = 0.9998;  // [-] ORB-SLAM: rays closer than ~1.1 deg are not triangulated
  double min_found_ratio = 0.25;     // [-] culling: found / visible of a recent point
  int cull_after_keyframes = 2;      // [-] culling: a point this old needs > 2 observations
  // Duplicate fusion with the neighbours (ORB-SLAM's SearchInNeighbors, monocular values).
  // Off by default: on the ring it drifts more between loops and does not keep bad loops
  // from breaking the map (docs/results/slam_tuning.md).
  int fusion_neighbours = 0;  // [-] best covisible keyframes searched (0: no fusion; ORB-SLAM 20)
  int fusion_second_neighbours = 5;  // [-] and the best covisible of each of those
  double fusion_radius = 3.0;        // [px] search radius, times the level scale
  bool bundle_adjustment = true;
  // [-] the local BA frees the new keyframe and at most this many of its best covisible
  // keyframes (0: all of them, ORB-SLAM's way); the others that see the freed points are
  // held. Off by default, for experiments: capped at 20 the local BA costs about half as much
  // late in a long flight, but the loops land worse (SlamConfig::local_map_max_keyframes;
  // docs/results/slam_tuning.md).
  int bundle_adjustment_max_keyframes = 0;

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// What one keyframe did to the map.
struct LocalMappingSummary {
  int culled_points = 0;
  int new_points = 0;
  int fused_points = 0;  // duplicates merged into one point, or points a keyframe gained
  OptimizationSummary bundle_adjustment;
  double bundle_adjustment_cpu_s = 0.0;  // [s] CPU time of the local BA (figures only)
};

/// ORB-SLAM's LocalMapping thread as one deterministic step per new keyframe: registers the
/// keyframe's observations and covisibility edges, culls recent map points that tracking
/// rarely finds, triangulates new points with the covisible keyframes (epipolar-guided
/// search), fuses the duplicates between the keyframe and its neighbours (if
/// fusion_neighbours > 0), runs the local bundle adjustment and refreshes the edges.
class LocalMapper {
 public:
  /// @throws std::invalid_argument if config is invalid.
  LocalMapper(const PinholeCamera& camera, const LocalMapperConfig& config,
              const OptimizerConfig& optimizer);

  /// Registers recently created points for culling (the initial map's points).
  void add_recent(const std::vector<MapPoint*>& points);
  /// Inserts kf (whose frame already holds its tracked map points) into the map.
  LocalMappingSummary process(Map* map, KeyFrame* kf);
  /// One step of process (ORB-SLAM's SearchInNeighbors): projects kf's points into its best
  /// covisible keyframes and theirs (search_for_fusion), then their points into kf. A pair
  /// whose keypoint observes another point fuses the two (the one with more observations
  /// stays, Map::replace); a free keypoint gains the observation. Refreshes the descriptors
  /// and normals of kf's points; the covisibility edges are the caller's.
  /// @return number of fusions and observations added.
  int fuse_neighbours(Map* map, KeyFrame* kf);

 private:
  int cull_points(Map* map, const KeyFrame& kf);
  int create_points(Map* map, KeyFrame* kf);

  PinholeCamera camera_;
  LocalMapperConfig config_;
  OptimizerConfig optimizer_;
  std::vector<MapPoint*> recent_;  // in creation order
};

}  // namespace skyobs::slam
