// SPDX-License-Identifier: MIT
#include "skyobs/sim/camera/down_camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>
#include "skyobs/math/constants.hpp"

namespace skyobs::sim::camera {
namespace {
using skyobs::math::kPi;
// [-] a corner ray must descend at least this much per metre to count as seeing the ground:
// it keeps the footprint, and the texture it needs, finite.
constexpr double kMinDescent = 1e-3;
constexpr double kMaxMosaicPx = 64e6;  // [px] texture budget of one view
constexpr int kMargin = 2;             // [texel] around the footprint, for bilinear taps
}  // namespace

double CameraConfig::focal_px() const {
  return 0.5 * width / std::tan(0.5 * hfov);
}

void CameraConfig::validate() const {
  if (width < 8 || height < 8) {
    throw std::invalid_argument("CameraConfig: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " px, expected at least 8x8");
  }
  if (!(hfov > 0.0 && hfov < kPi * 170.0 / 180.0)) {
    throw std::invalid_argument("CameraConfig: hfov " + std::to_string(hfov) +
                                " rad, expected in (0, 170 deg)");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("CameraConfig: rate_hz " + std::to_string(rate_hz) +
                                ", expected > 0");
  }
}

Eigen::Isometry3d camera_pose(const Eigen::Vector3d& p_WG, double roll, double pitch, double yaw) {
  const Eigen::Matrix3d R_WG = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  Eigen::Matrix3d R_GC;
  R_GC << 0, -1, 0,  //
      -1, 0, 0,      //
      0, 0, -1;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R_WG * R_GC;
  X_WC.translation() = p_WG;
  return X_WC;
}

DownCamera::DownCamera(const CameraConfig& config, ground::GroundTexture& ground)
    : config_(config), ground_(ground) {
  config_.validate();
}

Eigen::Matrix3d DownCamera::intrinsics() const {
  const double f = config_.focal_px();
  Eigen::Matrix3d K;
  K << f, 0, 0.5 * (config_.width - 1), 0, f, 0.5 * (config_.height - 1), 0, 0, 1;
  return K;
}

bool DownCamera::project(const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W,
                         Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  const Eigen::Vector3d h = intrinsics() * p_C;
  if (pixel != nullptr) *pixel = h.hnormalized();
  return p_C.z() > 0.0;
}

Eigen::Matrix3d DownCamera::ground_to_image(const Eigen::Isometry3d& X_WC) const {
  const Eigen::Matrix3d R_CW = X_WC.linear().transpose();
  const Eigen::Vector3d t_CW = -R_CW * X_WC.translation();
  Eigen::Matrix3d M;
  M.col(0) = R_CW.col(0);
  M.col(1) = R_CW.col(1);
  M.col(2) = t_CW;
  return intrinsics() * M;
}

CameraImage DownCamera::render(std::int64_t utime, const Eigen::Isometry3d& X_WC) {
  const Eigen::Vector3d p_WC = X_WC.translation();
  const Eigen::Matrix3d K_inv = intrinsics().inverse();
  // Footprint: the ground points of the image corners (pixel edges, half a pixel out).
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  const double us[2] = {-0.5, config_.width - 0.5};
  const double vs[2] = {-0.5, config_.height - 0.5};
  for (const double u : us) {
    for (const double v : vs) {
      const Eigen::Vector3d ray_W = X_WC.linear() * (K_inv * Eigen::Vector3d(u, v, 1.0));
      const double descent = -ray_W.z() / ray_W.norm();
      if (!(p_WC.z() > 0.0) || !(descent > kMinDescent)) {
        throw std::invalid_argument(
            "DownCamera::render: image corner (" + std::to_string(u) + ", " + std::to_string(v) +
            ") does not see the ground from z = " + std::to_string(p_WC.z()) +
            " m; expected the camera above z = 0 looking down");
      }
      const Eigen::Vector3d q = p_WC + (-p_WC.z() / ray_W.z()) * ray_W;
      x_lo = std::min(x_lo, q.x());
      x_hi = std::max(x_hi, q.x());
      y_lo = std::min(y_lo, q.y());
      y_hi = std::max(y_hi, q.y());
    }
  }
  // Ground size of the centre pixel: sqrt |det| of the Jacobian of image -> ground there.
  const Eigen::Matrix3d H_g = ground_to_image(X_WC);
  const Eigen::Matrix3d G = H_g.inverse();  // image -> ground
  const Eigen::Vector3d c(0.5 * (config_.width - 1), 0.5 * (config_.height - 1), 1.0);
  const Eigen::Vector3d g = G * c;
  const double w = g.z();
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    J(0, k) = (G(0, k) * w - g.x() * G(2, k)) / (w * w);
    J(1, k) = (G(1, k) * w - g.y() * G(2, k)) / (w * w);
  }
  const double gsd = std::sqrt(std::abs(J.determinant()));  // [m/px]
  const double ratio = gsd / ground_.m_per_px();
  const int level =
      std::clamp(static_cast<int>(std::floor(std::log2(ratio) + 0.5)), 0, ground_.max_level());
  const double m = ground_.m_per_px() * std::ldexp(1.0, level);  // [m] texel of the level

  // Texels of the footprint: col = x / m, row = -y / m (GroundTexture grid).
  const long col0 = static_cast<long>(std::floor(x_lo / m)) - kMargin;
  const long col1 = static_cast<long>(std::floor(x_hi / m)) + kMargin;
  const long row0 = static_cast<long>(std::floor(-y_hi / m)) - kMargin;
  const long row1 = static_cast<long>(std::floor(-y_lo / m)) + kMargin;
  const double cols = static_cast<double>(col1 - col0 + 1);
  const double rows = static_cast<double>(row1 - row0 + 1);
  if (cols * rows > kMaxMosaicPx) {
    throw std::invalid_argument(
        "DownCamera::render: the view needs " + std::to_string(cols * rows / 1e6) +
        " Mpx of ground texture (level " + std::to_string(level) + "), more than " +
        std::to_string(kMaxMosaicPx / 1e6) + "; expected a near-nadir view");
  }
  const cv::Size size(static_cast<int>(cols), static_cast<int>(rows));
  if (mosaic_.rows < size.height || mosaic_.cols < size.width) {
    mosaic_.create(std::max(mosaic_.rows, size.height), std::max(mosaic_.cols, size.width),
                   CV_8UC3);
  }
  cv::Mat mosaic = mosaic_(cv::Rect(cv::Point(0, 0), size));
  ground_.fill(level, col0, row0, mosaic);
  const cv::Mat* source = &mosaic;
  cv::Mat grey;
  if (!config_.colour) {
    if (mosaic_grey_.rows < size.height || mosaic_grey_.cols < size.width) {
      mosaic_grey_.create(mosaic_.rows, mosaic_.cols, CV_8UC1);
    }
    grey = mosaic_grey_(cv::Rect(cv::Point(0, 0), size));
    cv::cvtColor(mosaic, grey, cv::COLOR_BGR2GRAY);
    source = &grey;
  }

  // Mosaic texel (i, j) (centre at integer coordinates for warpPerspective) is at
  //   x = (col0 + i + 0.5) m,  y = -(row0 + j + 0.5) m.
  Eigen::Matrix3d A;
  A << m, 0, (col0 + 0.5) * m, 0, -m, -(row0 + 0.5) * m, 0, 0, 1;
  const Eigen::Matrix3d H = H_g * A;  // mosaic -> image
  cv::Matx33d Hcv;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) Hcv(r, k) = H(r, k) / H(2, 2);
  }
  CameraImage out;
  out.utime = utime;
  out.X_WC = X_WC;
  out.mip_level = level;
  cv::warpPerspective(*source, out.image, Hcv, cv::Size(config_.width, config_.height),
                      cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace skyobs::sim::camera
