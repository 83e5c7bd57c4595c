// SPDX-License-Identifier: MIT
#include "skyobs/slam/matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_set>

#include "skyobs/slam/map_point.hpp"

namespace skyobs::slam::matcher {
namespace {
constexpr int kNone = std::numeric_limits<int>::max();

// Where mp appears in a camera posed at X_CM (centre p_MC): its pixel and its distance, if it
// is in front, inside the image and seen within 60 deg of its mean viewing direction (ORB-SLAM).
struct Projection {
  Eigen::Vector2d uv;
  double distance;
};
std::optional<Projection> project_visible(const MapPoint& mp, const Eigen::Isometry3d& X_CM,
                                          const Eigen::Vector3d& p_MC, const PinholeCamera& cam) {
  const Eigen::Vector3d p_C = X_CM * mp.p_M();
  if (p_C.z() <= 0.0) return std::nullopt;
  const Eigen::Vector2d uv = cam.project(p_C);
  if (!cam.in_image(uv)) return std::nullopt;
  const Eigen::Vector3d ray = mp.p_M() - p_MC;
  const double distance = ray.norm();
  if (mp.normal().squaredNorm() > 0.0 && ray.dot(mp.normal()) < 0.5 * distance) return std::nullopt;
  return Projection{uv, distance};
}
}  // namespace

int search_for_initialization(const Frame& f1, const Frame& f2, double window, double ratio,
                              std::vector<Eigen::Vector2d>* prev_matched,
                              std::vector<int>* matches12) {
  matches12->assign(f1.size(), -1);
  std::vector<int> matches21(f2.size(), -1);
  std::vector<int> dist21(f2.size(), kNone);
  int n = 0;
  for (std::size_t i = 0; i < f1.size(); ++i) {
    const int level = f1.level(i);
    if (level > 1) continue;  // finest levels only, as ORB-SLAM (it uses level 0)
    const Eigen::Vector2d& p = (*prev_matched)[i];
    int best = kNone, second = kNone, best_j = -1;
    for (const int j : f2.features_in_area(p.x(), p.y(), window, 0, 1)) {
      const int d = hamming(f1.descriptor(i), f2.descriptor(static_cast<std::size_t>(j)));
      if (d >= dist21[static_cast<std::size_t>(j)]) continue;
      if (d < best) {
        second = best;
        best = d;
        best_j = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_j < 0 || best > kThLow) continue;
    if (second != kNone && best >= ratio * second) continue;
    const std::size_t j = static_cast<std::size_t>(best_j);
    if (matches21[j] >= 0) {
      (*matches12)[static_cast<std::size_t>(matches21[j])] = -1;
      --n;
    }
    (*matches12)[i] = best_j;
    matches21[j] = static_cast<int>(i);
    dist21[j] = best;
    ++n;
  }
  for (std::size_t i = 0; i < f1.size(); ++i) {
    if ((*matches12)[i] >= 0)
      (*prev_matched)[i] = f2.pixel(static_cast<std::size_t>((*matches12)[i]));
  }
  return n;
}

namespace {

// ORB-SLAM's rotation consistency: the keypoint angle changes of true matches agree, so
// only the matches in the three most populated 12-degree bins of the change are kept.
constexpr int kHistogramBins = 30;

void keep_consistent_rotations(Frame* f, const std::vector<std::pair<int, float>>& matches) {
  std::vector<std::vector<int>> bins(kHistogramBins);
  for (const auto& [i, delta] : matches) {
    float d = delta;
    while (d < 0.0f) d += 360.0f;
    while (d >= 360.0f) d -= 360.0f;
    const int b = std::min(kHistogramBins - 1, static_cast<int>(d * kHistogramBins / 360.0f));
    bins[static_cast<std::size_t>(b)].push_back(i);
  }
  std::vector<std::size_t> order(kHistogramBins);
  for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return bins[a].size() > bins[b].size(); });
  const std::size_t top = bins[order[0]].size();
  std::vector<bool> keep(kHistogramBins, false);
  for (int k = 0; k < 3; ++k) {
    // A bin much smaller than the first is noise (ORB-SLAM: below a tenth of it).
    if (k == 0 || bins[order[static_cast<std::size_t>(k)]].size() * 10 >= top)
      keep[order[static_cast<std::size_t>(k)]] = true;
  }
  for (std::size_t b = 0; b < bins.size(); ++b) {
    if (keep[b]) continue;
    for (const int i : bins[b]) f->map_points[static_cast<std::size_t>(i)] = nullptr;
  }
}

}  // namespace

