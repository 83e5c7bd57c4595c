// SPDX-License-Identifier: MIT
#include "skyobs/slam/loop_closer.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "skyobs/slam/matcher.hpp"

namespace skyobs::slam {
namespace {

// The map points seen by a keyframe and its covisible neighbours, by increasing id.
std::vector<MapPoint*> neighbourhood_points(const Map& map, const KeyFrame& kf) {
  std::vector<long> ids = kf.best_covisible(-1);
  ids.push_back(kf.id());
  std::vector<MapPoint*> out;
  const long pass = map.new_pass();
  for (const long id : ids) {
    for (MapPoint* mp : map.keyframe(id)->frame().map_points) {
      if (mp != nullptr && !mp->bad() && mp->first_visit(pass)) out.push_back(mp);
    }
  }
  std::sort(out.begin(), out.end(),
            [](const MapPoint* a, const MapPoint* b) { return a->id() < b->id(); });
  return out;
}

// Projects `points` into a copy of kf's frame posed at X_CM; per keypoint, the point matched.
std::vector<MapPoint*> project(const KeyFrame& kf, const Eigen::Isometry3d& X_CM,
                               const std::vector<MapPoint*>& points, const PinholeCamera& cam,
                               int* count) {
  Frame f = kf.frame();
  f.X_CM = X_CM;
  std::fill(f.map_points.begin(), f.map_points.end(), nullptr);
  std::fill(f.outliers.begin(), f.outliers.end(), false);
  *count = matcher::search_by_projection(&f, points, cam, 10.0, 0.9);
  return f.map_points;
}

// Length of the keyframe trajectory from keyframe `from` to keyframe `to` (ids, from < to):
// the distances between the centres of the keyframes alive in between, in id order.
double path_length(const Map& map, long from, long to) {
  double length = 0.0;
  const KeyFrame* previous = nullptr;
  for (auto it = map.keyframes().lower_bound(from); it != map.keyframes().end() && it->first <= to;
       ++it) {
    if (previous != nullptr)
      length += (it->second->X_MC().translation() - previous->X_MC().translation()).norm();
    previous = it->second.get();
  }
  return length;
}

}  // namespace

void LoopCloserConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("LoopCloserConfig: " + what);
  };
  if (min_keyframes_between < 1)
    fail("min_keyframes_between " + std::to_string(min_keyframes_between) + ", expected >= 1");
  if (consistency < 1) fail("consistency " + std::to_string(consistency) + ", expected >= 1");
  if (min_bow_matches < 3)
    fail("min_bow_matches " + std::to_string(min_bow_matches) + ", expected >= 3");
  if (min_projected_matches < min_bow_matches)
    fail("min_projected_matches " + std::to_string(min_projected_matches) +
         ", expected >= min_bow_matches");
  if (min_pose_inliers < 3)
    fail("min_pose_inliers " + std::to_string(min_pose_inliers) + ", expected >= 3");
  if (!(max_correction_per_path > 0.0))
    fail("max_correction_per_path " + std::to_string(max_correction_per_path) + ", expected > 0");
  if (pose_graph_iterations < 1)
    fail("pose_graph_iterations " + std::to_string(pose_graph_iterations) + ", expected >= 1");
  if (global_ba_iterations < 0)
    fail("global_ba_iterations " + std::to_string(global_ba_iterations) + ", expected >= 0");
  if (global_ba_handover_keyframes < 0)
    fail("global_ba_handover_keyframes " + std::to_string(global_ba_handover_keyframes) +
         ", expected >= 0");
}

LoopCloser::LoopCloser(const PinholeCamera& camera, const LoopCloserConfig& config,
                       const OptimizerConfig& optimizer)
    : camera_(camera), config_((config.validate(), config)), optimizer_(optimizer) {}

