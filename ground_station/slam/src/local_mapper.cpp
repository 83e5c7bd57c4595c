// SPDX-License-Identifier: MIT
#include "skyobs/slam/local_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "skyobs/slam/geometry.hpp"
#include "skyobs/slam/matcher.hpp"
#include "skyobs/slam/stage_times.hpp"

namespace skyobs::slam {
namespace {
constexpr double kChi2Dof2 = 5.991;  // [-] chi2 95 %, 2 dof
}  // namespace

void LocalMapperConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("LocalMapperConfig: " + what);
  };
  if (triangulation_neighbours < 1)
    fail("triangulation_neighbours " + std::to_string(triangulation_neighbours) +
         ", expected >= 1");
  if (!(min_baseline_ratio >= 0.0))
    fail("min_baseline_ratio " + std::to_string(min_baseline_ratio) + ", expected >= 0");
  if (!(max_cos_parallax > 0.0 && max_cos_parallax < 1.0))
    fail("max_cos_parallax " + std::to_string(max_cos_parallax) + ", expected in (0, 1)");
  if (!(min_found_ratio >= 0.0 && min_found_ratio <= 1.0))
    fail("min_found_ratio " + std::to_string(min_found_ratio) + ", expected in [0, 1]");
  if (cull_after_keyframes < 1)
    fail("cull_after_keyframes " + std::to_string(cull_after_keyframes) + ", expected >= 1");
  if (fusion_neighbours < 0)
    fail("fusion_neighbours " + std::to_string(fusion_neighbours) + ", expected >= 0");
  if (fusion_second_neighbours < 0)
    fail("fusion_second_neighbours " + std::to_string(fusion_second_neighbours) +
         ", expected >= 0");
  if (!(fusion_radius > 0.0))
    fail("fusion_radius " + std::to_string(fusion_radius) + ", expected > 0");
  if (bundle_adjustment_max_keyframes < 0)
    fail("bundle_adjustment_max_keyframes " + std::to_string(bundle_adjustment_max_keyframes) +
         ", expected >= 0 (0: all covisible)");
}

LocalMapper::LocalMapper(const PinholeCamera& camera, const LocalMapperConfig& config,
                         const OptimizerConfig& optimizer)
    : camera_(camera), config_(config), optimizer_(optimizer) {
  camera_.validate();
  config_.validate();
}

void LocalMapper::add_recent(const std::vector<MapPoint*>& points) {
  recent_.insert(recent_.end(), points.begin(), points.end());
}

LocalMappingSummary LocalMapper::process(Map* map, KeyFrame* kf) {
  LocalMappingSummary s;
  for (std::size_t i = 0; i < kf->frame().size(); ++i) {
    MapPoint* mp = kf->map_point(i);
    if (mp == nullptr) continue;
    map->add_observation(kf, static_cast<int>(i), mp);
    map->update_point(mp);
  }
  map->update_connections(kf);
  s.culled_points = cull_points(map, *kf);
  s.new_points = create_points(map, kf);
  s.fused_points = fuse_neighbours(map, kf);
  map->update_connections(kf);
  if (config_.bundle_adjustment && map->num_keyframes() > 2) {
    {
      ScopedCpuTimer timer(&s.bundle_adjustment_cpu_s);
      s.bundle_adjustment = local_bundle_adjustment(map, kf, camera_, optimizer_,
                                                    config_.bundle_adjustment_max_keyframes);
    }
    for (const long id : kf->best_covisible(-1)) map->update_connections(map->keyframe(id));
    map->update_connections(kf);
  }
  return s;
}

// ORB-SLAM's MapPointCulling.
int LocalMapper::cull_points(Map* map, const KeyFrame& kf) {
  int culled = 0;
  std::vector<MapPoint*> keep;
  for (MapPoint* mp : recent_) {
    if (mp->bad()) continue;
    const long age = kf.id() - mp->first_keyframe();
    if (mp->found_ratio() < config_.min_found_ratio ||
        (age >= config_.cull_after_keyframes && mp->num_observations() <= 2)) {
      map->set_bad(mp);
      ++culled;
    } else if (age < config_.cull_after_keyframes + 1) {
      keep.push_back(mp);
    }
  }
  recent_ = std::move(keep);
  return culled;
}

