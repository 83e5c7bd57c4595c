// SPDX-License-Identifier: MIT
#include "skyobs/slam/map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace skyobs::slam {

std::vector<long> KeyFrame::best_covisible(int n) const {
  std::vector<long> out;
  for (const auto& [neg_w, id] : ordered_) {
    if (n >= 0 && static_cast<int>(out.size()) >= n) break;
    out.push_back(id);
  }
  return out;
}

int MapPoint::predict_level(double distance, double scale_factor, int num_levels) const {
  if (!(reference_distance_ > 0.0) || !(distance > 0.0)) return reference_level_;
  const double level =
      reference_level_ + std::log(reference_distance_ / distance) / std::log(scale_factor);
  return std::clamp(static_cast<int>(std::lround(level)), 0, num_levels - 1);
}

KeyFrame* Map::add_keyframe(Frame frame) {
  const long id = next_keyframe_++;
  auto kf = std::make_unique<KeyFrame>(id, std::move(frame));
  KeyFrame* raw = kf.get();
  keyframes_.emplace(id, std::move(kf));
  return raw;
}

MapPoint* Map::add_point(const Eigen::Vector3d& p_M, long first_keyframe) {
  const long id = next_point_++;
  auto mp = std::make_unique<MapPoint>(id, p_M, first_keyframe);
  MapPoint* raw = mp.get();
  points_.emplace(id, std::move(mp));
  return raw;
}

void Map::add_observation(KeyFrame* kf, int i, MapPoint* mp) {
  MapPoint*& slot = kf->frame_.map_points.at(static_cast<std::size_t>(i));
  if (slot != nullptr && slot != mp) {
    throw std::invalid_argument("Map::add_observation: keypoint " + std::to_string(i) +
                                " of keyframe " + std::to_string(kf->id()) +
                                " already observes map point " + std::to_string(slot->id()));
  }
  slot = mp;
  kf->frame_.outliers[static_cast<std::size_t>(i)] = false;
  mp->observations_[kf->id()] = i;
}

void Map::erase_observation(KeyFrame* kf, MapPoint* mp) {
  const auto it = mp->observations_.find(kf->id());
  if (it == mp->observations_.end()) return;
  kf->frame_.map_points[static_cast<std::size_t>(it->second)] = nullptr;
  mp->observations_.erase(it);
  if (mp->observations_.size() < 2) set_bad(mp);
}

void Map::set_bad(MapPoint* mp) {
  for (const auto& [kf_id, i] : mp->observations_) {
    keyframe(kf_id)->frame_.map_points[static_cast<std::size_t>(i)] = nullptr;
  }
  mp->observations_.clear();
  mp->bad_ = true;
}

void Map::replace(MapPoint* old, MapPoint* by) {
  if (old == by || old->bad()) return;
  const std::map<long, int> observations = old->observations_;
  for (const auto& [kf_id, i] : observations) {
    KeyFrame* kf = keyframe(kf_id);
    kf->frame_.map_points[static_cast<std::size_t>(i)] = nullptr;
    if (by->observations_.count(kf_id) == 0) {
      kf->frame_.map_points[static_cast<std::size_t>(i)] = by;
      by->observations_[kf_id] = i;
    }
  }
  old->observations_.clear();
  old->bad_ = true;
  update_point(by);
}

bool Map::erase_keyframe(KeyFrame* kf) {
  const long id = kf->id();
  if (id == keyframes_.begin()->first) return false;
  for (const auto& [i, j] : loop_edges_) {
    if (i == id || j == id) return false;
  }
  std::vector<MapPoint*> seen;
  for (MapPoint* mp : kf->frame_.map_points) {
    if (mp != nullptr && !mp->bad()) seen.push_back(mp);
  }
  for (MapPoint* mp : seen) erase_observation(kf, mp);
  const std::vector<long> neighbours = kf->best_covisible(-1);
  for (const long other : neighbours) {
    KeyFrame* o = keyframe(other);
    const int w = o->weight(id);
    o->connections_.erase(id);
    o->ordered_.erase(std::remove(o->ordered_.begin(), o->ordered_.end(), std::make_pair(-w, id)),
                      o->ordered_.end());
  }
  kf->connections_.clear();
  kf->ordered_.clear();
  // Spanning tree (ORB-SLAM's SetBadFlag).
  const long parent = kf->parent_;
  std::set<long> candidates;
  if (parent >= 0) {
    candidates.insert(parent);
    keyframe(parent)->children_.erase(id);
  }
  for (const long child : kf->children_) {
    KeyFrame* c = keyframe(child);
    long best = parent;
    int best_w = 0;
    for (const long cand : candidates) {
      const int w = c->weight(cand);
      if (w > best_w) {
        best_w = w;
        best = cand;
      }
    }
    c->parent_ = best;
    if (best >= 0) keyframe(best)->children_.insert(child);
    candidates.insert(child);
  }
  keyframes_.erase(id);
  for (const long other : neighbours) update_connections(keyframe(other));
  return true;
}

