// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::slam {

/// An undistorted pinhole camera (the rendered images of sim/camera have no distortion):
///   [u v 1]^T ~ K p_C,  K = [fx 0 cx; 0 fy cy; 0 0 1],
/// p_C in the OpenCV optical frame C (x right, y down, z along the optical axis), pixel
/// centres at integer coordinates.
struct PinholeCamera {
  int width = 800;    // [px]
  int height = 600;   // [px]
  double fx = 677.6;  // [px]
  double fy = 677.6;  // [px]
  double cx = 399.5;  // [px]
  double cy = 299.5;  // [px]

  /// Square pixels, f = (width / 2) / tan(hfov / 2), centre ((width - 1) / 2, (height - 1) / 2):
  /// the convention of sim::camera::CameraConfig (thesis 3.5.1: 800x600, HFOV 61 deg).
  /// @param hfov [rad] horizontal field of view.
  /// @throws std::invalid_argument on a bad size or field of view.
  static PinholeCamera from_hfov(int width, int height, double hfov);

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;

  Eigen::Matrix3d K() const;
  /// Pixel of a point in front of the camera (p_C.z() > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }
  /// The ray (x, y, 1) through pixel uv.
  Eigen::Vector3d unproject(const Eigen::Vector2d& uv) const {
    return {(uv.x() - cx) / fx, (uv.y() - cy) / fy, 1.0};
  }
  /// Whether uv is inside the image, `margin` pixels from its border.
  bool in_image(const Eigen::Vector2d& uv, double margin = 0.0) const {
    return uv.x() >= margin && uv.y() >= margin && uv.x() <= width - 1 - margin &&
           uv.y() <= height - 1 - margin;
  }
};

}  // namespace skyobs::slam
