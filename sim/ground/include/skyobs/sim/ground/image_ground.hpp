// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/sim/ground/ground_texture.hpp"

namespace skyobs::sim::ground {

/// A user's orthophoto laid on the ground plane (`ground: {image: PATH, m_per_px: R}`), as
/// the thesis flew over IGN tiles. Outside the image the ground is a uniform grey.
class ImageGround final : public GroundTexture {
 public:
  /// @param image      BGR (CV_8UC3) or grey (CV_8UC1) orthophoto, north up.
  /// @param m_per_px   [m] ground size of one image pixel, > 0.
  /// @param p_W_centre [m] [ENU] world position of the image centre.
  /// @throws std::invalid_argument on an empty image, an unsupported type or bad m_per_px.
  ImageGround(const cv::Mat& image, double m_per_px,
              const Eigen::Vector2d& p_W_centre = Eigen::Vector2d::Zero());

  /// Reads the image file (any format OpenCV reads).
  /// @throws std::runtime_error naming the path when it cannot be read.
  static ImageGround load(const std::string& path, double m_per_px,
                          const Eigen::Vector2d& p_W_centre = Eigen::Vector2d::Zero());

  double m_per_px() const override { return m_per_px_; }
  int max_level() const override { return static_cast<int>(levels_.size()) - 1; }
  void fill(int level, long col0, long row0, cv::Mat& out) override;

  static constexpr unsigned char kOutsideGrey = 96;  // [-] value of the ground off the image

 private:
  std::vector<cv::Mat> levels_;
  double m_per_px_;
  long col_offset_ = 0;  // level-0 texel column of image column 0
  long row_offset_ = 0;
};

}  // namespace skyobs::sim::ground
