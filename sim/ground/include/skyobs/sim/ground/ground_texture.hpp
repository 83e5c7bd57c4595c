// SPDX-License-Identifier: MIT
#pragma once

#include <opencv2/core.hpp>

namespace skyobs::sim::ground {

/// The image of the ground plane z = 0 of the world, as texels of a mip-map pyramid.
///
/// Texel grid of level L (texel size m_L = m_per_px * 2^L): texel (col i, row j) covers
///   x in [i m_L, (i + 1) m_L),  y in (-(j + 1) m_L, -j m_L]
/// so the row index grows southward, as in a north-up map, and texel (i, j) of level L+1
/// is the mean of texels (2i..2i+1, 2j..2j+1) of level L.
class GroundTexture {
 public:
  virtual ~GroundTexture() = default;

  /// [m] side of a level-0 texel on the ground.
  virtual double m_per_px() const = 0;
  /// Highest mip level available (level 0 is the full resolution).
  virtual int max_level() const = 0;
  /// Fills `out` (CV_8UC3, BGR, allocated by the caller with the region's size) with the
  /// texels of `level` whose top-left texel is (col0, row0).
  /// @throws std::invalid_argument if level is outside [0, max_level()] or out is not CV_8UC3.
  virtual void fill(int level, long col0, long row0, cv::Mat& out) = 0;
};

}  // namespace skyobs::sim::ground
