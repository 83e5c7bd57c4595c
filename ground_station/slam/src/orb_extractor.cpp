// SPDX-License-Identifier: MIT
#include "skyobs/slam/orb_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::slam {
namespace {
constexpr int kEdgeThreshold = 19;  // [px] cv::ORB's border, ORB-SLAM's value
constexpr int kPatchSize = 31;      // [px] cv::ORB's patch

// Stronger first; equal responses by position, so the order does not depend on detection order.
bool stronger(const cv::KeyPoint& a, const cv::KeyPoint& b) {
  if (a.response != b.response) return a.response > b.response;
  if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
  if (a.pt.x != b.pt.x) return a.pt.x < b.pt.x;
  return a.octave < b.octave;
}
}  // namespace

void OrbConfig::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("OrbConfig: " + what); };
  if (num_features < 50) fail("num_features " + std::to_string(num_features) + ", expected >= 50");
  if (!(scale_factor > 1.0f && scale_factor < 2.0f))
    fail("scale_factor " + std::to_string(scale_factor) + ", expected in (1, 2)");
  if (num_levels < 1 || num_levels > 12)
    fail("num_levels " + std::to_string(num_levels) + ", expected in [1, 12]");
  if (fast_threshold < 1 || fast_threshold > 100)
    fail("fast_threshold " + std::to_string(fast_threshold) + ", expected in [1, 100]");
  if (min_fast_threshold < 1 || min_fast_threshold > fast_threshold)
    fail("min_fast_threshold " + std::to_string(min_fast_threshold) +
         ", expected in [1, fast_threshold = " + std::to_string(fast_threshold) + "]");
  if (grid_cols < 1 || grid_rows < 1)
    fail("grid " + std::to_string(grid_cols) + "x" + std::to_string(grid_rows) +
         ", expected >= 1x1");
  if (oversample < 1) fail("oversample " + std::to_string(oversample) + ", expected >= 1");
}

OrbExtractor::OrbExtractor(const OrbConfig& config) : config_(config) {
  config_.validate();
  auto create = [&](int threshold) {
    return cv::ORB::create(config_.num_features * config_.oversample, config_.scale_factor,
                           config_.num_levels, kEdgeThreshold, 0, 2, cv::ORB::HARRIS_SCORE,
                           kPatchSize, threshold);
  };
  orb_ = create(config_.fast_threshold);
  orb_min_ = create(config_.min_fast_threshold);
}

Frame OrbExtractor::extract(long id, std::int64_t utime, const cv::Mat& grey) {
  Frame f;
  f.id = id;
  f.utime = utime;
  f.width = grey.cols;
  f.height = grey.rows;
  f.level_scale.resize(static_cast<std::size_t>(config_.num_levels));
  for (int l = 0; l < config_.num_levels; ++l)
    f.level_scale[static_cast<std::size_t>(l)] =
        std::pow(config_.scale_factor, static_cast<float>(l));

  std::vector<cv::KeyPoint> corners;
  orb_->detect(grey, corners);
  if (static_cast<int>(corners.size()) < config_.num_features &&
      config_.min_fast_threshold < config_.fast_threshold) {
    orb_min_->detect(grey, corners);
  }
  std::stable_sort(corners.begin(), corners.end(), stronger);
  // Spread over the grid: each cell its quota of its strongest, then the strongest left.
  const int cells = config_.grid_cols * config_.grid_rows;
  const int quota = std::max(1, config_.num_features / cells);
  std::vector<int> taken(static_cast<std::size_t>(cells), 0);
  std::vector<bool> kept(corners.size(), false);
  std::vector<cv::KeyPoint> selected;
  selected.reserve(static_cast<std::size_t>(config_.num_features));
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const int c = std::clamp(static_cast<int>(corners[i].pt.x * config_.grid_cols / grey.cols), 0,
                             config_.grid_cols - 1);
    const int r = std::clamp(static_cast<int>(corners[i].pt.y * config_.grid_rows / grey.rows), 0,
                             config_.grid_rows - 1);
    int& n = taken[static_cast<std::size_t>(r * config_.grid_cols + c)];
    if (n < quota) {
      ++n;
      kept[i] = true;
      selected.push_back(corners[i]);
    }
  }
  for (std::size_t i = 0;
       i < corners.size() && static_cast<int>(selected.size()) < config_.num_features; ++i) {
    if (!kept[i]) selected.push_back(corners[i]);
  }
  orb_->compute(grey, selected, f.descriptors);
  f.keypoints = std::move(selected);
  f.build_grid();
  return f;
}

}  // namespace skyobs::slam
