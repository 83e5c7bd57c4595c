// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "skyobs/slam/vocabulary.hpp"

namespace skyobs::slam {

class MapPoint;

/// One image reduced to its ORB features (ORB-SLAM's Frame): keypoints, their 256-bit
/// descriptors, a grid to find the keypoints near a pixel, and, once tracked, its pose and
/// the map point each keypoint was matched to.
struct Frame {
  static constexpr int kGridCell = 40;  // [px] side of a cell of the search grid

  long id = -1;                         // [-] frame counter of the SLAM
  std::int64_t utime = 0;               // [us] sim time of the exposure
  int width = 0;                        // [px]
  int height = 0;                       // [px]
  std::vector<cv::KeyPoint> keypoints;  // pixel positions (undistorted), octave = level
  cv::Mat descriptors;                  // CV_8UC1, one 32-byte row per keypoint
  std::vector<float> level_scale;       // [-] scale factor of each pyramid level (1, s, s^2...)
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();  // map pose in the camera frame
  std::vector<MapPoint*> map_points;                       // per keypoint, nullptr when unmatched
  std::vector<bool> outliers;  // per keypoint, set by the pose optimisation
  BowVector bow;               // bag of words, once computed (compute_bow)
  FeatureVector features;      // keypoints by vocabulary node at level kBowLevel

  /// [-] Level below the root of the vocabulary nodes that group the features for matching
  /// by bag of words (ORB-SLAM's 4 levels up from the leaves of its 6-level tree).
  static constexpr int kBowLevel = 2;
  /// Fills bow and features (once; a no-op if bow is already set).
  void compute_bow(const Vocabulary& vocabulary);

  std::size_t size() const { return keypoints.size(); }
  /// The 32 descriptor bytes of keypoint i.
  const std::uint8_t* descriptor(std::size_t i) const {
    return descriptors.ptr<std::uint8_t>(static_cast<int>(i));
  }
  Eigen::Vector2d pixel(std::size_t i) const { return {keypoints[i].pt.x, keypoints[i].pt.y}; }
  int level(std::size_t i) const { return keypoints[i].octave; }
  /// [px^2] variance of a keypoint's position: (scale of its level)^2 (ORB-SLAM's model).
  double sigma2(std::size_t i) const {
    const double s = level_scale[static_cast<std::size_t>(level(i))];
    return s * s;
  }
  Eigen::Isometry3d X_MC() const { return X_CM.inverse(); }

  /// Builds the grid; call after filling keypoints.
  void build_grid();
  /// Indices of the keypoints within radius r [px] of (u, v) whose level is in
  /// [min_level, max_level] (max_level < 0: any), in increasing index order.
  std::vector<int> features_in_area(double u, double v, double r, int min_level = 0,
                                    int max_level = -1) const;
  /// The same into *out (cleared first), for loops that query many areas: no allocation
  /// once out has grown.
  void features_in_area(double u, double v, double r, int min_level, int max_level,
                        std::vector<int>* out) const;
  /// Number of keypoints matched to a map point and not flagged outlier.
  int tracked() const;

 private:
  int grid_cols_ = 0;
  int grid_rows_ = 0;
  std::vector<std::vector<int>> grid_;  // keypoint indices per cell, row-major
};

/// Hamming distance of two 256-bit ORB descriptors.
int hamming(const std::uint8_t* a, const std::uint8_t* b);

}  // namespace skyobs::slam
