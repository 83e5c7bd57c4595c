// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "skyobs/sim/ground/ground_texture.hpp"

namespace skyobs::sim::camera {

/// The down-looking camera of the crop mission (thesis 3.5.1: HFOV 61 deg, 800x600, 32 Hz).
struct CameraConfig {
  int width = 800;                                      // [px]
  int height = 600;                                     // [px]
  double hfov = 61.0 * 3.14159265358979323846 / 180.0;  // [rad] horizontal field of view
  double rate_hz = 32.0;                                // [Hz] frame rate, thesis 3.5.1
  bool colour = false;  // BGR images when true, else grey (what the SLAM consumes)

  /// [px] focal length of the pinhole model: (width / 2) / tan(hfov / 2) (square pixels).
  double focal_px() const;
  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Pose of the camera frame C (OpenCV optical frame: x right, y down, z along the optical
/// axis) of a down-looking camera on a mount G whose attitude is given in FLU roll, pitch,
/// yaw (R_WG = Rz(yaw) Ry(pitch) Rx(roll), ENU world). With zero roll and pitch the camera
/// looks straight down, the top of the image towards the heading yaw and the image x axis
/// to the right of the track: R_GC has columns x_C = -y_G, y_C = -x_G, z_C = -z_G.
/// @param p_WG [m] [ENU] camera position.
Eigen::Isometry3d camera_pose(const Eigen::Vector3d& p_WG, double roll, double pitch, double yaw);

/// One rendered image and the ground truth it was rendered from.
struct CameraImage {
  std::int64_t utime = 0;                                  // [us] sim time of the exposure
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // camera pose, ground truth
  int mip_level = 0;  // [-] ground texture level the image was sampled from
  cv::Mat image;      // CV_8UC1 or CV_8UC3, height x width
};

/// A pinhole camera imaging the textured ground plane z = 0 (thesis 3.5.1 rendered IGN
/// orthophotos in Morse; here the plane is rendered exactly through its homography).
///
/// Pinhole model, pixel centres at integer coordinates (OpenCV convention):
///   [u v 1]^T ~ K (R_CW p_W + t_CW),  K = [f 0 cx; 0 f cy; 0 0 1],
///   cx = (width - 1) / 2, cy = (height - 1) / 2.
/// For ground points p_W = (x, y, 0) this is the homography H_g = K [r1 r2 t_CW], r_i the
/// columns of R_CW. An image is sampled from the ground mip level whose texel best matches
/// the ground size of a pixel at the image centre (nearest level in log2 of the ratio),
/// bilinearly: the texture is box-filtered to the pixel scale, so the image does not alias.
class DownCamera {
 public:
  /// @throws std::invalid_argument if config is invalid.
  DownCamera(const CameraConfig& config, ground::GroundTexture& ground);

  const CameraConfig& config() const { return config_; }
  /// The intrinsic matrix K.
  Eigen::Matrix3d intrinsics() const;
  /// Pixel coordinates of a world point, and whether it is in front of the camera.
  bool project(const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W,
               Eigen::Vector2d* pixel) const;
  /// H_g: ground (x, y, 1) -> image (u, v, 1), up to scale.
  Eigen::Matrix3d ground_to_image(const Eigen::Isometry3d& X_WC) const;

  /// Renders the ground seen from X_WC.
  /// @throws std::invalid_argument if a corner of the image does not see the ground (camera
  /// below the ground, or looking at or above the horizon) or the view needs more than
  /// 64 Mpx of texture.
  CameraImage render(std::int64_t utime, const Eigen::Isometry3d& X_WC);

 private:
  CameraConfig config_;
  ground::GroundTexture& ground_;
  cv::Mat mosaic_;  // texels around the footprint, reused between frames
  cv::Mat mosaic_grey_;
};

}  // namespace skyobs::sim::camera
