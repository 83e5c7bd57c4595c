// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "skyobs/slam/global_bundle_adjustment.hpp"
#include "skyobs/slam/map.hpp"
#include "skyobs/slam/optimizer.hpp"
#include "skyobs/slam/pinhole_camera.hpp"
#include "skyobs/slam/sim3.hpp"
#include "skyobs/slam/vocabulary.hpp"

namespace skyobs::slam {

/// Parameters of the loop closing.
struct LoopCloserConfig {
  int min_keyframes_between = 10;  // [-] keyframes since the last loop before another is sought
  int consistency = 3;             // [-] consecutive keyframes whose candidate groups must agree
  int min_bow_matches = 20;        // [-] bag-of-words matches with a candidate for the Sim3
  int min_projected_matches = 40;  // [-] matches after the Sim3-guided projection
  /// [-] of those matches, how many must agree with the current camera re-estimated on them.
  /// 80: genuine loops of the crop missions have 106-600, while an alias that broke its
  /// region had 40 (docs/results/slam_tuning.md).
  int min_pose_inliers = 80;
  int essential_min_weight = 100;  // [-] covisibility weight of an essential-graph edge
  int pose_graph_iterations = 20;  // [-]
  int global_ba_iterations = 10;   // [-]
  /// [-] 0: the global BA runs inside the loop's step, which tracks nothing until it ends
  /// (minutes of CPU on a whole mission's map). N > 0: it runs on a copy of the map in a
  /// thread of its own (GlobalBundleAdjustmentJob) and is merged when the N-th keyframe after
  /// the loop's is processed, the SLAM step waiting for it there if need be; a loop closed
  /// before then cancels it (its own BA covers the whole map again), as in ORB-SLAM. On the
  /// crop missions a keyframe comes about every 26 images (0.8 s at camera rate): 100
  /// keyframes leave a whole mission's BA time to finish on another core. Default 100: against
  /// 0, a lower keyframe ATE and more loops closed for about 10 % more SLAM CPU (cancelled
  /// BAs; docs/results/slam_tuning.md).
  int global_ba_handover_keyframes = 100;
  bool fix_scale = false;  // [-] Sim3 of scale 1 (never for monocular: scale drifts)
  /// [-] largest move of the current keyframe a loop may make, as a fraction of the path
  /// the keyframes travelled since the loop keyframe. Drift grows with the path; a larger
  /// correction is place-recognition aliasing (two places matched as one). Default 2 %:
  /// genuine loops move up to about 1.4 % of the path, the alias seen 8 %; a tighter bound
  /// does not tell good loops from bad ones (docs/results/slam_tuning.md).
  double max_correction_per_path = 0.02;
  Sim3RansacConfig ransac;

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// What the loop closing did with one keyframe.
struct LoopResult {
  bool detected = false;    // a consistent candidate was found
  bool closed = false;      // the Sim3 was accepted and the map corrected
  long keyframe = -1;       // the current keyframe
  long loop_keyframe = -1;  // the one it closes on
  Sim3 S_cl;                // [-] the similarity between them (loop keyframe -> current camera)
  int sim3_inliers =
      0;  // [-] correspondences between the two keyframes that agree with the Sim3 (refined)
  int pose_inliers = 0;     // [-] projected loop points that agree with the re-estimated pose
  int matches = 0;          // [-] after the guided projection
  int fused = 0;            // [-] duplicate map points replaced
  double correction = 0.0;  // [map units] how far the loop moves the current keyframe
  double path = 0.0;        // [map units] keyframe path from the loop keyframe to the current one
  Sim3GraphSummary pose_graph;
  OptimizationSummary global_ba;  // with a hand-over, filled in when merged (MonocularSlam::loops)
  bool global_ba_handed_over =
      false;  // its global BA runs on a thread (global_ba_handover_keyframes)
  std::string message;
  // A hand-over global BA (global_ba_handover_keyframes) this step merged or cancelled.
  std::optional<GlobalBaMerge> merged_global_ba;
  double cancelled_global_ba_cpu_s = 0.0;  // [s] CPU of a cancelled one's thread
};

/// ORB-SLAM's LoopClosing thread as one deterministic step per keyframe (after the local
/// mapping): detection with the bag of words (candidates scoring at least the lowest score of
/// the keyframe's covisible neighbours, not connected to it, in groups consistent over
/// `consistency` consecutive keyframes), a Sim(3) with each candidate (bag-of-words matches,
/// RANSAC, refined on the reprojection errors in both keyframes, then a projection of the
/// candidate's neighbourhood guided by it, on whose matches the current camera is re-estimated
/// in the candidate's frame), then the
/// correction: the current keyframe and its neighbours moved by the Sim3 with their points,
/// duplicate points fused, a loop edge, the essential graph optimised over Sim(3) (the scale
/// drift of monocular SLAM), the points moved with their reference keyframe, and a global
/// bundle adjustment (in the step, or handed over to a GlobalBundleAdjustmentJob and merged
/// global_ba_handover_keyframes later).
///
/// A candidate is trusted only if (a loop on weak evidence, such as between adjacent legs of
/// a boustrophedon, makes the map worse) at least min_bow_matches correspondences agree with
/// the refined Sim3, at least min_projected_matches loop points are found by the projection,
/// at least min_pose_inliers of them agree with the re-estimated pose, and the loop moves
/// the current keyframe by at most max_correction_per_path of the path travelled since the
/// loop keyframe; the rejected candidate's reason is in LoopResult::message.
class LoopCloser {
 public:
  /// @throws std::invalid_argument if config is invalid.
  LoopCloser(const PinholeCamera& camera, const LoopCloserConfig& config,
             const OptimizerConfig& optimizer);

  /// Looks for a loop at kf (its bag of words computed and in `places`), closes it if found.
  LoopResult process(Map* map, KeyFrame* kf, const PlaceDatabase& places);

  int loops_closed() const { return loops_closed_; }
  /// Merges the pending global BA now, if any (the end of a run).
  std::optional<GlobalBaMerge> finish(Map* map);

 private:
  std::vector<long> detect(const Map& map, const KeyFrame& kf, const PlaceDatabase& places);
  bool compute_sim3(Map* map, KeyFrame* kf, const std::vector<long>& candidates, LoopResult* r,
                    std::vector<MapPoint*>* loop_matches);
  void correct(Map* map, KeyFrame* kf, const std::vector<MapPoint*>& loop_matches, LoopResult* r);

  PinholeCamera camera_;
  LoopCloserConfig config_;
  OptimizerConfig optimizer_;
  struct Group {
    std::set<long> keyframes;
    int consistency = 0;
  };
  std::vector<Group> groups_;  // consistent groups of the previous keyframe
  long last_loop_keyframe_ = 0;
  int loops_closed_ = 0;
  std::unique_ptr<GlobalBundleAdjustmentJob> global_ba_;
  int global_ba_keyframes_ = 0;  // keyframes processed since global_ba_ started
};

}  // namespace skyobs::slam
