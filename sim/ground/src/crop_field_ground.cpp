// SPDX-License-Identifier: MIT
#include "skyobs/sim/ground/crop_field_ground.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include "skyobs/math/constants.hpp"

namespace skyobs::sim::ground {
namespace {

using skyobs::math::kPi;
constexpr int kMaxLevel = 5;  // [-] coarsest mip level (tile_px / 32)

// Integer hash of a seed and up to three coordinates (splitmix64 rounds): the same inputs
// give the same bits on every platform.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t hash(std::uint64_t seed, long a, long b, std::uint64_t salt) {
  std::uint64_t h = mix(seed ^ salt);
  h = mix(h ^ static_cast<std::uint64_t>(a));
  return mix(h ^ static_cast<std::uint64_t>(b));
}
double unit(std::uint64_t h) {
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}
// The k-th uniform draw in [0, 1) of a hash chain.
double draw(std::uint64_t h, int k) {
  return unit(mix(h + static_cast<std::uint64_t>(k) * 0x632be59bd9b4e019ULL));
}

enum Salt : std::uint64_t {
  kRoadSites = 1,
  kParcelSites = 2,
  kParcel = 3,
  kHedge = 4,
  kTree = 5,
  kNoise = 6
};

double smooth(double t) {
  return t * t * (3.0 - 2.0 * t);
}

// Value noise in [0, 1) on a lattice of spacing `scale` [m], smoothstep-interpolated.
double value_noise(std::uint64_t seed, double x, double y, double scale, std::uint64_t salt) {
  const double gx = x / scale;
  const double gy = y / scale;
  const double fx = std::floor(gx);
  const double fy = std::floor(gy);
  const long ix = static_cast<long>(fx);
  const long iy = static_cast<long>(fy);
  const double tx = smooth(gx - fx);
  const double ty = smooth(gy - fy);
  const double a = unit(hash(seed, ix, iy, salt));
  const double b = unit(hash(seed, ix + 1, iy, salt));
  const double c = unit(hash(seed, ix, iy + 1, salt));
  const double d = unit(hash(seed, ix + 1, iy + 1, salt));
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// Jittered sites of a Voronoi diagram, one per square cell of side `size`, precomputed over
// a box so that the per-texel lookups do no hashing.
class SiteGrid {
 public:
  SiteGrid(std::uint64_t seed, std::uint64_t salt, double size, double x0, double y0, double x1,
           double y1)
      : size_(size) {
    i0_ = static_cast<long>(std::floor(x0 / size)) - 2;
    j0_ = static_cast<long>(std::floor(y0 / size)) - 2;
    ni_ = static_cast<long>(std::floor(x1 / size)) + 3 - i0_;
    nj_ = static_cast<long>(std::floor(y1 / size)) + 3 - j0_;
    for (long j = 0; j < nj_; ++j) {
      for (long i = 0; i < ni_; ++i) {
        const std::uint64_t h = hash(seed, i0_ + i, j0_ + j, salt);
        // Jitter in [0.15, 0.85] of the cell: the nearest two sites are in the 3x3 cells.
        sites_.push_back({(i0_ + i + 0.15 + 0.7 * draw(h, 0)) * size,
                          (j0_ + j + 0.15 + 0.7 * draw(h, 1)) * size, h});
      }
    }
  }

  struct Site {
    double x, y;
    std::uint64_t id;
  };
  struct Nearest {
    const Site* site;
    const Site* neighbour;  // across the closest cell edge
    double edge_distance;   // [m] to the edge of the Voronoi cell
  };

  // Voronoi cell of p: nearest site, and the distance to the cell's boundary, the least
  // distance to the bisectors with the other sites, (|p - s|^2 - |p - s1|^2) / (2 |s - s1|).
  Nearest locate(double x, double y) const {
    const long ci = static_cast<long>(std::floor(x / size_)) - i0_;
    const long cj = static_cast<long>(std::floor(y / size_)) - j0_;
    const Site* cand[9];
    double d2[9];
    int best = 0;
    int n = 0;
    for (long dj = -1; dj <= 1; ++dj) {
      for (long di = -1; di <= 1; ++di) {
        const Site& s = sites_[(cj + dj) * ni_ + (ci + di)];
        cand[n] = &s;
        d2[n] = (s.x - x) * (s.x - x) + (s.y - y) * (s.y - y);
        if (d2[n] < d2[best]) best = n;
        ++n;
      }
    }
    Nearest out{cand[best], cand[best], 1e300};
    for (int k = 0; k < 9; ++k) {
      if (k == best) continue;
      const double dx = cand[k]->x - cand[best]->x;
      const double dy = cand[k]->y - cand[best]->y;
      const double e = (d2[k] - d2[best]) / (2.0 * std::sqrt(dx * dx + dy * dy));
      if (e < out.edge_distance) {
        out.edge_distance = e;
        out.neighbour = cand[k];
      }
    }
    return out;
  }

 private:
  double size_;
  long i0_ = 0, j0_ = 0, ni_ = 0, nj_ = 0;
  std::vector<Site> sites_;
};

struct Rgb {
  double b, g, r;
};
Rgb lerp(const Rgb& a, const Rgb& c, double t) {
  return {a.b + (c.b - a.b) * t, a.g + (c.g - a.g) * t, a.r + (c.r - a.r) * t};
}
Rgb scale(const Rgb& a, double k) {
  return {a.b * k, a.g * k, a.r * k};
}

// Crops of the rural plains of thesis 3.5.1: (plant colour, soil between rows, row contrast).
struct Crop {
  Rgb plant;
  Rgb soil;
  double row_contrast;  // [-] 0: no visible rows, 1: rows of bare soil
};
const Crop kCrops[] = {
    {{95, 170, 205}, {80, 125, 160}, 0.25},   // ripe cereal, harvest swaths
    {{70, 145, 95}, {70, 110, 140}, 0.30},    // green cereal
    {{55, 125, 70}, {65, 100, 135}, 0.65},    // maize rows over soil
    {{45, 195, 225}, {60, 150, 120}, 0.15},   // rapeseed in flower
    {{75, 150, 105}, {75, 130, 110}, 0.05},   // meadow
    {{55, 85, 120}, {35, 55, 80}, 0.80},      // ploughed, furrows
    {{105, 140, 170}, {90, 120, 150}, 0.20},  // bare light soil, harrowed
};
constexpr int kNumCrops = sizeof(kCrops) / sizeof(kCrops[0]);

// Everything of the landscape over one box of the world.
class Landscape {
 public:
  Landscape(const CropFieldConfig& c, double x0, double y0, double x1, double y1)
      : c_(c),
        roads_(c.seed, kRoadSites, c.block_size, x0, y0, x1, y1),
        parcels_(c.seed, kParcelSites, c.parcel_size, x0, y0, x1, y1) {}

  cv::Vec3b colour(double x, double y) const {
    const std::uint64_t seed = c_.seed;
    const SiteGrid::Nearest block = roads_.locate(x, y);
    const SiteGrid::Nearest parcel = parcels_.locate(x, y);
    // Soil and plant texture shared by everything: clods (0.7 m), patches (3 m, 12 m, 50 m).
    const double n0 = value_noise(seed, x, y, 0.7, kNoise);
    const double n1 = value_noise(seed, x, y, 3.0, kNoise + 10);
    const double n2 = value_noise(seed, x, y, 12.0, kNoise + 20);
    const double n3 = value_noise(seed, x, y, 50.0, kNoise + 30);
    const double texture = 0.40 * n0 + 0.30 * n1 + 0.20 * n2 + 0.10 * n3;  // in [0, 1)
    // Stones, tufts and weeds: one candidate spot per 1.5 m cell, dark or bright. They give
    // the corners a feature detector finds on real orthophotos of fields.
    constexpr double kSpotCell = 1.5;  // [m]
    const long si = static_cast<long>(std::floor(x / kSpotCell));
    const long sj = static_cast<long>(std::floor(y / kSpotCell));
    const std::uint64_t sh = hash(seed, si, sj, kNoise + 40);
    double spot = 1.0;
    if (draw(sh, 0) < 0.45) {
      // Centre in [0.3, 0.7] of the cell, radius <= 0.45 m: inside its own cell.
      const double dx = x - (si + 0.3 + 0.4 * draw(sh, 1)) * kSpotCell;
      const double dy = y - (sj + 0.3 + 0.4 * draw(sh, 2)) * kSpotCell;
      const double r = 0.2 + 0.25 * draw(sh, 3);
      if (dx * dx + dy * dy < r * r)
        spot = draw(sh, 4) < 0.6 ? 0.55 + 0.2 * draw(sh, 5) : 1.25 + 0.2 * draw(sh, 5);
    }
    const double grain = spot * (0.55 + 0.9 * (0.55 * n0 + 0.3 * n1 + 0.15 * n2));

    Rgb out;
    const double half_road = 0.5 * c_.road_width;
    if (block.edge_distance < half_road + 1.5) {
      if (block.edge_distance < half_road) {  // asphalt with a pale centre line
        const double k = 0.85 + 0.3 * texture;
        out = scale(Rgb{105, 105, 108}, k);
        if (block.edge_distance < 0.12) out = Rgb{200, 205, 205};
      } else {  // grass verge
        out = scale(Rgb{80, 140, 110}, 0.8 + 0.4 * texture);
      }
      return to_bgr(out);
    }

    // The parcel is the (block, parcel site) pair: a parcel cut by a road has two crops.
    const std::uint64_t pid = mix(block.site->id ^ (parcel.site->id * 0x9e3779b97f4a7c15ULL));
    const std::uint64_t ph = mix(pid ^ kParcel);
    const Crop& crop = kCrops[static_cast<int>(draw(ph, 0) * kNumCrops) % kNumCrops];
    const double angle = draw(ph, 1) * kPi;
    const double period = 1.5 + 4.5 * draw(ph, 2);  // [m] row / swath period
    const double tram = 16.0 + 10.0 * draw(ph, 3);  // [m] tramline spacing
    const double tint = 0.85 + 0.3 * draw(ph, 4);
    const double across = -x * std::sin(angle) + y * std::cos(angle);
    const double rows = 0.5 + 0.5 * std::cos(2.0 * kPi * across / period);
    const double cover = 1.0 - crop.row_contrast * rows * (0.7 + 0.3 * n1);
    out = lerp(crop.soil, crop.plant, std::clamp(cover, 0.0, 1.0));
    out = scale(out, tint * (0.85 + 0.3 * n3) * grain);
    const double t = std::fmod(std::abs(across), tram);
    if (crop.row_contrast > 0.1 && t < 0.5) out = lerp(out, crop.soil, 0.6);  // tramline

    // Borders between parcels: a hedge with its trees, or a narrow grass strip.
    const double e = parcel.edge_distance;
    const std::uint64_t a = parcel.site->id;
    const std::uint64_t b = parcel.neighbour->id;
    const bool hedged = unit(mix((a ^ b) + kHedge)) < c_.hedge_fraction;
    if (hedged) {
      const double bush = value_noise(seed, x, y, 4.0, kHedge);
      const double width = 1.0 + 3.0 * bush * bush;  // [m] half width: bushes and trees
      if (e < width) {
        out = scale(Rgb{40, 85, 45}, 0.7 + 0.6 * n0 * (0.5 + 0.5 * n1));
        return to_bgr(out);
      }
      if (e < width + 1.5) out = scale(out, 0.55);  // shadow at the foot of the hedge
    } else if (e < 0.6) {
      out = scale(Rgb{85, 150, 120}, 0.8 + 0.4 * texture);
    }

    // Isolated trees and bushes, one candidate per 25 m cell, each with its shadow cast
    // toward north-west.
    constexpr double kTreeCell = 25.0;  // [m]
    const long ti = static_cast<long>(std::floor(x / kTreeCell));
    const long tj = static_cast<long>(std::floor(y / kTreeCell));
    const std::uint64_t th = hash(seed, ti, tj, kTree);
    if (draw(th, 0) < c_.tree_density * kTreeCell * kTreeCell) {
      // Centre in [0.3, 0.7] of the cell, radius <= 5 m, shadow offset < 3 m: the tree and
      // its shadow stay inside their cell, so no neighbour cell needs looking at.
      const double cx = (ti + 0.3 + 0.4 * draw(th, 1)) * kTreeCell;
      const double cy = (tj + 0.3 + 0.4 * draw(th, 2)) * kTreeCell;
      const double r = 1.5 + 3.5 * draw(th, 3);
      const double dx = x - cx;
      const double dy = y - cy;
      const double ragged = r * (0.85 + 0.3 * n0);
      if (dx * dx + dy * dy < ragged * ragged) {
        const double lit = 0.6 + 0.5 * (1.0 - std::sqrt(dx * dx + dy * dy) / (ragged + 1e-9)) +
                           0.2 * (dx - dy) / r;
        return to_bgr(scale(Rgb{35, 90, 50}, std::clamp(lit, 0.4, 1.3) * (0.8 + 0.4 * n1)));
      }
      const double sx = dx + 0.5 * r;
      const double sy = dy - 0.5 * r;
      if (sx * sx + sy * sy < ragged * ragged) out = scale(out, 0.5);
    }
    return to_bgr(out);
  }

 private:
  static cv::Vec3b to_bgr(const Rgb& c) {
    return {cv::saturate_cast<unsigned char>(c.b), cv::saturate_cast<unsigned char>(c.g),
            cv::saturate_cast<unsigned char>(c.r)};
  }

  const CropFieldConfig& c_;
  SiteGrid roads_;
  SiteGrid parcels_;
};

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("CropFieldConfig: " + what);
}

}  // namespace

