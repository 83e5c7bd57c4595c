// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <skyobs/camera_image_t.hpp>
#include <skyobs/covisibility_graph_t.hpp>
#include <skyobs/keyframe_t.hpp>

#include "dsaam/node.hpp"
#include "dsaam/time.hpp"
#include "skyobs/slam/edge_features.hpp"
#include "skyobs/slam/monocular_slam.hpp"

namespace skyobs::slam {

/// Flow names of gs/slam (data flow of the crop mission: docs/architecture.md).
struct SlamFlows {
  std::string images = "camera/image";            ///< in:  camera_image_t, at the camera rate
  std::string keyframes = "slam/keyframe";        ///< out: keyframe_t, observation flow
  std::string graph = "slam/covisibility_graph";  ///< out: covisibility_graph_t, observation flow
};

/// Settings of the SLAM node.
struct SlamNodeOptions {
  int uav_id = 0;         ///< [-] copied into the outputs
  int graph_every = 100;  ///< [keyframes] a graph every this many new keyframes (thesis 3.5.1)
  dsaam::Time first_image_us = 0;  ///< [us] timestamp of the first image: the outputs start there
  /// [us] timestamp of the last image: its graph message is always a full one (the map at the
  /// end of the mission). Negative: no final graph.
  dsaam::Time last_image_us = -1;
  EdgeFeatureRanges ranges;  ///< histogram ranges of the graph's edges

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// An image message checked against the camera and viewed as a cv::Mat (no copy for MONO8;
/// RGB8 is converted to grey).
struct DecodedImage {
  bool ok = false;
  std::string message;  ///< why the message was refused (empty when ok)
  cv::Mat image;        ///< CV_8UC1, the camera's size (empty when refused)
};

/// Checks a camera_image_t: the camera's width and height, a known encoding, step at least
/// width x bytes per pixel, num_bytes = step x height = data size. Never throws.
DecodedImage decode_image(const camera_image_t& msg, const PinholeCamera& camera);

/// gs/slam's state between DSAAM callbacks: MonocularSlam fed with image messages, and what
/// the outputs carry. The ground-truth pose of each image (evaluation only: the SLAM never
/// sees it) is kept for the images that made keyframes, to be published beside the estimate.
///
/// A keyframe (or a graph) is made at an image that cannot be known in advance, so both
/// outputs are event flows (thesis 2.6.2): a message leaves only when the image made one, at
/// the image's timestamp, after it was tracked; in between, DSAAM's grants tell a sink that
/// nothing comes before the next image.
class SlamNode {
 public:
  /// @throws std::invalid_argument on a bad config or options; std::runtime_error if the
  /// vocabulary cannot be read.
  SlamNode(const SlamConfig& config, const SlamNodeOptions& options);

  /// Tracks one image message. Bad messages (wrong size or encoding, inconsistent sizes)
  /// give kBadImage, blank ones kTooFewFeatures; a pose jump loses tracking, and the SLAM
  /// relocalises when the camera sees mapped ground again. Never throws on bad input.
  const TrackResult& on_image(const camera_image_t& msg);

  /// The keyframe_t of the last image, stamped `utime`; false (msg untouched) when the image
  /// made no keyframe.
  bool fill_keyframe(std::int64_t utime, keyframe_t* msg) const;
  /// True when the last image completes graph_every new keyframes, or is the last one.
  bool graph_due() const;
  /// The covisibility_graph_t of the last image when graph_due(): the whole graph, with the
  /// current poses and the edge features (covisibility_edge_features); false (msg untouched)
  /// otherwise. overlap_area is 0: the map frame has no ground plane (the error-model
  /// snapshots compute it in W).
  bool fill_graph(std::int64_t utime, covisibility_graph_t* msg);

  const MonocularSlam& slam() const { return slam_; }
  /// The end of the stream: MonocularSlam::finish (a handed-over global BA merged).
  void finish() { slam_.finish(); }
  const SlamNodeOptions& options() const { return options_; }
  const TrackResult& last() const { return last_; }
  /// Ground-truth camera pose of each image that made a keyframe, by image utime.
  const std::map<std::int64_t, Eigen::Isometry3d>& truth() const { return truth_; }
  /// Images per tracking status so far (to_string(status) -> count).
  const std::map<std::string, int>& status_counts() const { return status_counts_; }
  int images() const { return images_; }
  int relocalisations() const { return relocalisations_; }
  /// Keyframes made so far, culled ones included (the initialisation makes two at once, of
  /// which the keyframe flow carries the second).
  int keyframes_made() const { return keyframes_made_; }
  std::int64_t graphs_published() const { return next_graph_id_; }

 private:
  MonocularSlam slam_;
  SlamNodeOptions options_;
  TrackResult last_;
  std::int64_t last_utime_ = -1;
  std::map<std::int64_t, Eigen::Isometry3d> truth_;
  std::map<std::string, int> status_counts_;
  int images_ = 0;
  int relocalisations_ = 0;
  int keyframes_made_ = 0;  // keyframes made so far (culled ones included)
  int keyframes_at_last_graph_ = 0;
  std::int64_t next_graph_id_ = 0;
};

/// Told after each image was tracked (on the node's thread), with the wall time and the CPU
/// time of this thread [s] that tracking took: for the mission's timing and analysis only,
/// no result depends on them.
using SlamTrackProbe = std::function<void(const camera_image_t& msg, const SlamNode& node,
                                          double wall_s, double cpu_s)>;
/// Told after each full graph was filled, before it leaves (snapshots).
using SlamGraphProbe = std::function<void(const covisibility_graph_t& graph, const SlamNode& node)>;

/// Declares gs/slam's flows on `node`, each calling `slam` (which must outlive the run):
///  - images in, into SlamNode::on_image();
///  - keyframes out, then graph out: event flows, emitted from the image's callback at its
///    timestamp when the image made a keyframe or completed a graph.
/// @throws dsaam::TopologyError on a duplicate flow.
void wire_slam_node(dsaam::Node& node, SlamNode& slam, const SlamFlows& flows = {},
                    SlamTrackProbe on_track = {}, SlamGraphProbe on_graph = {});

}  // namespace skyobs::slam
