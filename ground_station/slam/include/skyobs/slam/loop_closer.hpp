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
  /// Issue 12: on the whole ring a loop between keyframes 64 apart (4542 -> 4478) passed
  /// with 40 pose inliers (of 138 matches) and moved its region from 0.11 m to 3.92 m of
  /// relative error; the 25 others, and every loop of the boustrophedon, hammer and rectangle
  /// runs flown, had 106-600 (measured). 80 refuses the first and keeps all the others.
  int min_pose_inliers = 80;
  int essential_min_weight = 100;  // [-] covisibility weight of an essential-graph edge
  int pose_graph_iterations = 20;  // [-]
  int global_ba_iterations = 10;   // [-]
  /// [-] 0: the global BA runs inside the loop's step, which tracks nothing until it ends
  /// (~3 CPU min at 3700 keyframes on the whole ring, issue 12). N > 0: it runs on a copy of
  /// the map in a thread of its own (GlobalBundleAdjustmentJob) and is merged when the N-th
  /// keyframe after the loop's is processed, the SLAM step waiting for it there if need be;
  /// a loop closed before then cancels it (its own BA covers the whole map again), as in
  /// ORB-SLAM. On the crop missions a keyframe comes about every 26 images (0.8 s at camera
  /// rate): 100 keyframes give the BA of a 3700-keyframe map its ~80 s on another core.
  /// Measured against 0 (issue 12): the first 1300 s of the ring, keyframe ATE 0.35 m against
  /// 0.60, 9 loops against 5 (tracking goes on over a map only the essential graph corrected),
  /// 10 % more SLAM CPU (cancelled BAs); a 300 s boustrophedon 0.18 m against 0.29.
  int global_ba_handover_keyframes = 100;
  bool fix_scale = false;          // [-] Sim3 of scale 1 (never for monocular: scale drifts)
  /// [-] largest move of the current keyframe a loop may make, as a fraction of the path
  /// the keyframes travelled since the loop keyframe. Drift grows with the path; a larger
  /// correction is place-recognition aliasing (issue 12: on the ring, two legs 177 m apart,
  /// whose images do not overlap, were matched as one place with 35 Sim3 and 81 pose
  /// inliers after 2.1 km, a correction of 8 % of the path, and the map moved by 135 m).
  /// Genuine loops move about 0.02 % (boustrophedon, 200 s: 0.4 m of end-to-start error
  /// after 2.2 km) to 0.14 % (slam_loop_closing_test's rectangle: 0.005 after 3.8 map
  /// units, measured); 2 % refuses a 177 m alias over paths up to 8.8 km. A tighter bound
  /// does not sort the ring's loops: over its first 1300 s (crop_ring.yaml) all 9 move by
  /// 0.009-0.14 %, and the two that made the end-to-start error worse (0.93 m -> 1.03 m,
  /// 0.99 m -> 4.0 m) move by 0.09 % and 0.14 %, as much as good ones; with a bound of
  /// 0.3 % the run is the same (0.35 m ATE, 9 loops, none refused). And good loops move
  /// more elsewhere: on the irregular area, whole, two that cut the end-to-start error 9x and
  /// 21x move by 0.48 % and 0.46 %, one by 1.4 % (16 loops, 0.24 m ATE over 78 km).
  double max_correction_per_path = 0.02;
  Sim3RansacConfig ransac;

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// What the loop closing did with one keyframe.
struct LoopResult {
  bool detected = false;   // a consistent candidate was found
  bool closed = false;     // the Sim3 was accepted and the map corrected
  long keyframe = -1;      // the current keyframe
  long loop_keyframe = -1; // the one it closes on
  Sim3 S_cl;               // [-] the similarity between them (loop keyframe -> current camera)
  int sim3_inliers = 0;    // [-] correspondences between the two keyframes that agree with the Sim3 (refined)
  int pose_inliers = 0;    // [-] projected loop points that agree with the re-estimated pose
  int matches = 0;         // [-] after the guided projection
  int fused = 0;           // [-] duplicate map points replaced
  double correction = 0.0; // [map units] how far the loop moves the current keyframe
  double path = 0.0;       // [map units] keyframe path from the loop keyframe to the current one
  Sim3GraphSummary pose_graph;
  OptimizationSummary global_ba;  // with a hand-over, filled in when merged (MonocularSlam::loops)
  bool global_ba_handed_over = false;  // its global BA runs on a thread (global_ba_handover_keyframes)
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
/// A candidate is trusted only if (issue 12: a loop on weak evidence between adjacent legs
/// of a boustrophedon made the map worse) at least min_bow_matches correspondences agree with
/// the refined Sim3, at least min_projected_matches loop points are found by the projection,
/// at least min_pose_inliers of them agree with the re-estimated pose, and the loop moves
/// the current keyframe by at most max_correction_per_path of the path travelled since the
/// loop keyframe; the rejected candidate's reason is in LoopResult::message.
class LoopCloser {
 public:
  /// @throws std::invalid_argument if config is invalid.
  LoopCloser(const PinholeCamera& camera, const LoopCloserConfig& config, const OptimizerConfig& optimizer);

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