void Map::add_loop_edge(long i, long j) {
  const auto key = std::minmax(i, j);
  loop_edges_.insert({key.first, key.second});
}

void Map::update_connections(KeyFrame* kf) {
  std::map<long, int> counts;
  for (MapPoint* mp : kf->frame_.map_points) {
    if (mp == nullptr || mp->bad()) continue;
    for (const auto& [other, i] : mp->observations_) {
      if (other != kf->id()) ++counts[other];
    }
  }
  // Drop kf from its old neighbours, then add the new edges both ways.
  std::vector<long> old_neighbours;
  for (const auto& [other, w] : kf->connections_) {
    KeyFrame* o = keyframe(other);
    o->connections_.erase(kf->id());
    o->ordered_.erase(
        std::remove(o->ordered_.begin(), o->ordered_.end(), std::make_pair(-w, kf->id())),
        o->ordered_.end());
    old_neighbours.push_back(other);
  }
  kf->connections_.clear();
  kf->ordered_.clear();
  // A neighbour whose only edge was a weak one to kf (kept as its best) loses it when kf,
  // whose best it is not, drops it; it would then sit alone in the graph, its shared points
  // notwithstanding, and every later error-model snapshot would be disconnected
  // (docs/results/slam_tuning.md). Such a neighbour gets its own best edge back: an
  // edge is kept if it has >= kCovisibilityThreshold points or is the best of either end.
  // (ORB-SLAM keeps the weak weight on the neighbour's side, one-sided.)
  const auto reconnect_orphans = [this, &old_neighbours] {
    for (const long other : old_neighbours) {
      KeyFrame* o = keyframe(other);
      if (o->connections_.empty()) update_connections(o);  // adds only: o has no edge to drop
    }
  };
  if (counts.empty()) {
    reconnect_orphans();
    return;
  }
  long best = -1;
  int best_w = 0;
  for (const auto& [other, w] : counts) {
    if (w > best_w) {
      best_w = w;
      best = other;
    }
  }
  for (const auto& [other, w] : counts) {
    if (w < kCovisibilityThreshold && other != best) continue;
    kf->connections_[other] = w;
    kf->ordered_.emplace_back(-w, other);
    KeyFrame* o = keyframe(other);
    auto& ow = o->connections_[kf->id()];
    if (ow != 0) {
      o->ordered_.erase(
          std::remove(o->ordered_.begin(), o->ordered_.end(), std::make_pair(-ow, kf->id())),
          o->ordered_.end());
    }
    ow = w;
    o->ordered_.emplace_back(-w, kf->id());
    std::sort(o->ordered_.begin(), o->ordered_.end());
  }
  std::sort(kf->ordered_.begin(), kf->ordered_.end());
  reconnect_orphans();
  // Spanning tree: a keyframe joins it once, under its heaviest neighbour at that time; the
  // root (first keyframe) has no parent.
  if (kf->parent_ < 0 && kf->id() != keyframes_.begin()->first && best >= 0) {
    kf->parent_ = best;
    keyframe(best)->children_.insert(kf->id());
  }
}