LoopResult LoopCloser::process(Map* map, KeyFrame* kf, const PlaceDatabase& places) {
  LoopResult r;
  r.keyframe = kf->id();
  if (global_ba_ != nullptr && ++global_ba_keyframes_ >= config_.global_ba_handover_keyframes) {
    r.merged_global_ba = global_ba_->merge(map);
    global_ba_.reset();
  }
  if (kf->id() < last_loop_keyframe_ + config_.min_keyframes_between) {
    r.message = "too soon after the last loop";
    return r;
  }
  const std::vector<long> candidates = detect(*map, *kf, places);
  if (candidates.empty()) {
    r.message = "no consistent candidate";
    return r;
  }
  r.detected = true;
  std::vector<MapPoint*> loop_matches;
  if (!compute_sim3(map, kf, candidates, &r, &loop_matches)) return r;
  // A global BA still running solves the map this loop is about to change: dropped, the
  // loop's own BA covers the whole map again (ORB-SLAM aborts it likewise). Merging it first,
  // not seeking loops while it is pending, or merging it and finding the Sim3 again on the
  // merged map all give a worse map (docs/results/slam_tuning.md).
  if (global_ba_ != nullptr) {
    r.cancelled_global_ba_cpu_s = global_ba_->cancel();
    global_ba_.reset();
  }
  correct(map, kf, loop_matches, &r);
  r.closed = true;
  last_loop_keyframe_ = kf->id();
  ++loops_closed_;
  groups_.clear();
  return r;
}

std::optional<GlobalBaMerge> LoopCloser::finish(Map* map) {
  if (global_ba_ == nullptr) return std::nullopt;
  GlobalBaMerge m = global_ba_->merge(map);
  global_ba_.reset();
  return m;
}

// ORB-SLAM's DetectLoop.
std::vector<long> LoopCloser::detect(const Map& map, const KeyFrame& kf,
                                     const PlaceDatabase& places) {
  const BowVector& bow = places.bow(kf.id());
  double min_score = 1.0;
  std::vector<long> exclude = kf.best_covisible(-1);
  for (const long nb : exclude)
    min_score = std::min(min_score, Vocabulary::score(bow, places.bow(nb)));
  exclude.push_back(kf.id());
  std::map<long, double> score;
  for (const auto& c : places.query(bow, exclude)) {
    if (c.score >= min_score) score[c.keyframe] = c.score;
  }
  // Covisibility groups, the best of those within 75 % of the best accumulated score.
  std::vector<std::pair<double, long>> accumulated;
  double best = 0.0;
  for (const auto& [id, s] : score) {
    double acc = s;
    long best_id = id;
    double best_s = s;
    for (const long nb : map.keyframe(id)->best_covisible(10)) {
      const auto it = score.find(nb);
      if (it == score.end()) continue;
      acc += it->second;
      if (it->second > best_s) {
        best_s = it->second;
        best_id = nb;
      }
    }
    accumulated.emplace_back(acc, best_id);
    best = std::max(best, acc);
  }
  std::set<long> picked;
  for (const auto& [acc, id] : accumulated) {
    if (acc >= 0.75 * best) picked.insert(id);
  }
  // Consistency: a candidate's group (it and its neighbours) must share a keyframe with a
  // group of the previous keyframe, `consistency` keyframes in a row.
  std::vector<Group> groups;
  std::vector<long> out;
  for (const long id : picked) {
    Group g;
    for (const long nb : map.keyframe(id)->best_covisible(-1)) g.keyframes.insert(nb);
    g.keyframes.insert(id);
    for (const Group& prev : groups_) {
      const bool shared = std::any_of(g.keyframes.begin(), g.keyframes.end(),
                                      [&](long k) { return prev.keyframes.count(k) > 0; });
      if (shared) g.consistency = std::max(g.consistency, prev.consistency + 1);
    }
    if (g.consistency >= config_.consistency) out.push_back(id);
    groups.push_back(std::move(g));
  }
  groups_ = std::move(groups);
  return out;
}