int search_from_last_frame(Frame* f, const Frame& last, const PinholeCamera& cam, double radius) {
  std::vector<int> best_dist(f->size(), kNone);
  std::vector<std::pair<int, float>> matches;  // (keypoint in f, angle change)
  std::vector<int> source(f->size(), -1);
  std::vector<int> area;  // reused by every point's search
  for (std::size_t k = 0; k < last.size(); ++k) {
    MapPoint* mp = last.map_points[k];
    if (mp == nullptr || mp->bad() || last.outliers[k]) continue;
    const Eigen::Vector3d p_C = f->X_CM * mp->p_M();
    if (p_C.z() <= 0.0) continue;
    const Eigen::Vector2d uv = cam.project(p_C);
    if (!cam.in_image(uv)) continue;
    const int level = last.level(k);
    const double r = radius * last.level_scale[static_cast<std::size_t>(level)];
    int best = kNone, best_i = -1;
    f->features_in_area(uv.x(), uv.y(), r, std::max(0, level - 1), level + 1, &area);
    for (const int i : area) {
      const int d = hamming(mp->descriptor().data(), f->descriptor(static_cast<std::size_t>(i)));
      if (d < best) {
        best = d;
        best_i = i;
      }
    }
    if (best_i < 0 || best > kThHigh) continue;
    const std::size_t b = static_cast<std::size_t>(best_i);
    if (best >= best_dist[b]) continue;  // the keypoint keeps its closest point
    best_dist[b] = best;
    f->map_points[b] = mp;
    f->outliers[b] = false;
    source[b] = static_cast<int>(k);
  }
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (source[i] >= 0)
      matches.emplace_back(
          static_cast<int>(i),
          last.keypoints[static_cast<std::size_t>(source[i])].angle - f->keypoints[i].angle);
  }
  keep_consistent_rotations(f, matches);
  int n = 0;
  for (const MapPoint* mp : f->map_points) n += mp != nullptr ? 1 : 0;
  return n;
}

int search_by_projection(Frame* f, const std::vector<MapPoint*>& points, const PinholeCamera& cam,
                         double radius, double ratio, std::vector<MapPoint*>* visible) {
  std::unordered_set<const MapPoint*> already;  // membership only: no order depends on it
  for (const MapPoint* mp : f->map_points) {
    if (mp != nullptr) already.insert(mp);
  }
  const Eigen::Vector3d p_MC = f->X_MC().translation();
  const int num_levels = static_cast<int>(f->level_scale.size());
  const double scale_factor = num_levels > 1 ? f->level_scale[1] : 1.2;
  int n = 0;
  std::vector<int> area;  // reused by every point's search
  for (MapPoint* mp : points) {
    if (mp->bad() || already.count(mp) != 0) continue;
    const auto seen = project_visible(*mp, f->X_CM, p_MC, cam);
    if (!seen) continue;
    const Eigen::Vector2d& uv = seen->uv;
    const double distance = seen->distance;
    if (visible != nullptr) visible->push_back(mp);
    const int level = mp->predict_level(distance, scale_factor, num_levels);
    const double r = radius * f->level_scale[static_cast<std::size_t>(level)];
    int best = kNone, second = kNone, best_i = -1, best_level = -1, second_level = -1;
    f->features_in_area(uv.x(), uv.y(), r, std::max(0, level - 1), level, &area);
    for (const int i : area) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (f->map_points[k] != nullptr) continue;
      const int d = hamming(mp->descriptor().data(), f->descriptor(k));
      if (d < best) {
        second = best;
        second_level = best_level;
        best = d;
        best_i = i;
        best_level = f->level(k);
      } else if (d < second) {
        second = d;
        second_level = f->level(k);
      }
    }
    if (best_i < 0 || best > kThHigh) continue;
    // Ratio test between candidates of the same level only (ORB-SLAM).
    if (second != kNone && best_level == second_level && best >= ratio * second) continue;
    f->map_points[static_cast<std::size_t>(best_i)] = mp;
    f->outliers[static_cast<std::size_t>(best_i)] = false;
    already.insert(mp);
    ++n;
  }
  return n;
}

std::vector<std::pair<int, MapPoint*>> search_for_fusion(const KeyFrame& kf,
                                                         const std::vector<MapPoint*>& points,
                                                         const PinholeCamera& cam, double radius) {
  constexpr double kChi2Dof2 = 5.991;  // [-] chi2 95 %, 2 dof
  const Frame& f = kf.frame();
  const Eigen::Vector3d p_MC = kf.X_MC().translation();
  const int num_levels = static_cast<int>(f.level_scale.size());
  const double scale_factor = num_levels > 1 ? f.level_scale[1] : 1.2;
  std::vector<std::pair<int, MapPoint*>> out;
  std::vector<int> area;  // reused by every point's search
  for (MapPoint* mp : points) {
    if (mp->bad() || mp->observations().count(kf.id()) != 0) continue;
    const auto seen = project_visible(*mp, f.X_CM, p_MC, cam);
    if (!seen) continue;
    const Eigen::Vector2d& uv = seen->uv;
    const double distance = seen->distance;
    const int level = mp->predict_level(distance, scale_factor, num_levels);
    const double r = radius * f.level_scale[static_cast<std::size_t>(level)];
    f.features_in_area(uv.x(), uv.y(), r, std::max(0, level - 1), level, &area);
    int best = kNone, best_i = -1;
    for (const int i : area) {
      const std::size_t k = static_cast<std::size_t>(i);
      if ((uv - f.pixel(k)).squaredNorm() > kChi2Dof2 * f.sigma2(k)) continue;
      const int d = hamming(mp->descriptor().data(), f.descriptor(k));
      if (d < best) {
        best = d;
        best_i = i;
      }
    }
    if (best_i >= 0 && best <= kThLow) out.emplace_back(best_i, mp);
  }
  return out;
}