void CropFieldConfig::validate() const {
  require(m_per_px > 0.0 && std::isfinite(m_per_px),
          "m_per_px " + std::to_string(m_per_px) + " must be > 0");
  require(tile_px >= 64 && (tile_px & (tile_px - 1)) == 0,
          "tile_px " + std::to_string(tile_px) + " must be a power of two >= 64");
  require(max_cached_tiles >= 4,
          "max_cached_tiles " + std::to_string(max_cached_tiles) + " must be >= 4");
  require(block_size > 4.0 * road_width && parcel_size > 10.0,
          "block_size " + std::to_string(block_size) +
              " m must exceed 4 road widths and parcel_size " + std::to_string(parcel_size) +
              " m must exceed 10 m");
  require(road_width > 0.0, "road_width " + std::to_string(road_width) + " m must be > 0");
  require(hedge_fraction >= 0.0 && hedge_fraction <= 1.0,
          "hedge_fraction " + std::to_string(hedge_fraction) + " must be in [0, 1]");
  require(tree_density >= 0.0 && tree_density * 625.0 <= 1.0,
          "tree_density " + std::to_string(tree_density) + " /m^2 must be in [0, 1/625]");
}

CropFieldGround::CropFieldGround(const CropFieldConfig& config) : config_(config) {
  config_.validate();
  max_level_ = kMaxLevel;
}

