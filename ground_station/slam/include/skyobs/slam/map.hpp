// SPDX-License-Identifier: MIT
#pragma once

#include <map>
#include <memory>
#include <set>
#include <vector>

#include "skyobs/slam/keyframe.hpp"
#include "skyobs/slam/map_point.hpp"

namespace skyobs::slam {

/// The SLAM map: keyframes and map points (owned, addressed by increasing ids so that every
/// traversal is in a fixed order), their observations, and the covisibility graph of thesis
/// 3.3.1 (edge weight alpha_ij = number of shared map points, as [Mur-Artal 2015]) with its
/// spanning tree. Bad map points stay allocated (frames may still point to them) but are
/// detached from every keyframe.
class Map {
 public:
  /// [-] ORB-SLAM's covisibility threshold: an edge needs this many shared points.
  static constexpr int kCovisibilityThreshold = 15;

  KeyFrame* add_keyframe(Frame frame);
  MapPoint* add_point(const Eigen::Vector3d& p_M, long first_keyframe);

  /// Records that keypoint i of kf observes mp (both sides).
  /// @throws std::invalid_argument if the keypoint already observes another point.
  void add_observation(KeyFrame* kf, int i, MapPoint* mp);
  /// Removes mp's observation by kf; a point left with fewer than 2 observations turns bad.
  void erase_observation(KeyFrame* kf, MapPoint* mp);
  /// Detaches mp from every keyframe and flags it bad.
  void set_bad(MapPoint* mp);
  /// Fuses a duplicate (loop closing): every observation of `old` moves to `by` (dropped
  /// where the keyframe already observes `by`), then `old` turns bad. No-op if old == by.
  void replace(MapPoint* old, MapPoint* by);
  /// Removes a redundant keyframe (keyframe culling): its observations (points left with
  /// fewer than 2 turn bad), its covisibility edges (the neighbours' edges recomputed), and
  /// its place in the spanning tree: each child is re-parented to the candidate (kf's parent,
  /// then the children already re-parented) it shares most points with, in id order, or to
  /// kf's parent. The first keyframe (the gauge) and loop-edge keyframes stay.
  /// @return whether kf was removed (the pointer is then dangling).
  bool erase_keyframe(KeyFrame* kf);
  /// Records a loop closure between two keyframes: an edge of the essential graph.
  void add_loop_edge(long i, long j);
  /// Loop edges (i < j), ordered.
  const std::set<std::pair<long, long>>& loop_edges() const { return loop_edges_; }

  /// Recomputes kf's covisibility edges from its map points (both directions): edges with
  /// at least kCovisibilityThreshold shared points, or only the heaviest if none reaches it
  /// (ORB-SLAM's rule, which keeps the graph connected). On kf's first connection its
  /// spanning-tree parent becomes its heaviest neighbour.
  void update_connections(KeyFrame* kf);
  /// Recomputes the representative descriptor (the one with the least median Hamming
  /// distance to the others) and the viewing normal of mp from its observations.
  void update_point(MapPoint* mp);

  KeyFrame* keyframe(long id) const;
  MapPoint* point(long id) const;
  const std::map<long, std::unique_ptr<KeyFrame>>& keyframes() const { return keyframes_; }
  std::size_t num_keyframes() const { return keyframes_.size(); }
  /// Number of map points that are not bad.
  std::size_t num_points() const;
  /// Good map points, by id.
  std::vector<MapPoint*> points() const;
  /// Median depth of kf's map points in its camera frame (-1 if none).
  double median_depth(const KeyFrame& kf) const;
  /// Spanning-tree edges (parent, child), by child id.
  std::vector<std::pair<long, long>> spanning_tree() const;
  /// Covisibility edges (i, j, weight) with i < j, ordered.
  struct Edge {
    long i;
    long j;
    int weight;
  };
  std::vector<Edge> covisibility_edges() const;
  /// The connected components of the covisibility graph, each as its keyframe ids in
  /// ascending order, largest first (ties: by smallest id). A keyframe without any
  /// covisibility edge is a component of its own.
  std::vector<std::vector<long>> covisibility_components() const;
  /// ORB-SLAM's essential graph (Mur-Artal 2015 sec. III-D), on which a loop closure's pose
  /// graph is optimised: the spanning tree plus the covisibility edges of at least
  /// min_weight shared points (100 in ORB-SLAM), ordered, each edge once (i < j) with its
  /// covisibility weight, and the loop edges (with their covisibility weight).
  std::vector<Edge> essential_graph(int min_weight = 100) const;
  /// A number for MapPoint::first_visit, never returned before by this map.
  long new_pass() const { return ++passes_; }

 private:
  std::map<long, std::unique_ptr<KeyFrame>> keyframes_;
  std::map<long, std::unique_ptr<MapPoint>> points_;
  std::set<std::pair<long, long>> loop_edges_;
  long next_keyframe_ = 0;
  long next_point_ = 0;
  mutable long passes_ = 0;
};

}  // namespace skyobs::slam
