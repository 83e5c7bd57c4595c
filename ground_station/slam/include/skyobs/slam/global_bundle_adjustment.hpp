// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <thread>

#include "skyobs/slam/map.hpp"
#include "skyobs/slam/optimizer.hpp"
#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam {

/// What merging a global bundle adjustment into the map did.
struct GlobalBaMerge {
  OptimizationSummary summary;   // of the solve (nothing is applied unless summary.converged)
  double cpu_s = 0.0;            // [s] CPU time of the thread that solved it
  int keyframes_set = 0;         // keyframes of the copy, given their optimised pose
  int keyframes_propagated = 0;  // keyframes made since, moved with their spanning-tree parent
  int points_set = 0;            // points of the copy, given their optimised position
  int points_moved = 0;          // points made since, moved with their first keyframe
  int outliers_erased = 0;       // outlier observations of the solution still in the map
};

/// The global bundle adjustment after a loop closure, solved on a copy of the map by a thread
/// of its own while tracking and local mapping go on (ORB-SLAM's RunGlobalBundleAdjustment),
/// then merged back. The map is touched only by the constructor (the copy) and by merge();
/// the caller merges at a point fixed by the data (LoopCloserConfig::
/// global_ba_handover_keyframes later), waiting for the thread if it has not finished, or
/// cancels the job (a newer loop's BA replaces it): either way what the map becomes does not
/// depend on how far the thread got, and a seed still gives the same map bit for bit.
class GlobalBundleAdjustmentJob {
 public:
  /// Copies every keyframe (the first one held: the gauge) and point of map, and starts.
  GlobalBundleAdjustmentJob(const Map& map, const PinholeCamera& cam, int iterations,
                            const OptimizerConfig& config);
  /// Cancels and joins.
  ~GlobalBundleAdjustmentJob();
  GlobalBundleAdjustmentJob(const GlobalBundleAdjustmentJob&) = delete;
  GlobalBundleAdjustmentJob& operator=(const GlobalBundleAdjustmentJob&) = delete;

  /// Waits for the solution and writes it into map as ORB-SLAM does: the keyframes of the
  /// copy take their optimised poses; those made since follow their spanning-tree parent,
  /// their pose relative to it kept; the points of the copy take their optimised positions,
  /// the others follow their first keyframe (or, if it is gone, their first observer); the
  /// observations the solution found outliers are erased if still in the map. Call once.
  GlobalBaMerge merge(Map* map);
  /// Stops the solve at Ceres' next iteration and joins; the solution is dropped.
  /// @return [s] the CPU time the thread spent.
  double cancel();

 private:
  void join();

  BundleProblem problem_;
  int iterations_;
  OptimizerConfig config_;
  std::vector<bool> outlier_;
  OptimizationSummary summary_;
  double cpu_s_ = 0.0;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

}  // namespace skyobs::slam
