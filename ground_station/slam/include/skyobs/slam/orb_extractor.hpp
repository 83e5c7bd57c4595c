// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "skyobs/slam/frame.hpp"

namespace skyobs::slam {

/// Parameters of the ORB features (ORB-SLAM2's defaults for 640x480 scaled to 800x600).
struct OrbConfig {
  int num_features = 1500;    // [-] kept per image
  float scale_factor = 1.2f;  // [-] between pyramid levels
  int num_levels = 8;         // [-]
  // [-] FAST intensity threshold tried first (ORB-SLAM's iniThFAST is 20). 30 here: on the
  // rendered crop fields FAST at 20 finds several times more corners than are kept, and
  // scoring them is most of the extraction; at 30 nearly the same features are kept in about
  // a quarter less time (orb_bench; docs/results/slam_tuning.md).
  int fast_threshold = 30;
  int min_fast_threshold = 12;  // [-] retried with when the first gives fewer than num_features
                                //     corners (ORB-SLAM's minThFAST; low-contrast crop fields)
  int grid_cols = 8;            // [-] cells over which the features are spread
  int grid_rows = 6;
  int oversample = 2;  // [-] FAST corners detected per feature kept

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Extracts grid-distributed ORB features (cv::ORB) from a grey image.
///
/// ORB-SLAM spreads its features with a quadtree per level; here cv::ORB detects
/// oversample x num_features corners over the pyramid, and each cell of a grid_cols x
/// grid_rows grid keeps its num_features / cells strongest (Harris response; ties broken by
/// position), the remaining budget going to the strongest left over anywhere. The result is a
/// pure function of the image: cv::ORB's parallel loops write disjoint outputs, and the
/// selection is a stable sort.
///
/// Two FAST thresholds, as ORB-SLAM: the corners are detected at fast_threshold, and again at
/// min_fast_threshold only when that gives fewer than num_features. FAST's scoring of every
/// candidate pixel is most of the extraction, and a higher threshold passes fewer pixels
/// while the corners kept (the best by FAST score, then Harris) stay nearly the same
/// (OrbConfig::fast_threshold; docs/results/slam_tuning.md).
class OrbExtractor {
 public:
  /// @throws std::invalid_argument if config is invalid.
  explicit OrbExtractor(const OrbConfig& config = OrbConfig{});

  const OrbConfig& config() const { return config_; }

  /// Features of a CV_8UC1 image, in a Frame with its grid built (pose and matches unset).
  /// @pre grey is CV_8UC1 and not empty (the caller checks; see MonocularSlam::track).
  Frame extract(long id, std::int64_t utime, const cv::Mat& grey);

 private:
  OrbConfig config_;
  cv::Ptr<cv::ORB> orb_;      // at fast_threshold
  cv::Ptr<cv::ORB> orb_min_;  // at min_fast_threshold
};

}  // namespace skyobs::slam
