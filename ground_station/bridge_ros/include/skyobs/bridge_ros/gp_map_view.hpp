// SPDX-License-Identifier: MIT
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <octomap/ColorOcTree.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/Marker.h>
#include <Eigen/Core>

#include <skyobs/gp_model_t.hpp>

#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/planner/gp_models.hpp"

namespace skyobs::bridge_ros {

/// Where and how finely the GP map is sampled for display.
struct GpMapViewConfig {
  Eigen::Vector3d box_center = Eigen::Vector3d(0.0, 0.0, 1000.0);  ///< [m] [ENU] mission box
  Eigen::Vector3d box_size = Eigen::Vector3d(400.0, 400.0, 20.0);  ///< [m] edge lengths
  double voxel_size = 10.0;                                        ///< [m] octree resolution
  double updraft_threshold = 0.5;  ///< [m/s] a voxel is occupied where mean w exceeds it
  double color_w_max = 3.0;        ///< [m/s] w at which the colour scales saturate
  double slice_resolution = 10.0;  ///< [m] grid step of the horizontal slices
  double slice_margin = 100.0;     ///< [m] how far the slices extend beyond the box in x, y
  /// [m] bottom of the octree; NaN: the box's bottom. The bridge lowers it to the fleet's
  /// start altitude: the goal box of eq. 1.9 is a thin layer (20 m) above where the UAVs
  /// fly most of the mission, and the operator wants to see the updrafts they climb in.
  double octree_bottom = std::numeric_limits<double>::quiet_NaN();
  std::string frame_id = "world";

  /// @throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
};

/// The wind map of gs/mapper (a gp_model_t snapshot: the three GPs u, v, w of thesis 1.2)
/// as ROS data: horizontal slices of the vertical wind with their uncertainty, and an
/// OctoMap ColorOcTree of the updrafts over the mission box. No transport: the caller
/// publishes what it returns.
class GpMapView {
 public:
  /// @throws std::invalid_argument if `config` is invalid.
  explicit GpMapView(const GpMapViewConfig& config);

  /// Adopts a new snapshot (rebuilds the three posteriors, O(n^3)).
  /// @throws std::invalid_argument on a snapshot with bad hyperparameters.
  void set_model(const gp_model_t& model);
  bool has_model() const { return !gps_.empty(); }
  /// [us] utime of the snapshot in use (0 before the first).
  std::int64_t model_utime() const { return model_utime_; }

  /// [m/s] [ENU] posterior mean wind at `p_W` and time `t` [s] (thesis eq. 1.2); zero
  /// before the first snapshot.
  Eigen::Vector3d mean_wind(const Eigen::Vector3d& p_W, double t) const;

  /// The horizontal slice z = `altitude` [m] over the box (plus the margin) at time `t`
  /// [s]: a grid of points with float32 fields x, y, z, w (posterior mean of the vertical
  /// wind [m/s]) and w_std (its posterior standard deviation [m/s]), row-major in x then
  /// y. Stamped `stamp`. @pre has_model().
  sensor_msgs::PointCloud2 slice(double altitude, double t, const ros::Time& stamp) const;

  /// The ColorOcTree of the box (from octree_bottom up) at the snapshot's time: one voxel of
  /// `voxel_size` per cell of octomap's grid whose centre lies in that volume, occupied
  /// where the mean w exceeds `updraft_threshold`, free elsewhere; occupied voxels are
  /// coloured by w (color_for_updraft). @pre has_model().
  std::unique_ptr<octomap::ColorOcTree> build_octree() const;

  /// The occupied leaves of `tree` as one CUBE_LIST marker (namespace "gp_octomap", id 0)
  /// with a colour per cube; a DELETE of that marker when none is occupied (rviz rejects an
  /// empty CUBE_LIST).
  visualization_msgs::Marker octree_marker(const octomap::ColorOcTree& tree,
                                           const ros::Time& stamp) const;

  /// Yellow at the threshold to red at color_w_max (clamped), as 8-bit RGB.
  octomap::ColorOcTreeNode::Color color_for_updraft(double w) const;

  const GpMapViewConfig& config() const { return config_; }

 private:
  GpMapViewConfig config_;
  std::vector<gp::GaussianProcess> gps_;
  std::unique_ptr<planner::GpWindModel> wind_;
  std::int64_t model_utime_ = 0;
};

}  // namespace skyobs::bridge_ros
