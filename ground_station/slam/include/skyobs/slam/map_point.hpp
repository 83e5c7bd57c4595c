// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <map>

#include <Eigen/Core>

namespace skyobs::slam {

/// A landmark of the map (ORB-SLAM's MapPoint): a 3D position, the keyframes that observe
/// it, a representative descriptor, and the counters of the culling test.
class MapPoint {
 public:
  MapPoint(long id, const Eigen::Vector3d& p_M, long first_keyframe)
      : id_(id), first_keyframe_(first_keyframe), p_M_(p_M) {}

  long id() const { return id_; }
  long first_keyframe() const { return first_keyframe_; }
  const Eigen::Vector3d& p_M() const { return p_M_; }
  void set_p_M(const Eigen::Vector3d& p_M) { p_M_ = p_M; }
  /// Observing keyframe id -> keypoint index in it, ordered by keyframe id.
  const std::map<long, int>& observations() const { return observations_; }
  int num_observations() const { return static_cast<int>(observations_.size()); }
  const std::array<std::uint8_t, 32>& descriptor() const { return descriptor_; }
  void set_descriptor(const std::uint8_t* d) { std::copy(d, d + 32, descriptor_.begin()); }
  /// [-] mean unit vector from the observing cameras to the point.
  const Eigen::Vector3d& normal() const { return normal_; }
  bool bad() const { return bad_; }
  /// Pyramid level of the point in its first observation and its distance to that camera:
  /// the scale at which it is predicted elsewhere (ORB-SLAM's PredictScale).
  int reference_level() const { return reference_level_; }
  double reference_distance() const { return reference_distance_; }
  /// The level at which the point should appear at `distance` [same unit as the map].
  int predict_level(double distance, double scale_factor, int num_levels) const;

  /// Culling counters (ORB-SLAM's IncreaseVisible/IncreaseFound): the point fell in the
  /// frustum of a tracked frame; it was matched there and survived the pose optimisation.
  void increase_visible() { ++visible_; }
  void increase_found() { ++found_; }
  /// found / visible.
  double found_ratio() const { return visible_ > 0 ? static_cast<double>(found_) / visible_ : 0.0; }
  /// Gathering the points of several keyframes without duplicates (ORB-SLAM's
  /// mnTrackReferenceForFrame, in place of a set of ids): true the first time it is called
  /// with `pass`, false after. A pass comes from Map::new_pass(), unique to one gathering.
  bool first_visit(long pass) const {
    if (pass_ == pass) return false;
    pass_ = pass;
    return true;
  }

 private:
  friend class Map;
  long id_;
  long first_keyframe_;
  Eigen::Vector3d p_M_;
  std::map<long, int> observations_;
  std::array<std::uint8_t, 32> descriptor_{};
  Eigen::Vector3d normal_ = Eigen::Vector3d::Zero();
  int reference_level_ = 0;
  double reference_distance_ = 0.0;
  int visible_ = 1;
  int found_ = 1;
  bool bad_ = false;
  mutable long pass_ = -1;  // the last pass of first_visit
};

}  // namespace skyobs::slam
