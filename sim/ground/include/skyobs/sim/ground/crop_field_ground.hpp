// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <list>
#include <map>
#include <utility>
#include <vector>

#include "skyobs/sim/ground/ground_texture.hpp"

namespace skyobs::sim::ground {

/// Parameters of the procedural crop-field ground.
struct CropFieldConfig {
  std::uint64_t seed = 1;       // [-] mission-derived seed; same seed, same ground
  double m_per_px = 0.25;       // [m] texel size, thesis 3.5.1 (IGN 25 cm orthophotos)
  int tile_px = 512;            // [px] side of a generated tile, a power of two >= 64
  int max_cached_tiles = 48;    // [-] tiles kept in memory (least recently used dropped)
  double block_size = 700.0;    // [m] mean spacing of the road network (Voronoi sites)
  double parcel_size = 220.0;   // [m] mean spacing of the parcels inside the blocks
  double road_width = 6.0;      // [m]
  double hedge_fraction = 0.3;  // [-] share of the parcel borders lined with a hedge
  double tree_density = 4e-5;   // [1/m^2] isolated trees and bushes

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// A seeded, endless crop-field landscape (thesis 3.5.1 flew over IGN orthophotos of rural
/// plains: "numerous crop parcels, roads, sparse trees and bushes"), generated lazily
/// tile by tile so that a mission of several km costs only the tiles in view.
///
/// The landscape is a function of the world position alone, so tiles are seamless and
/// identical whatever the order they are generated in:
/// - roads along the edges of a Voronoi diagram of jittered sites (blocks of block_size);
/// - parcels: a finer Voronoi diagram cut by the roads; each parcel has a crop (ripe and
///   green cereals, maize, rapeseed, meadow, ploughed or bare soil), a row orientation and
///   period, and a colour of its own;
/// - hedges with trees on a share of the parcel borders, isolated trees and bushes with
///   their shadows, and multi-scale soil texture everywhere.
/// Each tile keeps its mip-map pyramid (2x2 box filter).
class CropFieldGround final : public GroundTexture {
 public:
  /// @throws std::invalid_argument if config is invalid.
  explicit CropFieldGround(const CropFieldConfig& config);

  double m_per_px() const override { return config_.m_per_px; }
  int max_level() const override { return max_level_; }
  void fill(int level, long col0, long row0, cv::Mat& out) override;

  /// Colour (BGR) of the ground at world point (x, y) [m], unfiltered: the texel (i, j) of
  /// level 0 is colour_at((i + 0.5) m, -(j + 0.5) m).
  cv::Vec3b colour_at(double x, double y) const;

  /// Number of tiles in memory now, and generated since construction.
  int cached_tiles() const { return static_cast<int>(cache_.size()); }
  long generated_tiles() const { return generated_; }

 private:
  struct Tile {
    std::vector<cv::Mat> levels;  // level L is tile_px >> L square
  };
  using Key = std::pair<long, long>;
  const Tile& tile(long tx, long ty);
  Tile generate(long tx, long ty) const;

  CropFieldConfig config_;
  int max_level_ = 0;
  std::list<Key> lru_;  // most recent first
  std::map<Key, std::pair<Tile, std::list<Key>::iterator>> cache_;
  long generated_ = 0;
};

}  // namespace skyobs::sim::ground
