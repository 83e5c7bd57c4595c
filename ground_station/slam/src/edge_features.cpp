// SPDX-License-Identifier: MIT
#include "skyobs/slam/edge_features.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyobs/slam/geometry.hpp"

namespace skyobs::slam {
namespace {

void add(std::array<int, EdgeFeatureRanges::kBins>* hist, double value, double max) {
  const int bin =
      value <= 0.0 ? 0 : static_cast<int>(std::floor(value / max * EdgeFeatureRanges::kBins));
  ++(*hist)[static_cast<std::size_t>(std::clamp(bin, 0, EdgeFeatureRanges::kBins - 1))];
}

}  // namespace

void EdgeFeatureRanges::validate() const {
  auto check = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("EdgeFeatureRanges: ") + name + " " +
                                  std::to_string(v) + ", expected > 0");
    }
  };
  check(parallax_max, "parallax_max");
  check(distance_max, "distance_max");
  check(observations_max, "observations_max");
  check(saliency_max, "saliency_max");
}

std::vector<CovisibilityEdgeFeatures> covisibility_edge_features(const Map& map,
                                                                 const Vocabulary& vocabulary,
                                                                 const EdgeFeatureRanges& ranges) {
  ranges.validate();
  std::vector<CovisibilityEdgeFeatures> out;
  for (const Map::Edge& e : map.covisibility_edges()) {
    CovisibilityEdgeFeatures f;
    f.i = e.i;
    f.j = e.j;
    f.weight = e.weight;
    const KeyFrame* ki = map.keyframe(e.i);
    const Eigen::Vector3d ci = ki->X_MC().translation();
    const Eigen::Vector3d cj = map.keyframe(e.j)->X_MC().translation();
    for (const MapPoint* mp : ki->frame().map_points) {
      if (mp == nullptr || mp->bad() || mp->observations().count(e.j) == 0) continue;
      const Eigen::Vector3d& p = mp->p_M();
      add(&f.parallax, parallax(p, ci, cj), ranges.parallax_max);
      add(&f.distance, 0.5 * ((p - ci).norm() + (p - cj).norm()), ranges.distance_max);
      add(&f.observations, mp->num_observations() - 2, ranges.observations_max);
      add(&f.saliency, vocabulary.saliency(mp->descriptor().data()), ranges.saliency_max);
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace skyobs::slam
