// SPDX-License-Identifier: MIT
#include "skyobs/slam/global_bundle_adjustment.hpp"

#include <algorithm>
#include <deque>
#include <map>

#include "skyobs/slam/stage_times.hpp"

namespace skyobs::slam {

GlobalBundleAdjustmentJob::GlobalBundleAdjustmentJob(const Map& map, const PinholeCamera& cam,
                                                     int iterations, const OptimizerConfig& config)
    : problem_(make_global_bundle_problem(map, cam)), iterations_(iterations), config_(config) {
  thread_ = std::thread([this] {
    const double t0 = thread_cpu_seconds();
    summary_ = solve_bundle_problem(&problem_, iterations_, config_, &outlier_, &cancel_);
    cpu_s_ = thread_cpu_seconds() - t0;
  });
}

GlobalBundleAdjustmentJob::~GlobalBundleAdjustmentJob() {
  cancel();
}

void GlobalBundleAdjustmentJob::join() {
  if (thread_.joinable()) thread_.join();
}

double GlobalBundleAdjustmentJob::cancel() {
  cancel_.store(true);
  join();
  return cpu_s_;
}

GlobalBaMerge GlobalBundleAdjustmentJob::merge(Map* map) {
  join();
  GlobalBaMerge m;
  m.summary = summary_;
  m.cpu_s = cpu_s_;
  if (!summary_.converged) return m;
  const BundleProblem& b = problem_;
  std::map<long, Eigen::Isometry3d> before, after;
  for (const auto& [id, kf] : map->keyframes()) before[id] = kf->X_CM();
  for (std::size_t k = 0; k < b.keyframes.size(); ++k) {
    const auto it = before.find(b.keyframes[k]);
    if (it == before.end()) continue;  // culled since
    after[it->first] = b.fixed[k] ? it->second : from_params(b.poses[k].data());
    ++m.keyframes_set;
  }
  // The keyframes made since hang below those of the copy in the spanning tree: breadth
  // first from them, each keeps its pose relative to its parent.
  std::map<long, std::vector<long>> children;
  for (const auto& [parent, child] : map->spanning_tree()) children[parent].push_back(child);
  std::deque<long> queue;
  for (const auto& [id, X] : after) queue.push_back(id);
  while (!queue.empty()) {
    const long parent = queue.front();
    queue.pop_front();
    const auto c = children.find(parent);
    if (c == children.end()) continue;
    for (const long child : c->second) {
      if (after.count(child) > 0) continue;
      after[child] = before.at(child) * before.at(parent).inverse() * after.at(parent);
      ++m.keyframes_propagated;
      queue.push_back(child);
    }
  }
  for (const auto& [id, X] : after) map->keyframe(id)->set_X_CM(X);
  // Points (b.points is in id order: the copy took map.points()).
  const std::vector<MapPoint*> points = map->points();
  for (MapPoint* mp : points) {
    const auto it = std::lower_bound(b.points.begin(), b.points.end(), mp->id());
    if (it != b.points.end() && *it == mp->id()) {
      mp->set_p_M(b.p_M[static_cast<std::size_t>(it - b.points.begin())]);
      ++m.points_set;
      continue;
    }
    long ref = mp->first_keyframe();
    if (before.count(ref) == 0 && !mp->observations().empty())
      ref = mp->observations().begin()->first;
    const auto a = after.find(ref);
    if (a == after.end()) continue;  // a keyframe the correction did not reach: unchanged
    mp->set_p_M(a->second.inverse() * (before.at(ref) * mp->p_M()));
    ++m.points_moved;
  }
  for (std::size_t k = 0; k < b.observations.size(); ++k) {
    if (!outlier_[k]) continue;
    const BundleProblem::Observation& o = b.observations[k];
    const long kf_id = b.keyframes[o.keyframe];
    if (before.count(kf_id) == 0) continue;
    MapPoint* mp = map->point(b.points[o.point]);
    if (mp->bad()) continue;
    const auto obs = mp->observations().find(kf_id);
    if (obs == mp->observations().end() || obs->second != o.keypoint) continue;
    map->erase_observation(map->keyframe(kf_id), mp);
    ++m.outliers_erased;
  }
  for (MapPoint* mp : points) map->update_point(mp);  // (skips those the erasures made bad)
  return m;
}

}  // namespace skyobs::slam
