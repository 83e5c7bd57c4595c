// SPDX-License-Identifier: MIT
#include "skyobs/bridge_ros/gp_map_view.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <sensor_msgs/point_cloud2_iterator.h>

#include "skyobs/planner/fleet_planner.hpp"

namespace skyobs::bridge_ros {
namespace {

[[noreturn]] void invalid(const std::string& field, double value, const std::string& expected) {
  std::ostringstream s;
  s << "bridge_ros::GpMapViewConfig: " << field << " = " << value << ", expected " << expected;
  throw std::invalid_argument(s.str());
}

// Voxel indices k whose centres (k + 1/2) h lie in [lo, hi] (octomap's grid: keys are
// centred on half-integer multiples of the resolution).
std::pair<long, long> centre_range(double lo, double hi, double h) {
  return {static_cast<long>(std::ceil(lo / h - 0.5)), static_cast<long>(std::floor(hi / h - 0.5))};
}

}  // namespace

void GpMapViewConfig::validate() const {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(box_center[k])) invalid("box_center", box_center[k], "finite");
    if (!(box_size[k] > 0.0) || !std::isfinite(box_size[k])) {
      invalid("box_size", box_size[k], "finite and > 0");
    }
  }
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) invalid("voxel_size", voxel_size, "> 0");
  if (!std::isfinite(updraft_threshold)) {
    invalid("updraft_threshold", updraft_threshold, "finite");
  }
  if (!(color_w_max > updraft_threshold) || !std::isfinite(color_w_max)) {
    invalid("color_w_max", color_w_max, "finite and > updraft_threshold");
  }
  if (!(slice_resolution > 0.0) || !std::isfinite(slice_resolution)) {
    invalid("slice_resolution", slice_resolution, "> 0");
  }
  if (!(slice_margin >= 0.0) || !std::isfinite(slice_margin)) {
    invalid("slice_margin", slice_margin, ">= 0");
  }
  // Bound the work per slice and per octree (they are recomputed online).
  const double nx = (box_size.x() + 2 * slice_margin) / slice_resolution + 1;
  const double ny = (box_size.y() + 2 * slice_margin) / slice_resolution + 1;
  if (nx * ny > 1e6) invalid("slice points", nx * ny, "<= 1e6 (coarser slice_resolution)");
  const double top = box_center.z() + 0.5 * box_size.z();
  if (!std::isnan(octree_bottom) && !(octree_bottom < top && std::isfinite(octree_bottom))) {
    invalid("octree_bottom", octree_bottom,
            "NaN (the box's bottom) or finite and below the box's top");
  }
  const double height = std::isnan(octree_bottom) ? box_size.z() : top - octree_bottom;
  const double voxels = box_size.x() * box_size.y() * height / std::pow(voxel_size, 3);
  if (voxels > 4e6) invalid("octree voxels", voxels, "<= 4e6 (larger voxel_size)");
}

GpMapView::GpMapView(const GpMapViewConfig& config) : config_(config) {
  config_.validate();
}

void GpMapView::set_model(const gp_model_t& model) {
  auto gps = planner::gaussian_processes_from_model(model);
  wind_ = std::make_unique<planner::GpWindModel>(gps[0], gps[1], gps[2]);
  gps_ = std::move(gps);
  model_utime_ = model.utime;
}

Eigen::Vector3d GpMapView::mean_wind(const Eigen::Vector3d& p_W, double t) const {
  if (!wind_) return Eigen::Vector3d::Zero();
  return wind_->mean_wind(p_W, t);
}