cv::Vec3b CropFieldGround::colour_at(double x, double y) const {
  const Landscape land(config_, x - 1.0, y - 1.0, x + 1.0, y + 1.0);
  return land.colour(x, y);
}

CropFieldGround::Tile CropFieldGround::generate(long tx, long ty) const {
  const int n = config_.tile_px;
  const double m = config_.m_per_px;
  // Tile (tx, ty) holds level-0 texels cols [tx n, (tx + 1) n), rows [ty n, (ty + 1) n).
  const double x0 = static_cast<double>(tx) * n * m;
  const double y1 = -static_cast<double>(ty) * n * m;
  const Landscape land(config_, x0, y1 - n * m, x0 + n * m, y1);
  Tile tile;
  cv::Mat level0(n, n, CV_8UC3);
  for (int row = 0; row < n; ++row) {
    cv::Vec3b* out = level0.ptr<cv::Vec3b>(row);
    const double y = y1 - (row + 0.5) * m;
    for (int col = 0; col < n; ++col) out[col] = land.colour(x0 + (col + 0.5) * m, y);
  }
  tile.levels.push_back(level0);
  for (int l = 1; l <= max_level_; ++l) {
    cv::Mat next;
    // INTER_AREA at exactly one half is the 2x2 box mean of the class contract.
    cv::resize(tile.levels.back(), next, cv::Size(n >> l, n >> l), 0.0, 0.0, cv::INTER_AREA);
    tile.levels.push_back(next);
  }
  return tile;
}

