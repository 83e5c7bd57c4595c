// SPDX-License-Identifier: MIT
#include "skyobs/sim/ground/image_ground.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace skyobs::sim::ground {
namespace {
constexpr int kMaxLevel = 5;  // [-] coarsest mip level
}

ImageGround::ImageGround(const cv::Mat& image, double m_per_px, const Eigen::Vector2d& p_W_centre)
    : m_per_px_(m_per_px) {
  if (image.empty()) throw std::invalid_argument("ImageGround: the image is empty");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    throw std::invalid_argument("ImageGround: image type " + std::to_string(image.type()) +
                                " unsupported, expected 8-bit BGR or grey");
  }
  if (!(m_per_px > 0.0) || !std::isfinite(m_per_px)) {
    throw std::invalid_argument("ImageGround: m_per_px " + std::to_string(m_per_px) +
                                " must be finite and > 0");
  }
  if (!p_W_centre.allFinite())
    throw std::invalid_argument("ImageGround: centre position is not finite");
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = image;
  }
  // The image lies on the texel grid (its centre rounded to the nearest texel corner) and is
  // padded so that its offset and size are multiples of 2^kMaxLevel: every mip texel is then
  // the 2x2 mean of the level below, as GroundTexture promises.
  constexpr long kAlign = 1L << kMaxLevel;
  const long col = std::lround(p_W_centre.x() / m_per_px - 0.5 * bgr.cols);
  const long row = std::lround(-p_W_centre.y() / m_per_px - 0.5 * bgr.rows);
  const auto floor_to = [](long v, long a) { return (v >= 0 ? v / a : -((-v + a - 1) / a)) * a; };
  col_offset_ = floor_to(col, kAlign);
  row_offset_ = floor_to(row, kAlign);
  const long left = col - col_offset_;
  const long top = row - row_offset_;
  const long width = floor_to(left + bgr.cols + kAlign - 1, kAlign);
  const long height = floor_to(top + bgr.rows + kAlign - 1, kAlign);
  cv::Mat padded;
  cv::copyMakeBorder(bgr, padded, static_cast<int>(top), static_cast<int>(height - top - bgr.rows),
                     static_cast<int>(left), static_cast<int>(width - left - bgr.cols),
                     cv::BORDER_CONSTANT, cv::Scalar::all(kOutsideGrey));
  levels_.push_back(padded);
  for (int l = 1; l <= kMaxLevel; ++l) {
    cv::Mat next;
    cv::resize(levels_.back(), next, cv::Size(levels_.back().cols / 2, levels_.back().rows / 2),
               0.0, 0.0, cv::INTER_AREA);
    levels_.push_back(next);
  }
}

ImageGround ImageGround::load(const std::string& path, double m_per_px,
                              const Eigen::Vector2d& p_W_centre) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw std::runtime_error("ImageGround: cannot read image file '" + path + "'");
  return ImageGround(image, m_per_px, p_W_centre);
}

void ImageGround::fill(int level, long col0, long row0, cv::Mat& out) {
  if (level < 0 || level > max_level()) {
    throw std::invalid_argument("ImageGround::fill: level " + std::to_string(level) +
                                " outside [0, " + std::to_string(max_level()) + "]");
  }
  if (out.type() != CV_8UC3) throw std::invalid_argument("ImageGround::fill: out must be CV_8UC3");
  out.setTo(cv::Scalar::all(kOutsideGrey));
  const cv::Mat& src = levels_[level];
  const long c0 = col_offset_ >> level;  // exact: offsets are multiples of 2^kMaxLevel
  const long r0 = row_offset_ >> level;
  const long x0 = std::max(col0, c0);
  const long y0 = std::max(row0, r0);
  const long x1 = std::min(col0 + out.cols, c0 + src.cols);
  const long y1 = std::min(row0 + out.rows, r0 + src.rows);
  if (x1 <= x0 || y1 <= y0) return;
  const cv::Size size(static_cast<int>(x1 - x0), static_cast<int>(y1 - y0));
  src(cv::Rect(cv::Point(static_cast<int>(x0 - c0), static_cast<int>(y0 - r0)), size))
      .copyTo(
          out(cv::Rect(cv::Point(static_cast<int>(x0 - col0), static_cast<int>(y0 - row0)), size)));
}

}  // namespace skyobs::sim::ground