sensor_msgs::PointCloud2 GpMapView::slice(double altitude, double t, const ros::Time& stamp) const {
  if (!has_model()) throw std::logic_error("bridge_ros::GpMapView::slice: no GP model yet");
  const double h = config_.slice_resolution;
  const Eigen::Vector3d lo = config_.box_center - 0.5 * config_.box_size;
  const double x0 = lo.x() - config_.slice_margin;
  const double y0 = lo.y() - config_.slice_margin;
  const int nx =
      static_cast<int>(std::floor((config_.box_size.x() + 2 * config_.slice_margin) / h)) + 1;
  const int ny =
      static_cast<int>(std::floor((config_.box_size.y() + 2 * config_.slice_margin) / h)) + 1;

  sensor_msgs::PointCloud2 cloud;
  cloud.header.frame_id = config_.frame_id;
  cloud.header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2Fields(
      5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "w", 1, sensor_msgs::PointField::FLOAT32, "w_std", 1,
      sensor_msgs::PointField::FLOAT32);
  modifier.resize(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  cloud.is_dense = true;  // no invalid (NaN) points
  // An unorganised cloud of nx * ny points (rviz and PCL read either layout).
  sensor_msgs::PointCloud2Iterator<float> ix(cloud, "x"), iy(cloud, "y"), iz(cloud, "z"),
      iw(cloud, "w"), is(cloud, "w_std");
  const gp::GaussianProcess& gp_w = gps_[2];
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j, ++ix, ++iy, ++iz, ++iw, ++is) {
      const double x = x0 + i * h;
      const double y = y0 + j * h;
      gp::Input input;
      input << x, y, altitude, t;
      const gp::GaussianProcess::Prediction w = gp_w.predict(input);  // thesis eq. 1.2
      *ix = static_cast<float>(x);
      *iy = static_cast<float>(y);
      *iz = static_cast<float>(altitude);
      *iw = static_cast<float>(w.mean);
      *is = static_cast<float>(std::sqrt(w.variance));
    }
  }
  return cloud;
}

octomap::ColorOcTreeNode::Color GpMapView::color_for_updraft(double w) const {
  const double s = std::clamp(
      (w - config_.updraft_threshold) / (config_.color_w_max - config_.updraft_threshold), 0.0,
      1.0);
  return octomap::ColorOcTreeNode::Color(255, static_cast<std::uint8_t>(std::lround(255 * (1 - s))),
                                         0);
}

std::unique_ptr<octomap::ColorOcTree> GpMapView::build_octree() const {
  if (!has_model()) throw std::logic_error("bridge_ros::GpMapView::build_octree: no GP model yet");
  const double h = config_.voxel_size;
  auto tree = std::make_unique<octomap::ColorOcTree>(h);
  const Eigen::Vector3d lo = config_.box_center - 0.5 * config_.box_size;
  const Eigen::Vector3d hi = config_.box_center + 0.5 * config_.box_size;
  const auto [i0, i1] = centre_range(lo.x(), hi.x(), h);
  const auto [j0, j1] = centre_range(lo.y(), hi.y(), h);
  const double bottom = std::isnan(config_.octree_bottom) ? lo.z() : config_.octree_bottom;
  const auto [k0, k1] = centre_range(bottom, hi.z(), h);
  const double t = 1e-6 * static_cast<double>(model_utime_);
  for (long i = i0; i <= i1; ++i) {
    for (long j = j0; j <= j1; ++j) {
      for (long k = k0; k <= k1; ++k) {
        const Eigen::Vector3d p((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h);
        const double w = wind_->mean_wind(p, t).z();
        const bool updraft = w > config_.updraft_threshold;
        const octomap::point3d centre(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                      static_cast<float>(p.z()));
        tree->updateNode(centre, updraft, /*lazy_eval=*/true);
        if (updraft) {
          const auto c = color_for_updraft(w);
          tree->setNodeColor(centre.x(), centre.y(), centre.z(), c.r, c.g, c.b);
        }
      }
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

visualization_msgs::Marker GpMapView::octree_marker(const octomap::ColorOcTree& tree,
                                                    const ros::Time& stamp) const {
  visualization_msgs::Marker m;
  m.header.frame_id = config_.frame_id;
  m.header.stamp = stamp;
  m.ns = "gp_octomap";
  m.id = 0;
  m.type = visualization_msgs::Marker::CUBE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  const double h = tree.getResolution();
  m.scale.x = m.scale.y = m.scale.z = h;
  m.color.a = 1.0;
  m.color.r = m.color.g = m.color.b = 1.0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const auto c = it->getColor();
    std_msgs::ColorRGBA color;
    color.r = c.r / 255.0f;
    color.g = c.g / 255.0f;
    color.b = c.b / 255.0f;
    color.a = 0.6f;
    // A pruned leaf (all its children alike) covers several voxels: emit each of them.
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::lround(size / h)));
    const octomap::point3d corner =
        it.getCoordinate() - octomap::point3d(size / 2, size / 2, size / 2);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        for (int d = 0; d < n; ++d) {
          geometry_msgs::Point p;
          p.x = corner.x() + (a + 0.5) * h;
          p.y = corner.y() + (b + 0.5) * h;
          p.z = corner.z() + (d + 0.5) * h;
          m.points.push_back(p);
          m.colors.push_back(color);
        }
      }
    }
  }
  if (m.points.empty()) m.action = visualization_msgs::Marker::DELETE;
  return m;
}

}  // namespace skyobs::bridge_ros
