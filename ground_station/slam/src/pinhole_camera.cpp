// SPDX-License-Identifier: MIT
#include "skyobs/slam/pinhole_camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include "skyobs/math/constants.hpp"

namespace skyobs::slam {

PinholeCamera PinholeCamera::from_hfov(int width, int height, double hfov) {
  using skyobs::math::kPi;
  if (!(hfov > 0.0 && hfov < kPi)) {
    throw std::invalid_argument("PinholeCamera::from_hfov: hfov " + std::to_string(hfov) +
                                " rad, expected in (0, pi)");
  }
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * hfov);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.validate();
  return c;
}

void PinholeCamera::validate() const {
  if (width < 16 || height < 16) {
    throw std::invalid_argument("PinholeCamera: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " px, expected at least 16x16");
  }
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    throw std::invalid_argument("PinholeCamera: focal lengths (" + std::to_string(fx) + ", " +
                                std::to_string(fy) + ") px, expected finite and > 0");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    throw std::invalid_argument("PinholeCamera: principal point not finite");
  }
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

}  // namespace skyobs::slam
