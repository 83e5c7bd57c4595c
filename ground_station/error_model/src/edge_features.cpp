// SPDX-License-Identifier: MIT
#include "skyobs/error_model/edge_features.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include "skyobs/math/constants.hpp"

namespace skyobs::error_model {
namespace {

using skyobs::math::kPi;

// Signed area (positive when counter-clockwise), shoelace formula.
double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double twice = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    const Eigen::Vector2d& a = p[k];
    const Eigen::Vector2d& b = p[(k + 1) % p.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

Eigen::VectorXd EdgeFeatures::to_vector() const {
  Eigen::VectorXd x(kSize);
  int k = 0;
  x(k++) = std::log1p(static_cast<double>(num_covisible));
  for (const auto* h : {&parallax, &distance, &other_observations, &saliency}) {
    for (double v : *h) x(k++) = v;
  }
  x(k++) = overlap_area / kAreaScale;
  x(k++) = relative_rotation_deg / 180.0;
  x(k++) = tilt_deg / 90.0;
  return x;
}

int bin_index(const std::array<double, EdgeFeatures::kBins>& edges, double value) {
  if (!std::isfinite(value) || value < edges[0]) {
    throw std::invalid_argument("bin_index: value " + std::to_string(value) +
                                " expected finite and >= " + std::to_string(edges[0]));
  }
  int b = 0;
  while (b + 1 < EdgeFeatures::kBins && value >= edges[static_cast<size_t>(b + 1)]) ++b;
  return b;
}

std::vector<Eigen::Vector2d> ground_footprint(const Eigen::Isometry3d& X_WC,
                                              const CameraIntrinsics& in) {
  const Eigen::Vector3d p_WC = X_WC.translation();
  if (!(p_WC.z() > 0.0)) {
    throw std::invalid_argument("ground_footprint: camera height " + std::to_string(p_WC.z()) +
                                " m, expected above the ground z = 0");
  }
  const double w = static_cast<double>(in.width);
  const double h = static_cast<double>(in.height);
  // Corners in image order (0,0), (w,0), (w,h), (0,h).
  const std::array<Eigen::Vector2d, 4> corners{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(w, 0.0),
                                               Eigen::Vector2d(w, h), Eigen::Vector2d(0.0, h)};
  std::vector<Eigen::Vector2d> footprint;
  for (size_t c = 0; c < corners.size(); ++c) {
    const Eigen::Vector3d ray_C((corners[c].x() - in.cx) / in.fx, (corners[c].y() - in.cy) / in.fy,
                                1.0);
    const Eigen::Vector3d ray_W = X_WC.linear() * ray_C;
    if (!(ray_W.z() < 0.0)) {
      throw std::invalid_argument("ground_footprint: the ray of image corner " + std::to_string(c) +
                                  " points at or above the horizon " + "(ray z = " +
                                  std::to_string(ray_W.z()) + "), expected a camera looking down");
    }
    const double s = -p_WC.z() / ray_W.z();
    footprint.emplace_back(p_WC.x() + s * ray_W.x(), p_WC.y() + s * ray_W.y());
  }
  if (signed_area(footprint) < 0.0) std::swap(footprint[1], footprint[3]);
  return footprint;
}

double convex_intersection_area(const std::vector<Eigen::Vector2d>& a,
                                const std::vector<Eigen::Vector2d>& b) {
  // Sutherland-Hodgman: clip a by each edge of b (both convex, counter-clockwise).
  std::vector<Eigen::Vector2d> clipped = a;
  for (size_t k = 0; k < b.size() && !clipped.empty(); ++k) {
    const Eigen::Vector2d& p = b[k];
    const Eigen::Vector2d edge = b[(k + 1) % b.size()] - p;
    std::vector<Eigen::Vector2d> input;
    input.swap(clipped);
    for (size_t m = 0; m < input.size(); ++m) {
      const Eigen::Vector2d& cur = input[m];
      const Eigen::Vector2d& nxt = input[(m + 1) % input.size()];
      const double s_cur = cross(edge, cur - p);  // >= 0: inside (left of the edge)
      const double s_nxt = cross(edge, nxt - p);
      if (s_cur >= 0.0) clipped.push_back(cur);
      if ((s_cur >= 0.0) != (s_nxt >= 0.0)) {
        const double t = s_cur / (s_cur - s_nxt);
        clipped.push_back(cur + t * (nxt - cur));
      }
    }
  }
  return clipped.size() < 3 ? 0.0 : std::abs(signed_area(clipped));
}

EdgeFeatures compute_edge_features(const EdgeRawData& raw) {
  const CameraIntrinsics& in = raw.intrinsics;
  if (!(in.fx > 0.0) || !(in.fy > 0.0) || in.width <= 0 || in.height <= 0) {
    throw std::invalid_argument("compute_edge_features: intrinsics fx " + std::to_string(in.fx) +
                                ", fy " + std::to_string(in.fy) + ", size " +
                                std::to_string(in.width) + " x " + std::to_string(in.height) +
                                ", expected positive values");
  }
  EdgeFeatures f;
  f.num_covisible = static_cast<int>(raw.landmarks.size());
  const Eigen::Vector3d p_WCi = raw.X_WCi.translation();
  const Eigen::Vector3d p_WCj = raw.X_WCj.translation();
  for (size_t m = 0; m < raw.landmarks.size(); ++m) {
    const CovisibleLandmark& lm = raw.landmarks[m];
    if (lm.num_observations < 2) {
      throw std::invalid_argument("compute_edge_features: landmark " + std::to_string(m) + " has " +
                                  std::to_string(lm.num_observations) +
                                  " observations, expected >= 2 (it is covisible)");
    }
    if (!(lm.saliency >= 0.0)) {
      throw std::invalid_argument("compute_edge_features: landmark " + std::to_string(m) +
                                  " saliency " + std::to_string(lm.saliency) +
                                  ", expected an idf >= 0");
    }
    const Eigen::Vector3d ri = lm.p_WL - p_WCi;
    const Eigen::Vector3d rj = lm.p_WL - p_WCj;
    const double di = ri.norm();
    const double dj = rj.norm();
    if (!(di > 0.0) || !(dj > 0.0)) {
      throw std::invalid_argument("compute_edge_features: landmark " + std::to_string(m) +
                                  " lies at a camera centre");
    }
    // atan2(|a x b|, a . b) keeps small parallaxes accurate (acos loses them).
    const double parallax_deg = std::atan2(ri.cross(rj).norm(), ri.dot(rj)) * 180.0 / kPi;
    f.parallax[static_cast<size_t>(bin_index(EdgeFeatures::kParallaxEdgesDeg, parallax_deg))] +=
        1.0;
    f.distance[static_cast<size_t>(bin_index(EdgeFeatures::kDistanceEdges, 0.5 * (di + dj)))] +=
        1.0;
    f.other_observations[static_cast<size_t>(bin_index(
        EdgeFeatures::kOtherObservationEdges, static_cast<double>(lm.num_observations - 2)))] +=
        1.0;
    f.saliency[static_cast<size_t>(bin_index(EdgeFeatures::kSaliencyEdges, lm.saliency))] += 1.0;
  }
  if (f.num_covisible > 0) {
    const double inv = 1.0 / f.num_covisible;
    for (auto* h : {&f.parallax, &f.distance, &f.other_observations, &f.saliency}) {
      for (double& v : *h) v *= inv;
    }
  }
  f.overlap_area =
      convex_intersection_area(ground_footprint(raw.X_WCi, in), ground_footprint(raw.X_WCj, in));
  const Eigen::AngleAxisd R_CiCj(raw.X_WCi.linear().transpose() * raw.X_WCj.linear());
  f.relative_rotation_deg = std::abs(R_CiCj.angle()) * 180.0 / kPi;
  // The optical axis is C's z; its angle off W's -z (down), from |a x b| and a . b as above.
  auto tilt = [](const Eigen::Isometry3d& X_WC) {
    const Eigen::Vector3d axis = X_WC.linear().col(2);
    const Eigen::Vector3d down(0.0, 0.0, -1.0);
    return std::atan2(axis.cross(down).norm(), axis.dot(down)) * 180.0 / kPi;
  };
  f.tilt_deg = 0.5 * (tilt(raw.X_WCi) + tilt(raw.X_WCj));
  return f;
}

}  // namespace skyobs::error_model
