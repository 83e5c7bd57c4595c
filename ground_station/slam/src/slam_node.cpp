// SPDX-License-Identifier: MIT
#include "skyobs/slam/slam_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "skyobs/slam/stage_times.hpp"

namespace skyobs::slam {
namespace {

void to_pose(const Eigen::Isometry3d& X, double p[3], double q[4]) {
  const Eigen::Quaterniond quat(X.rotation());
  const Eigen::Quaterniond qn = quat.w() < 0.0 ? Eigen::Quaterniond(-quat.coeffs()) : quat;
  for (int i = 0; i < 3; ++i) p[i] = X.translation()[i];
  q[0] = qn.w();
  q[1] = qn.x();
  q[2] = qn.y();
  q[3] = qn.z();
}

Eigen::Isometry3d truth_pose(const camera_image_t& msg) {
  Eigen::Quaterniond q(msg.q_WC[0], msg.q_WC[1], msg.q_WC[2], msg.q_WC[3]);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (q.norm() > 0.0) X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(msg.p_WC[0], msg.p_WC[1], msg.p_WC[2]);
  return X;
}

int landmark_count(const KeyFrame& kf) {
  int n = 0;
  for (const MapPoint* mp : kf.frame().map_points) n += (mp != nullptr && !mp->bad()) ? 1 : 0;
  return n;
}

keyframe_pose_t pose_message(const KeyFrame& kf,
                             const std::map<std::int64_t, Eigen::Isometry3d>& truth) {
  keyframe_pose_t p{};
  p.keyframe_id = kf.id();
  p.utime = kf.frame().utime;
  to_pose(kf.X_MC(), p.p_MC, p.q_MC);
  const auto it = truth.find(kf.frame().utime);
  // Abort loudly: a keyframe is made only from an image whose truth was recorded first.
  if (it == truth.end())
    throw std::logic_error("SlamNode: no ground truth for keyframe " + std::to_string(kf.id()));
  to_pose(it->second, p.p_WC, p.q_WC);
  return p;
}

}  // namespace

void SlamNodeOptions::validate() const {
  if (graph_every < 1) {
    throw std::invalid_argument("SlamNodeOptions: graph_every " + std::to_string(graph_every) +
                                ", expected >= 1");
  }
  if (last_image_us >= 0 && last_image_us < first_image_us) {
    throw std::invalid_argument("SlamNodeOptions: last_image_us " + std::to_string(last_image_us) +
                                " before first_image_us " + std::to_string(first_image_us));
  }
  ranges.validate();
}

DecodedImage decode_image(const camera_image_t& msg, const PinholeCamera& camera) {
  DecodedImage d;
  int bytes_per_pixel = 0;
  if (msg.encoding == camera_image_t::ENCODING_MONO8) {
    bytes_per_pixel = 1;
  } else if (msg.encoding == camera_image_t::ENCODING_RGB8) {
    bytes_per_pixel = 3;
  } else {
    d.message = "encoding " + std::to_string(msg.encoding) + ", expected MONO8 (0) or RGB8 (1)";
    return d;
  }
  if (msg.width != camera.width || msg.height != camera.height) {
    d.message = "image " + std::to_string(msg.width) + "x" + std::to_string(msg.height) +
                " px, expected " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height);
    return d;
  }
  const std::int64_t row = static_cast<std::int64_t>(msg.width) * bytes_per_pixel;
  if (msg.step < row) {
    d.message = "step " + std::to_string(msg.step) + " B, expected >= " + std::to_string(row);
    return d;
  }
  const std::int64_t size = static_cast<std::int64_t>(msg.step) * msg.height;
  if (msg.num_bytes != size || static_cast<std::int64_t>(msg.data.size()) != size) {
    d.message = "num_bytes " + std::to_string(msg.num_bytes) + " (data " +
                std::to_string(msg.data.size()) +
                " B), expected step x height = " + std::to_string(size);
    return d;
  }
  // A read-only view of the message's pixels; cv::Mat has no const constructor.
  const cv::Mat view(msg.height, msg.width, bytes_per_pixel == 1 ? CV_8UC1 : CV_8UC3,
                     const_cast<std::uint8_t*>(msg.data.data()),
                     static_cast<std::size_t>(msg.step));
  if (bytes_per_pixel == 1) {
    d.image = view;
  } else {
    cv::cvtColor(view, d.image, cv::COLOR_RGB2GRAY);
  }
  d.ok = true;
  return d;
}

SlamNode::SlamNode(const SlamConfig& config, const SlamNodeOptions& options)
    : slam_(config), options_((options.validate(), options)) {}

