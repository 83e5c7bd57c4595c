// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "skyobs/slam/frame.hpp"
#include "skyobs/slam/initializer.hpp"
#include "skyobs/slam/local_mapper.hpp"
#include "skyobs/slam/loop_closer.hpp"
#include "skyobs/slam/map.hpp"
#include "skyobs/slam/optimizer.hpp"
#include "skyobs/slam/orb_extractor.hpp"
#include "skyobs/slam/pinhole_camera.hpp"
#include "skyobs/slam/stage_times.hpp"
#include "skyobs/slam/vocabulary.hpp"

namespace skyobs::slam {

/// Parameters of the whole SLAM.
struct SlamConfig {
  PinholeCamera camera;
  OrbConfig orb;
  InitializerConfig initializer;
  OptimizerConfig optimizer;
  LocalMapperConfig local_mapper;
  LoopCloserConfig loop_closer;
  bool loop_closing = true;      // run the LoopCloser after each keyframe's local mapping
  bool keyframe_culling = true;  // remove redundant keyframes after each local mapping
  double culling_redundancy =
      0.9;                     // [-] share of a keyframe's points seen by >= 3 others at its scale
  double init_window = 100.0;  // [px] initialisation search window (ORB-SLAM's)
  int init_min_matches = 100;  // [-] below, the initialisation restarts from this frame
  double track_radius = 15.0;  // [px] motion-model search (ORB-SLAM's, monocular)
  double local_map_radius = 4.0;       // [px] local-map search, times the level scale
  int min_tracked = 30;                // [-] inliers below which tracking is lost
  double keyframe_ratio = 0.9;         // [-] new keyframe when tracked < ratio x reference's
  int max_keyframe_interval = 30;      // [frames] new keyframe at the latest after this many
  int local_keyframe_neighbours = 10;  // [-] covisible keyframes added to the local map
  // [-] at most this many keyframes in the tracking's local map (0: no cap; ORB-SLAM2 stops
  // at 80). The keyframes that share points with the frame come first, most shared first,
  // then their neighbours. Off by default, for experiments (the `slam:` section of a crop
  // mission): capped at 40, with the local BA at 20, the SLAM takes about 10 % less CPU but
  // the ring flown whole had 3x the ATE (docs/results/slam_tuning.md).
  int local_map_max_keyframes = 0;
  int min_features = 100;  // [-] fewer in an image: the frame is skipped
  std::string vocabulary_path = default_vocabulary_path();  // ORB vocabulary (Vocabulary::load)

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// What happened to one image.
enum class TrackingStatus {
  kInitialising,    // no map yet; the image is (or is matched to) the initialisation reference
  kInitialised,     // this image and the reference made the first map
  kTracking,        // pose estimated
  kLost,            // too few inliers: pose unknown (motion model, then relocalisation next)
  kBadImage,        // wrong size or encoding: image ignored
  kTooFewFeatures,  // blank or featureless image: image ignored
};
const char* to_string(TrackingStatus s);

struct TrackResult {
  TrackingStatus status = TrackingStatus::kInitialising;
  std::string message;
  long frame_id = -1;
  int features = 0;
  int tracked = 0;  // [-] inlier map points
  bool new_keyframe = false;
  bool relocalised = false;       // tracking was lost and the pose was found again in the map
  bool loop_closed = false;       // the new keyframe closed a loop (the map was corrected)
  bool global_ba_merged = false;  // the last loop's handed-over global BA was merged (if its solve
                                  // was usable: LoopResult::global_ba)
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();  // camera pose in the map (if tracked)
};

/// A keyframe's pose with its timestamp.
struct StampedPose {
  std::int64_t utime = 0;                                  // [us]
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();  // camera pose in the map M
};

/// The monocular graph SLAM (ORB-SLAM2's tracking and local mapping, thesis 3.3): each call
/// to track() runs, in this one thread, the tracking of the image and, when it makes a
/// keyframe, the whole local mapping step, so the map after image k depends only on the
/// images 0..k (ORB-SLAM2 runs local mapping in a thread of its own, so its map depends on
/// timing). The map frame M is the first keyframe's camera frame, scaled so that the median
/// depth of the initial map is 1.
///
/// Per image: ORB features; before the map exists, two-view initialisation against a
/// reference image (Initializer); then the constant-velocity prediction, the motion-model
/// search and pose optimisation, the local-map search and a second pose optimisation; a new
/// keyframe when fewer than keyframe_ratio of the reference keyframe's points are tracked (or
/// after max_keyframe_interval images), handed to the LocalMapper, its bag of words to the
/// place database; its covisible keyframes whose points are >= culling_redundancy seen by 3
/// others are culled (ORB-SLAM's KeyFrameCulling); then the LoopCloser runs (in the same
/// step, so a closed loop corrects the map before the next image; only its global bundle
/// adjustment may solve on a thread, on a copy of the map, merged back at a keyframe fixed
/// by the data: LoopCloserConfig::global_ba_handover_keyframes). Relocalisation, after a first lost
/// image that the motion model in a 4x window could not recover, queries the place database
/// (ORB-SLAM's candidates) and matches by bag of words, then EPnP.
class MonocularSlam {
 public:
  /// @throws std::invalid_argument if config is invalid; std::runtime_error if the
  /// vocabulary cannot be read.
  explicit MonocularSlam(const SlamConfig& config);