// ORB-SLAM's ComputeSim3.
bool LoopCloser::compute_sim3(Map* map, KeyFrame* kf, const std::vector<long>& candidates,
                              LoopResult* r, std::vector<MapPoint*>* loop_matches) {
  const Frame& f = kf->frame();
  for (const long id : candidates) {
    const KeyFrame* cand = map->keyframe(id);
    int n = 0;
    const std::vector<MapPoint*> matched = matcher::search_by_bow(*cand, f, 0.75, &n);
    if (n < config_.min_bow_matches) continue;
    std::vector<Eigen::Vector3d> p1, p2;
    std::vector<Eigen::Vector2d> z1, z2;
    std::vector<double> s1, s2;
    for (std::size_t i = 0; i < matched.size(); ++i) {
      MapPoint* mine = f.map_points[i];
      MapPoint* theirs = matched[i];
      if (mine == nullptr || mine->bad() || theirs == nullptr) continue;
      const auto obs = theirs->observations().find(id);
      if (obs == theirs->observations().end()) continue;
      const auto j = static_cast<std::size_t>(obs->second);
      p1.push_back(kf->X_CM() * mine->p_M());
      p2.push_back(cand->X_CM() * theirs->p_M());
      z1.push_back(f.pixel(i));
      z2.push_back(cand->frame().pixel(j));
      s1.push_back(f.sigma2(i));
      s2.push_back(cand->frame().sigma2(j));
    }
    Sim3RansacConfig rc = config_.ransac;
    rc.min_inliers = config_.min_bow_matches;
    const Sim3Result sr = ransac_sim3(p1, p2, z1, z2, s1, s2, camera_, rc);
    if (!sr.success) continue;
    // The closed form fits the points in 3-D, where monocular depths are poor: refine on the
    // pixels (ORB-SLAM's OptimizeSim3), and require the inliers again.
    const Sim3Result refined = refine_sim3(sr.S12, p1, p2, z1, z2, s1, s2, sr.inliers, camera_, rc);
    if (!refined.success) {
      r->message = "Sim3 with keyframe " + std::to_string(id) + ": " +
                   std::to_string(refined.num_inliers) +
                   " inliers after the refinement, expected >= " + std::to_string(rc.min_inliers);
      continue;
    }
    Sim3 S12 = refined.S12;
    if (config_.fix_scale) S12.s = 1.0;
    // S_1M = S12 S_2M: the current camera placed by the loop keyframe.
    const Sim3 S_1M = S12 * Sim3(cand->X_CM());
    const std::vector<MapPoint*> loop_points = neighbourhood_points(*map, *cand);
    int count = 0;
    std::vector<MapPoint*> m = project(*kf, S_1M.to_isometry(), loop_points, camera_, &count);
    if (count < config_.min_projected_matches) {
      r->message =
          "Sim3 with keyframe " + std::to_string(id) + ": " + std::to_string(count) +
          " matches by projection, expected >= " + std::to_string(config_.min_projected_matches);
      continue;
    }
    // The Sim3 rests on the few points the two keyframes both see (often barely the minimum
    // between adjacent legs, 150 m apart along them); the projection found many more of the
    // loop's points in the current keyframe. Re-estimate the current camera in the loop's
    // frame on all of them (a pose-only optimisation with the outlier rounds of tracking; the
    // scale of a single view is not observable, it stays the Sim3's), and require the inliers
    // again: a candidate whose matches do not agree on one pose is not trusted.
    Frame g = kf->frame();
    g.X_CM = S_1M.to_isometry();
    g.map_points = m;
    std::fill(g.outliers.begin(), g.outliers.end(), false);
    const OptimizationSummary pose = optimize_pose(&g, camera_, optimizer_);
    if (pose.inliers < config_.min_pose_inliers) {
      r->message = "Sim3 with keyframe " + std::to_string(id) + ": " +
                   std::to_string(pose.inliers) + " inliers of the pose on the " +
                   std::to_string(count) +
                   " projected matches, expected >= " + std::to_string(config_.min_pose_inliers);
      continue;
    }
    // Drift grows with the path: a loop that would move the current keyframe much further
    // than the path since the loop keyframe can have drifted is an alias of two places.
    const double correction = (g.X_CM.inverse().translation() - kf->X_MC().translation()).norm();
    const double path = path_length(*map, id, kf->id());
    if (correction > config_.max_correction_per_path * path) {
      r->message = "Sim3 with keyframe " + std::to_string(id) + ": moves the keyframe by " +
                   std::to_string(correction) + " after a path of " + std::to_string(path) +
                   " (map units), expected <= " + std::to_string(config_.max_correction_per_path) +
                   " of it";
      continue;
    }
    const Sim3 S_1M_refined(S12.s, g.X_CM.linear(), S12.s * g.X_CM.translation());
    S12 = S_1M_refined * Sim3(cand->X_CM()).inverse();
    m = project(*kf, g.X_CM, loop_points, camera_, &count);
    if (count < config_.min_projected_matches) continue;
    r->loop_keyframe = id;
    r->S_cl = S12;
    r->sim3_inliers = refined.num_inliers;
    r->pose_inliers = pose.inliers;
    r->correction = correction;
    r->path = path;
    r->matches = count;
    *loop_matches = std::move(m);
    return true;
  }
  if (r->message.empty()) r->message = "no candidate gave a Sim3 with enough matches";
  return false;
}

