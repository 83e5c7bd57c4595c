// SPDX-License-Identifier: MIT
#pragma once

#include <map>
#include <set>
#include <utility>
#include <vector>

#include "skyobs/slam/frame.hpp"

namespace skyobs::slam {

/// A frame kept in the map (ORB-SLAM's KeyFrame): its features, pose and map-point
/// associations (in `frame`), its covisibility edges and its place in the spanning tree.
class KeyFrame {
 public:
  KeyFrame(long id, Frame frame) : id_(id), frame_(std::move(frame)) {}

  long id() const { return id_; }
  const Frame& frame() const { return frame_; }
  /// Pose of the map in the camera frame; X_MC() its inverse.
  const Eigen::Isometry3d& X_CM() const { return frame_.X_CM; }
  Eigen::Isometry3d X_MC() const { return frame_.X_CM.inverse(); }
  void set_X_CM(const Eigen::Isometry3d& X_CM) { frame_.X_CM = X_CM; }
  MapPoint* map_point(std::size_t i) const { return frame_.map_points[i]; }

  /// Covisibility: neighbour keyframe id -> number of shared map points, for the edges
  /// kept by Map::update_connections (weight >= the threshold, or the best one).
  const std::map<long, int>& connections() const { return connections_; }
  /// Neighbour ids by decreasing weight (ties by increasing id), at most n (n < 0: all).
  std::vector<long> best_covisible(int n) const;
  int weight(long other) const {
    const auto it = connections_.find(other);
    return it == connections_.end() ? 0 : it->second;
  }
  /// Spanning tree: parent id (-1 for the root and before the first connection), children.
  long parent() const { return parent_; }
  const std::set<long>& children() const { return children_; }

 private:
  friend class Map;
  long id_;
  Frame frame_;
  std::map<long, int> connections_;
  std::vector<std::pair<int, long>> ordered_;  // (-weight, id), sorted
  long parent_ = -1;
  std::set<long> children_;
};

}  // namespace skyobs::slam