  /// Processes one image: CV_8UC1 (or CV_8UC3 BGR, converted) of the camera's size. Never
  /// throws on bad images: they give kBadImage or kTooFewFeatures.
  TrackResult track(std::int64_t utime, const cv::Mat& image);
  /// The end of a run: merges the global BA of the last loop if it is still handed over
  /// (LoopCloserConfig::global_ba_handover_keyframes), waiting for it. Tracking may go on
  /// after it.
  void finish();

  const Map& map() const { return map_; }
  const SlamConfig& config() const { return config_; }
  bool initialised() const { return map_.num_keyframes() > 0; }
  const Vocabulary& vocabulary() const { return vocabulary_; }
  /// Keyframes removed as redundant so far.
  int culled_keyframes() const { return culled_keyframes_; }
  /// The loops closed so far, in order.
  const std::vector<LoopResult>& loops() const { return loops_; }
  /// The loops detected (a consistent candidate) but not closed, in order; message says why.
  const std::vector<LoopResult>& rejected_loops() const { return rejected_loops_; }
  const PlaceDatabase& places() const { return places_; }
  /// [-] A landmark's global saliency for the error model: the idf, in the
  /// vocabulary, of the word of its representative descriptor.
  double saliency(const MapPoint& mp) const { return vocabulary_.saliency(mp.descriptor().data()); }
  /// Relocalisation candidates of a frame (ORB-SLAM's DetectRelocalizationCandidates): the
  /// keyframes sharing >= 80 % of the most shared words; each scores the sum over itself and
  /// its 10 best covisible candidates, and the best keyframe of every group within 75 % of
  /// the best group is kept. By decreasing score (ties by id).
  std::vector<long> relocalisation_candidates(Frame* f);
  /// Keyframe poses in keyframe order.
  std::vector<StampedPose> keyframe_trajectory() const;
  /// [s] CPU time of each stage so far (figures only).
  const StageTimes& stage_times() const { return times_; }
  /// Sizes of the local maps searched so far (figures only).
  const LocalMapTotals& local_map_totals() const { return local_map_totals_; }

 private:
  TrackResult initialise(Frame f);
  bool create_initial_map(Frame f, const TwoViewResult& r,
                          const std::vector<std::pair<int, int>>& pairs);
  TrackResult track_frame(Frame f);
  void track_local_map(Frame* f);
  bool relocalise(Frame* f);
  bool need_keyframe(const Frame& f) const;
  /// Makes f a keyframe; sets r->loop_closed and r->global_ba_merged.
  void insert_keyframe(const Frame& f, TrackResult* r);
  void account(const GlobalBaMerge& merged);
  void reset_initialisation(Frame* f);

  KeyFrame* add_keyframe(Frame f);
  int cull_keyframes(KeyFrame* kf);

  SlamConfig config_;
  Vocabulary vocabulary_;
  PlaceDatabase places_;
  OrbExtractor extractor_;
  LocalMapper local_mapper_;
  LoopCloser loop_closer_;
  std::vector<LoopResult> loops_;
  std::vector<LoopResult> rejected_loops_;
  int culled_keyframes_ = 0;
  StageTimes times_;
  LocalMapTotals local_map_totals_;
  Map map_;
  long next_frame_ = 0;

  // Initialisation.
  std::optional<Frame> init_ref_;
  std::vector<Eigen::Vector2d> prev_matched_;

  // Tracking.
  std::optional<Frame> last_;
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  // X_C(k)C(k-1)
  int skipped_ = 0;  // images since the last tracked one, not counting it
  bool lost_ = false;
  KeyFrame* reference_ = nullptr;
  long last_keyframe_frame_ = 0;
};

}  // namespace skyobs::slam