void Map::update_point(MapPoint* mp) {
  if (mp->bad() || mp->observations_.empty()) return;
  std::vector<const std::uint8_t*> ds;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& [kf_id, i] : mp->observations_) {
    const KeyFrame* kf = keyframe(kf_id);
    ds.push_back(kf->frame().descriptor(static_cast<std::size_t>(i)));
    normal += (mp->p_M_ - kf->X_MC().translation()).normalized();
  }
  mp->normal_ = normal.normalized();
  const auto& [ref_id, ref_i] = *mp->observations_.begin();
  const KeyFrame* ref = keyframe(ref_id);
  mp->reference_level_ = ref->frame().level(static_cast<std::size_t>(ref_i));
  mp->reference_distance_ = (mp->p_M_ - ref->X_MC().translation()).norm();
  // The descriptor with the least median distance to the others (ORB-SLAM's choice).
  const std::size_t n = ds.size();
  std::size_t best = 0;
  int best_median = 1 << 30;
  std::vector<int> d(n);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) d[b] = hamming(ds[a], ds[b]);
    std::nth_element(d.begin(), d.begin() + static_cast<long>((n - 1) / 2), d.end());
    const int median = d[(n - 1) / 2];
    if (median < best_median) {
      best_median = median;
      best = a;
    }
  }
  mp->set_descriptor(ds[best]);
}

KeyFrame* Map::keyframe(long id) const {
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end()) {
    std::fprintf(stderr, "skyobs::slam::Map: no keyframe %ld (broken invariant)\n", id);
    std::abort();
  }
  return it->second.get();
}

MapPoint* Map::point(long id) const {
  const auto it = points_.find(id);
  if (it == points_.end()) {
    std::fprintf(stderr, "skyobs::slam::Map: no map point %ld (broken invariant)\n", id);
    std::abort();
  }
  return it->second.get();
}

std::size_t Map::num_points() const {
  std::size_t n = 0;
  for (const auto& [id, mp] : points_) n += mp->bad() ? 0 : 1;
  return n;
}

std::vector<MapPoint*> Map::points() const {
  std::vector<MapPoint*> out;
  for (const auto& [id, mp] : points_) {
    if (!mp->bad()) out.push_back(mp.get());
  }
  return out;
}

double Map::median_depth(const KeyFrame& kf) const {
  std::vector<double> z;
  for (const MapPoint* mp : kf.frame().map_points) {
    if (mp != nullptr && !mp->bad()) z.push_back((kf.X_CM() * mp->p_M()).z());
  }
  if (z.empty()) return -1.0;
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

std::vector<std::pair<long, long>> Map::spanning_tree() const {
  std::vector<std::pair<long, long>> out;
  for (const auto& [id, kf] : keyframes_) {
    if (kf->parent() >= 0) out.emplace_back(kf->parent(), id);
  }
  return out;
}

std::vector<Map::Edge> Map::covisibility_edges() const {
  std::vector<Edge> out;
  for (const auto& [id, kf] : keyframes_) {
    for (const auto& [other, w] : kf->connections()) {
      if (id < other) out.push_back(Edge{id, other, w});
    }
  }
  return out;
}

std::vector<std::vector<long>> Map::covisibility_components() const {
  std::vector<std::vector<long>> out;
  std::set<long> seen;
  for (const auto& [id, kf] : keyframes_) {
    if (!seen.insert(id).second) continue;
    std::vector<long> component{id};
    for (std::size_t k = 0; k < component.size(); ++k) {
      for (const auto& [other, w] : keyframe(component[k])->connections()) {
        if (seen.insert(other).second) component.push_back(other);
      }
    }
    std::sort(component.begin(), component.end());
    out.push_back(std::move(component));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

std::vector<Map::Edge> Map::essential_graph(int min_weight) const {
  std::map<std::pair<long, long>, int> edges;
  for (const auto& [parent, child] : spanning_tree()) {
    const auto key = std::minmax(parent, child);
    edges[{key.first, key.second}] = keyframe(child)->weight(parent);
  }
  for (const Edge& e : covisibility_edges()) {
    if (e.weight >= min_weight) edges[{e.i, e.j}] = e.weight;
  }
  for (const auto& [i, j] : loop_edges_) edges[{i, j}] = keyframe(i)->weight(j);
  std::vector<Edge> out;
  for (const auto& [key, w] : edges) out.push_back(Edge{key.first, key.second, w});
  return out;
}

}  // namespace skyobs::slam
