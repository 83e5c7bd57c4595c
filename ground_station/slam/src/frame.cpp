// SPDX-License-Identifier: MIT
#include "skyobs/slam/frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "skyobs/slam/map_point.hpp"

namespace skyobs::slam {

int hamming(const std::uint8_t* a, const std::uint8_t* b) {
  int d = 0;
  for (int k = 0; k < 32; k += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + k, 8);
    std::memcpy(&y, b + k, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

void Frame::compute_bow(const Vocabulary& vocabulary) {
  if (!bow.empty()) return;
  bow = vocabulary.transform(descriptors, &features, kBowLevel);
}

void Frame::build_grid() {
  grid_cols_ = (width + kGridCell - 1) / kGridCell;
  grid_rows_ = (height + kGridCell - 1) / kGridCell;
  grid_.assign(static_cast<std::size_t>(grid_cols_ * grid_rows_), {});
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const int c = std::clamp(static_cast<int>(keypoints[i].pt.x) / kGridCell, 0, grid_cols_ - 1);
    const int r = std::clamp(static_cast<int>(keypoints[i].pt.y) / kGridCell, 0, grid_rows_ - 1);
    grid_[static_cast<std::size_t>(r * grid_cols_ + c)].push_back(static_cast<int>(i));
  }
  map_points.assign(keypoints.size(), nullptr);
  outliers.assign(keypoints.size(), false);
}

std::vector<int> Frame::features_in_area(double u, double v, double r, int min_level,
                                         int max_level) const {
  std::vector<int> out;
  features_in_area(u, v, r, min_level, max_level, &out);
  return out;
}

void Frame::features_in_area(double u, double v, double r, int min_level, int max_level,
                             std::vector<int>* found) const {
  std::vector<int>& out = *found;
  out.clear();
  if (grid_.empty()) return;
  const int c0 = std::max(0, static_cast<int>(std::floor((u - r) / kGridCell)));
  const int c1 = std::min(grid_cols_ - 1, static_cast<int>(std::floor((u + r) / kGridCell)));
  const int r0 = std::max(0, static_cast<int>(std::floor((v - r) / kGridCell)));
  const int r1 = std::min(grid_rows_ - 1, static_cast<int>(std::floor((v + r) / kGridCell)));
  const double r2 = r * r;
  for (int gr = r0; gr <= r1; ++gr) {
    for (int gc = c0; gc <= c1; ++gc) {
      for (const int i : grid_[static_cast<std::size_t>(gr * grid_cols_ + gc)]) {
        const cv::KeyPoint& kp = keypoints[static_cast<std::size_t>(i)];
        if (kp.octave < min_level || (max_level >= 0 && kp.octave > max_level)) continue;
        const double du = kp.pt.x - u, dv = kp.pt.y - v;
        if (du * du + dv * dv <= r2) out.push_back(i);
      }
    }
  }
  std::sort(out.begin(), out.end());
}

int Frame::tracked() const {
  int n = 0;
  for (std::size_t i = 0; i < map_points.size(); ++i) {
    if (map_points[i] != nullptr && !outliers[i] && !map_points[i]->bad()) ++n;
  }
  return n;
}

}  // namespace skyobs::slam