const CropFieldGround::Tile& CropFieldGround::tile(long tx, long ty) {
  const Key key{tx, ty};
  auto it = cache_.find(key);
  if (it != cache_.end()) {
    lru_.splice(lru_.begin(), lru_, it->second.second);
    return it->second.first;
  }
  while (static_cast<int>(cache_.size()) >= config_.max_cached_tiles) {
    cache_.erase(lru_.back());
    lru_.pop_back();
  }
  lru_.push_front(key);
  ++generated_;
  return cache_.emplace(key, std::make_pair(generate(tx, ty), lru_.begin())).first->second.first;
}

void CropFieldGround::fill(int level, long col0, long row0, cv::Mat& out) {
  if (level < 0 || level > max_level_) {
    throw std::invalid_argument("CropFieldGround::fill: level " + std::to_string(level) +
                                " outside [0, " + std::to_string(max_level_) + "]");
  }
  if (out.type() != CV_8UC3)
    throw std::invalid_argument("CropFieldGround::fill: out must be CV_8UC3");
  const long n = config_.tile_px >> level;
  const auto floor_div = [](long a, long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  for (long row = row0; row < row0 + out.rows;) {
    const long ty = floor_div(row, n);
    const long rows_here = std::min(row0 + out.rows, (ty + 1) * n) - row;
    for (long col = col0; col < col0 + out.cols;) {
      const long tx = floor_div(col, n);
      const long cols_here = std::min(col0 + out.cols, (tx + 1) * n) - col;
      const cv::Mat& src = tile(tx, ty).levels[level];
      src(cv::Rect(static_cast<int>(col - tx * n), static_cast<int>(row - ty * n),
                   static_cast<int>(cols_here), static_cast<int>(rows_here)))
          .copyTo(out(cv::Rect(static_cast<int>(col - col0), static_cast<int>(row - row0),
                               static_cast<int>(cols_here), static_cast<int>(rows_here))));
      col += cols_here;
    }
    row += rows_here;
  }
}

}  // namespace skyobs::sim::ground