std::vector<std::pair<int, int>> search_for_triangulation(const KeyFrame& k1, const KeyFrame& k2,
                                                          const PinholeCamera& cam,
                                                          double min_depth, double max_depth) {
  const Frame& f1 = k1.frame();
  const Frame& f2 = k2.frame();
  const Eigen::Isometry3d X_C2C1 = k2.X_CM() * k1.X_MC();
  std::vector<int> match1(f1.size(), -1), dist1(f1.size(), kNone);
  std::vector<int> match2(f2.size(), -1), dist2(f2.size(), kNone);
  for (std::size_t i = 0; i < f1.size(); ++i) {
    if (f1.map_points[i] != nullptr) continue;
    const Eigen::Vector3d ray = cam.unproject(f1.pixel(i));
    const Eigen::Vector3d a_C2 = X_C2C1 * (min_depth * ray);
    const Eigen::Vector3d b_C2 = X_C2C1 * (max_depth * ray);
    if (a_C2.z() <= 0.0 || b_C2.z() <= 0.0) continue;
    const Eigen::Vector2d a = cam.project(a_C2), b = cam.project(b_C2);
    const Eigen::Vector2d mid = 0.5 * (a + b);
    const double half = 0.5 * (b - a).norm();
    const Eigen::Vector2d dir =
        half > 1e-9 ? Eigen::Vector2d((b - a) / (2.0 * half)) : Eigen::Vector2d(1, 0);
    const double margin = 3.0 * f2.level_scale.back();
    int best = kNone, second = kNone, best_j = -1;
    for (const int jj : f2.features_in_area(mid.x(), mid.y(), half + margin)) {
      const std::size_t j = static_cast<std::size_t>(jj);
      if (f2.map_points[j] != nullptr) continue;
      const Eigen::Vector2d q = f2.pixel(j) - mid;
      const double along = q.dot(dir);
      const double across = q.x() * dir.y() - q.y() * dir.x();
      if (std::abs(along) > half + margin) continue;
      if (across * across > 3.84 * f2.sigma2(j)) continue;  // chi2, 1 dof, 95 %
      const int d = hamming(f1.descriptor(i), f2.descriptor(j));
      if (d < best) {
        second = best;
        best = d;
        best_j = jj;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_j < 0 || best > kThLow) continue;
    if (second != kNone && best >= 0.8 * second) continue;
    const std::size_t j = static_cast<std::size_t>(best_j);
    if (best >= dist2[j]) continue;
    if (match2[j] >= 0) match1[static_cast<std::size_t>(match2[j])] = -1;
    match1[i] = best_j;
    dist1[i] = best;
    match2[j] = static_cast<int>(i);
    dist2[j] = best;
  }
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < f1.size(); ++i) {
    if (match1[i] >= 0) out.emplace_back(static_cast<int>(i), match1[i]);
  }
  return out;
}

std::vector<MapPoint*> search_by_bow(const KeyFrame& kf, const Frame& f, double ratio, int* count) {
  const Frame& k = kf.frame();
  std::vector<MapPoint*> out(f.size(), nullptr);
  std::vector<int> best_for_f(f.size(), kNone);  // distance of the match held by each keypoint of f
  *count = 0;
  // Both feature vectors are ordered by node id: walk them together.
  auto a = k.features.begin();
  auto b = f.features.begin();
  while (a != k.features.end() && b != f.features.end()) {
    if (a->first < b->first) {
      ++a;
      continue;
    }
    if (b->first < a->first) {
      ++b;
      continue;
    }
    for (const int i : a->second) {
      MapPoint* mp = k.map_points[static_cast<std::size_t>(i)];
      if (mp == nullptr || mp->bad()) continue;
      int best = kNone, second = kNone, best_j = -1;
      for (const int j : b->second) {
        const int d = hamming(mp->descriptor().data(), f.descriptor(static_cast<std::size_t>(j)));
        if (d < best) {
          second = best;
          best = d;
          best_j = j;
        } else if (d < second) {
          second = d;
        }
      }
      if (best_j < 0 || best > kThLow || best >= ratio * second) continue;
      const auto j = static_cast<std::size_t>(best_j);
      if (best >= best_for_f[j]) continue;  // keypoint taken by a closer map point
      if (out[j] == nullptr) ++*count;
      out[j] = mp;
      best_for_f[j] = best;
    }
    ++a;
    ++b;
  }
  return out;
}

}  // namespace skyobs::slam::matcher