// ORB-SLAM's CorrectLoop.
void LoopCloser::correct(Map* map, KeyFrame* kf, const std::vector<MapPoint*>& loop_matches,
                         LoopResult* r) {
  KeyFrame* loop = map->keyframe(r->loop_keyframe);
  // Poses before and after the correction (S_iM) of the current keyframe's neighbourhood.
  std::vector<long> connected = kf->best_covisible(-1);
  connected.push_back(kf->id());
  std::sort(connected.begin(), connected.end());
  const Sim3 S_cM_corrected = r->S_cl * Sim3(loop->X_CM());
  const Eigen::Isometry3d X_MC = kf->X_MC();
  std::map<long, Sim3> before, corrected;
  for (const long id : connected) {
    const KeyFrame* k = map->keyframe(id);
    before[id] = Sim3(k->X_CM());
    corrected[id] = Sim3(k->X_CM() * X_MC) * S_cM_corrected;  // S_ic S_cM
  }
  // Move their points with them (each once, with the first neighbour that sees it).
  std::map<long, long> moved_by;  // point id -> keyframe id
  for (const long id : connected) {
    for (MapPoint* mp : map->keyframe(id)->frame().map_points) {
      if (mp == nullptr || mp->bad() || moved_by.count(mp->id()) > 0) continue;
      mp->set_p_M(corrected[id].inverse() * (before[id] * mp->p_M()));
      moved_by[mp->id()] = id;
    }
  }
  for (const long id : connected) map->keyframe(id)->set_X_CM(corrected[id].to_isometry());
  // Fuse: the loop's points replace the current keyframe's duplicates, then the same in the
  // neighbours (projected at their corrected poses).
  const std::vector<MapPoint*> loop_points = neighbourhood_points(*map, *loop);
  for (const long id : connected) {
    KeyFrame* k = map->keyframe(id);
    int n = 0;
    const std::vector<MapPoint*> m =
        id == kf->id() ? loop_matches : project(*k, k->X_CM(), loop_points, camera_, &n);
    for (std::size_t i = 0; i < m.size(); ++i) {
      MapPoint* lp = m[i];
      if (lp == nullptr || lp->bad()) continue;
      MapPoint* mine = k->map_point(i);
      if (mine == lp) continue;
      if (mine != nullptr && !mine->bad()) {
        map->replace(mine, lp);
        ++r->fused;
      } else if (lp->observations().count(id) == 0) {
        map->add_observation(k, static_cast<int>(i), lp);
        map->update_point(lp);
      }
    }
  }
  // New links (loop connections) after the fusion.
  std::map<long, std::set<long>> links;
  for (const long id : connected) {
    KeyFrame* k = map->keyframe(id);
    const auto old = k->connections();
    map->update_connections(k);
    for (const auto& [other, w] : k->connections()) {
      if (old.count(other) == 0 &&
          std::find(connected.begin(), connected.end(), other) == connected.end()) {
        links[id].insert(other);
      }
    }
  }
  map->add_loop_edge(kf->id(), loop->id());
  // Essential graph over Sim3: measurements from the poses before the correction (the
  // odometry the loop must not break), the loop links from the corrected ones.
  std::map<long, Sim3> S;
  std::map<long, Sim3> measured;  // S_iM used for the measurements
  for (const auto& [id, k] : map->keyframes()) {
    // The corrected neighbourhood keeps its Sim3 with scale: the edges to the keyframes
    // behind it then see the scale jump, which the optimisation spreads along the loop.
    S[id] = corrected.count(id) ? corrected[id] : Sim3(k->X_CM());
    measured[id] = before.count(id) ? before[id] : S[id];
  }
  std::vector<Sim3Edge> edges;
  std::set<std::pair<long, long>> added;
  auto add_edge = [&](long i, long j, const Sim3& Si, const Sim3& Sj) {
    const auto key = std::minmax(i, j);
    if (!added.insert({key.first, key.second}).second) return;
    Sim3Edge e;
    e.i = i;
    e.j = j;
    e.S_ij = Si * Sj.inverse();
    edges.push_back(e);
  };
  for (const auto& [i, js] : links) {
    for (const long j : js) add_edge(i, j, S[i], S[j]);
  }
  for (const Map::Edge& e : map->essential_graph(config_.essential_min_weight)) {
    if (map->loop_edges().count({e.i, e.j}) > 0 && links.count(e.i) == 0 && links.count(e.j) == 0) {
      add_edge(e.i, e.j, S[e.i], S[e.j]);  // an older loop: its corrected geometry
    } else {
      add_edge(e.i, e.j, measured[e.i], measured[e.j]);
    }
  }
  const std::map<long, Sim3> S_before = S;
  r->pose_graph = optimize_sim3_graph(&S, edges, {loop->id()}, config_.pose_graph_iterations);
  // Points follow the keyframe that moved them, or else their first observer.
  for (MapPoint* mp : map->points()) {
    if (mp->observations().empty()) continue;
    const auto it = moved_by.find(mp->id());
    const long ref = it != moved_by.end() ? it->second : mp->observations().begin()->first;
    mp->set_p_M(S.at(ref).inverse() * (S_before.at(ref) * mp->p_M()));
  }
  for (auto& [id, k] : map->keyframes()) k->set_X_CM(S.at(id).to_isometry());
  for (MapPoint* mp : map->points()) map->update_point(mp);
  // With a hand-over the loop's region is left as the essential graph corrected it until the
  // BA merges. No local BA around the current keyframe here: the inconsistency is along the
  // loop, not local, and only the global BA removes it (docs/results/slam_tuning.md).
  if (config_.global_ba_iterations > 0 && config_.global_ba_handover_keyframes > 0) {
    global_ba_ = std::make_unique<GlobalBundleAdjustmentJob>(
        *map, camera_, config_.global_ba_iterations, optimizer_);
    global_ba_keyframes_ = 0;
    r->global_ba_handed_over = true;
  } else if (config_.global_ba_iterations > 0) {
    r->global_ba = global_bundle_adjustment(map, camera_, config_.global_ba_iterations, optimizer_);
  }
  r->message = "loop closed with keyframe " + std::to_string(loop->id()) + ", scale " +
               std::to_string(r->S_cl.s);
}

}  // namespace skyobs::slam