const TrackResult& SlamNode::on_image(const camera_image_t& msg) {
  ++images_;
  last_utime_ = msg.utime;
  const DecodedImage d = decode_image(msg, slam_.config().camera);
  // The truth must be there before track() may make a keyframe of this image.
  if (d.ok) truth_[msg.utime] = truth_pose(msg);
  // A refused message still goes to the SLAM, as an empty image, so that its motion model
  // counts the missing frame.
  const bool was_initialised = slam_.initialised();
  last_ = slam_.track(msg.utime, d.ok ? d.image : cv::Mat());
  if (!d.ok) last_.message = d.message;
  // Keyframes are made of the image tracked, except the first two, the initialisation's
  // reference image and the one that completed it: before the map exists every truth stays.
  if (last_.new_keyframe || last_.status == TrackingStatus::kInitialised) {
    keyframes_made_ += slam_.map().num_keyframes() > 0 && !was_initialised
                           ? static_cast<int>(slam_.map().num_keyframes())
                           : 1;
  } else if (d.ok && was_initialised) {
    truth_.erase(msg.utime);
  }
  relocalisations_ += last_.relocalised ? 1 : 0;
  ++status_counts_[to_string(last_.status)];
  return last_;
}

bool SlamNode::fill_keyframe(std::int64_t utime, keyframe_t* msg) const {
  if (!last_.new_keyframe || slam_.map().num_keyframes() == 0) return false;
  // The keyframe of the last image is the newest one, unless culling removed it at once.
  const KeyFrame& kf = *slam_.map().keyframes().rbegin()->second;
  if (kf.frame().utime != last_utime_) return false;
  *msg = keyframe_t{};
  msg->utime = utime;
  msg->uav_id = options_.uav_id;
  msg->pose = pose_message(kf, truth_);
  msg->landmark_count = landmark_count(kf);
  return true;
}

bool SlamNode::graph_due() const {
  if (options_.last_image_us >= 0 && last_utime_ == options_.last_image_us) return true;
  return keyframes_made_ - keyframes_at_last_graph_ >= options_.graph_every;
}

bool SlamNode::fill_graph(std::int64_t utime, covisibility_graph_t* msg) {
  if (!graph_due()) return false;
  *msg = covisibility_graph_t{};
  msg->utime = utime;
  msg->uav_id = options_.uav_id;
  msg->parallax_hist_max = options_.ranges.parallax_max;
  msg->distance_hist_max = options_.ranges.distance_max;
  msg->observations_hist_max = options_.ranges.observations_max;
  msg->saliency_hist_max = options_.ranges.saliency_max;
  msg->graph_id = next_graph_id_++;
  keyframes_at_last_graph_ = keyframes_made_;
  const Map& map = slam_.map();
  for (const auto& [id, kf] : map.keyframes()) msg->keyframes.push_back(pose_message(*kf, truth_));
  msg->num_keyframes = static_cast<std::int32_t>(msg->keyframes.size());
  for (const CovisibilityEdgeFeatures& f :
       covisibility_edge_features(map, slam_.vocabulary(), options_.ranges)) {
    covisibility_edge_t e{};
    e.keyframe_i = f.i;
    e.keyframe_j = f.j;
    e.weight = f.weight;
    std::copy(f.parallax.begin(), f.parallax.end(), e.parallax_hist);
    std::copy(f.distance.begin(), f.distance.end(), e.distance_hist);
    std::copy(f.observations.begin(), f.observations.end(), e.observations_hist);
    std::copy(f.saliency.begin(), f.saliency.end(), e.saliency_hist);
    e.overlap_area = 0.0;
    msg->edges.push_back(e);
  }
  msg->num_edges = static_cast<std::int32_t>(msg->edges.size());
  return true;
}

void wire_slam_node(dsaam::Node& node, SlamNode& slam, const SlamFlows& flows,
                    SlamTrackProbe on_track, SlamGraphProbe on_graph) {
  const dsaam::OutputOptions out{slam.options().first_image_us, dsaam::FlowType::kEvent, {}};
  const auto keyframes = node.publish_event<keyframe_t>(flows.keyframes, out);
  const auto graphs = node.publish_event<covisibility_graph_t>(flows.graph, out);
  node.subscribe<camera_image_t>(
      flows.images,
      [&node, &slam, keyframes, graphs, track_probe = std::move(on_track),
       graph_probe = std::move(on_graph)](const camera_image_t& msg, dsaam::Time t, dsaam::Time) {
        const auto t0 = std::chrono::steady_clock::now();
        const double cpu0 = thread_cpu_seconds();
        slam.on_image(msg);
        if (track_probe) {
          track_probe(msg, slam,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                      thread_cpu_seconds() - cpu0);
        }
        keyframe_t kf;
        if (slam.fill_keyframe(t, &kf)) node.emit(keyframes, kf);
        covisibility_graph_t graph;
        if (slam.fill_graph(t, &graph)) {
          if (graph_probe) graph_probe(graph, slam);
          node.emit(graphs, graph);
        }
      });
}

}  // namespace skyobs::slam