// ORB-SLAM's CreateNewMapPoints, with an epipolar-segment search in place of its bag of words.
int LocalMapper::create_points(Map* map, KeyFrame* kf) {
  std::vector<double> depths;
  for (const MapPoint* mp : kf->frame().map_points) {
    if (mp != nullptr && !mp->bad()) depths.push_back((kf->X_CM() * mp->p_M()).z());
  }
  if (depths.empty()) return 0;
  const auto [lo, hi] = std::minmax_element(depths.begin(), depths.end());
  const double min_depth = 0.8 * std::max(*lo, 1e-6), max_depth = 1.25 * *hi;
  const Eigen::Vector3d c1 = kf->X_MC().translation();
  int created = 0;
  for (const long id : kf->best_covisible(config_.triangulation_neighbours)) {
    KeyFrame* k2 = map->keyframe(id);
    const Eigen::Vector3d c2 = k2->X_MC().translation();
    const double median2 = map->median_depth(*k2);
    if (median2 <= 0.0 || (c2 - c1).norm() / median2 < config_.min_baseline_ratio) continue;
    const Eigen::Isometry3d X_C2C1 = k2->X_CM() * kf->X_MC();
    for (const auto& [i1, i2] :
         matcher::search_for_triangulation(*kf, *k2, camera_, min_depth, max_depth)) {
      const std::size_t a = static_cast<std::size_t>(i1), b = static_cast<std::size_t>(i2);
      if (kf->map_point(a) != nullptr || k2->map_point(b) != nullptr) continue;
      const Eigen::Vector3d x1 = camera_.unproject(kf->frame().pixel(a));
      const Eigen::Vector3d x2 = camera_.unproject(k2->frame().pixel(b));
      const Eigen::Vector3d ray1 = kf->X_MC().linear() * x1, ray2 = k2->X_MC().linear() * x2;
      if (ray1.dot(ray2) / (ray1.norm() * ray2.norm()) > config_.max_cos_parallax) continue;
      const auto p_C1 = triangulate(x1, x2, X_C2C1);
      if (!p_C1 || p_C1->z() <= 0.0) continue;
      const Eigen::Vector3d p_C2 = X_C2C1 * *p_C1;
      if (p_C2.z() <= 0.0) continue;
      if ((camera_.project(*p_C1) - kf->frame().pixel(a)).squaredNorm() >
          kChi2Dof2 * kf->frame().sigma2(a))
        continue;
      if ((camera_.project(p_C2) - k2->frame().pixel(b)).squaredNorm() >
          kChi2Dof2 * k2->frame().sigma2(b))
        continue;
      MapPoint* mp = map->add_point(kf->X_MC() * *p_C1, kf->id());
      map->add_observation(kf, i1, mp);
      map->add_observation(k2, i2, mp);
      map->update_point(mp);
      recent_.push_back(mp);
      ++created;
    }
  }
  return created;
}

// ORB-SLAM's SearchInNeighbors. Without it a point tracking missed is triangulated again by
// the next keyframes, and the copies split the observations and weaken the covisibility
// edges. Off by default (LocalMapperConfig::fusion_neighbours): it does not stop the cascade
// of bad loops on the ring's later laps. Of two duplicates the point with more observations
// stays.
int LocalMapper::fuse_neighbours(Map* map, KeyFrame* kf) {
  if (config_.fusion_neighbours == 0) return 0;
  std::vector<long> targets;
  std::set<long> seen{kf->id()};
  for (const long id : kf->best_covisible(config_.fusion_neighbours)) {
    if (seen.insert(id).second) targets.push_back(id);
  }
  const std::size_t first = targets.size();
  for (std::size_t t = 0; t < first; ++t) {
    for (const long id :
         map->keyframe(targets[t])->best_covisible(config_.fusion_second_neighbours)) {
      if (seen.insert(id).second) targets.push_back(id);
    }
  }
  int fused = 0;
  // Applies (keypoint, point) pairs to keyframe k: fuses with the point it observes, or adds
  // the observation.
  auto apply = [&](KeyFrame* k, const std::vector<std::pair<int, MapPoint*>>& pairs) {
    for (const auto& [i, mp] : pairs) {
      if (mp->bad() || mp->observations().count(k->id()) != 0) continue;
      MapPoint* mine = k->map_point(static_cast<std::size_t>(i));
      if (mine == mp) continue;
      if (mine != nullptr && !mine->bad()) {
        if (mine->num_observations() > mp->num_observations()) {
          map->replace(mp, mine);
        } else {
          map->replace(mine, mp);
        }
      } else {
        if (mine != nullptr) {
          map->erase_observation(k, mine);  // a bad point still attached
          if (k->map_point(static_cast<std::size_t>(i)) != nullptr) continue;
        }
        map->add_observation(k, i, mp);
        map->update_point(mp);
      }
      ++fused;
    }
  };
  auto good_points = [](const KeyFrame& k) {
    std::vector<MapPoint*> out;
    for (MapPoint* mp : k.frame().map_points) {
      if (mp != nullptr && !mp->bad()) out.push_back(mp);
    }
    return out;
  };
  // kf's points into the neighbours, then the neighbours' points into kf.
  const std::vector<MapPoint*> own = good_points(*kf);
  for (const long id : targets) {
    KeyFrame* k = map->keyframe(id);
    apply(k, matcher::search_for_fusion(*k, own, camera_, config_.fusion_radius));
  }
  std::vector<MapPoint*> theirs;
  const long pass = map->new_pass();
  for (const long id : targets) {
    for (MapPoint* mp : map->keyframe(id)->frame().map_points) {
      if (mp != nullptr && !mp->bad() && mp->first_visit(pass)) theirs.push_back(mp);
    }
  }
  apply(kf, matcher::search_for_fusion(*kf, theirs, camera_, config_.fusion_radius));
  for (MapPoint* mp : good_points(*kf)) map->update_point(mp);
  return fused;
}

}  // namespace skyobs::slam
