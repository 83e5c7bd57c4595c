// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/crop_snapshot.hpp"

#include <exception>
#include <stdexcept>
#include <vector>

#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/hessian_baseline.hpp"
#include "skyobs/slam/sim3.hpp"
#include "skyobs/slam/trajectory_error.hpp"

namespace skyobs::mission {
namespace {

// The map's bundle adjustment as plain values (keyframes in `index` order), aligned by `a`.
error_model::BundleAdjustmentDescription bundle_adjustment_of(const slam::MonocularSlam& slam,
                                                              const std::map<long, int>& index,
                                                              const slam::Sim3& a) {
  const slam::Map& map = slam.map();
  const slam::PinholeCamera& cam = slam.config().camera;
  error_model::BundleAdjustmentDescription ba;
  ba.intrinsics.fx = cam.fx;
  ba.intrinsics.fy = cam.fy;
  ba.intrinsics.cx = cam.cx;
  ba.intrinsics.cy = cam.cy;
  ba.pixel_sigma = 1.0;
  ba.map_to_world.scale = a.s;
  ba.map_to_world.R_WM = a.R;
  ba.map_to_world.p_WM = a.t;
  ba.keyframes.resize(index.size());
  for (const auto& [id, k] : index) {
    const Eigen::Isometry3d X_CM = map.keyframe(id)->X_MC().inverse();
    ba.keyframes[static_cast<std::size_t>(k)].R_CM = X_CM.linear();
    ba.keyframes[static_cast<std::size_t>(k)].p_CM = X_CM.translation();
  }
  // Landmarks by id (the map's order), each with its observations in keyframes of the map.
  std::map<long, const slam::MapPoint*> points;
  for (const auto& [id, kf] : map.keyframes()) {
    for (const slam::MapPoint* mp : kf->frame().map_points) {
      if (mp != nullptr && !mp->bad()) points.emplace(mp->id(), mp);
    }
  }
  for (const auto& [pid, mp] : points) {
    std::vector<error_model::BaObservation> obs;
    for (const auto& [kf_id, i] : mp->observations()) {
      const auto k = index.find(kf_id);
      if (k == index.end()) continue;
      const slam::Frame& f = map.keyframe(kf_id)->frame();
      error_model::BaObservation o;
      o.keyframe = k->second;
      o.uv = f.pixel(static_cast<std::size_t>(i));
      o.sigma = std::sqrt(f.sigma2(static_cast<std::size_t>(i)));
      obs.push_back(o);
    }
    if (obs.size() < 2) continue;  // a landmark seen once adds no information on the poses
    const int point = static_cast<int>(ba.p_M_points.size());
    ba.p_M_points.push_back(mp->p_M());
    for (error_model::BaObservation& o : obs) {
      o.point = point;
      ba.observations.push_back(o);
    }
  }
  return ba;
}

}  // namespace

CropGraphSampleResult crop_graph_sample(const slam::MonocularSlam& slam,
                                        const std::map<std::int64_t, Eigen::Isometry3d>& truth,
                                        bool hessian_baseline, int baseline_max_keyframes) {
  CropGraphSampleResult out;
  const slam::Map& map = slam.map();
  std::map<long, int> index;
  std::vector<Eigen::Vector3d> p_M, p_W;
  for (const auto& [id, kf] : map.keyframes()) {
    const auto it = truth.find(kf->frame().utime);
    if (it == truth.end()) {
      throw std::logic_error("CropGraphSample: no ground truth for keyframe " + std::to_string(id));
    }
    index[id] = static_cast<int>(p_M.size());
    p_M.push_back(kf->X_MC().translation());
    p_W.push_back(it->second.translation());
  }
  if (p_M.size() < 3) {
    out.message = std::to_string(p_M.size()) + " keyframes, expected >= 3 to align the map on W";
    return out;
  }
  // The alignment. Positions alone (Umeyama, as the ATE) leave the rotation about the line
  // of a straight leg's keyframes nearly free, and a camera turned about it sees past the
  // ground; so, once the scale s is known from the positions, each keyframe adds a point one
  // map unit along its optical axis, matched to the point s metres along the true axis, and
  // the similarity is fitted again to both sets (the camera attitudes then fix the rotation).
  const double s = slam::absolute_trajectory_error(p_M, p_W).scale;
  std::vector<Eigen::Vector3d> q_M = p_M, q_W = p_W;
  for (const auto& [id, kf] : map.keyframes()) {
    const int k = index.at(id);
    q_M.push_back(p_M[k] + kf->X_MC().linear().col(2));
    q_W.push_back(p_W[k] + s * truth.at(kf->frame().utime).linear().col(2));
  }
  const slam::Sim3 a = slam::align_sim3(q_M, q_W);
  // X_WM as a similarity: p_W = s R_WM p_M + t.
  auto to_W = [&a](const Eigen::Vector3d& p) -> Eigen::Vector3d { return a.s * a.R * p + a.t; };
  auto pose_W = [&](const slam::KeyFrame& kf) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = a.R * kf.X_MC().linear();
    X.translation() = to_W(kf.X_MC().translation());
    return X;
  };
  for (std::size_t k = 0; k < p_M.size(); ++k) {
    out.sample.p_WK_estimate.push_back(to_W(p_M[k]));
    out.sample.p_WK_truth.push_back(p_W[k]);
  }
  const slam::PinholeCamera& cam = slam.config().camera;
  error_model::CameraIntrinsics intrinsics;
  intrinsics.fx = cam.fx;
  intrinsics.fy = cam.fy;
  intrinsics.cx = cam.cx;
  intrinsics.cy = cam.cy;
  intrinsics.width = cam.width;
  intrinsics.height = cam.height;
  for (const slam::Map::Edge& e : map.covisibility_edges()) {
    const slam::KeyFrame& ki = *map.keyframe(e.i);
    const slam::KeyFrame& kj = *map.keyframe(e.j);
    error_model::EdgeRawData raw;
    raw.X_WCi = pose_W(ki);
    raw.X_WCj = pose_W(kj);
    raw.intrinsics = intrinsics;
    for (const slam::MapPoint* mp : ki.frame().map_points) {
      if (mp == nullptr || mp->bad() || mp->observations().count(e.j) == 0) continue;
      error_model::CovisibleLandmark l;
      l.p_WL = to_W(mp->p_M());
      l.num_observations = mp->num_observations();
      l.saliency = slam.saliency(*mp);
      raw.landmarks.push_back(l);
    }
    try {
      const error_model::EdgeFeatures f = error_model::compute_edge_features(raw);
      out.sample.edges.push_back(
          error_model::CovisibilityEdge{index.at(e.i), index.at(e.j), f.to_vector()});
    } catch (const std::invalid_argument&) {
      ++out.dropped_edges;
    }
  }
  // The sample is the largest component of the graph: a keyframe the map left without
  // covisible neighbours, or a part cut off by the dropped edges (a distorted map whose
  // aligned footprints miss the ground: on the ring, 2172 of them at 1795 keyframes),
  // has no resistance distance to the rest and would make the whole sample invalid.
  const std::vector<int> renumbered = error_model::keep_largest_component(&out.sample);
  for (auto it = index.begin(); it != index.end();) {
    const int k = renumbered.at(static_cast<std::size_t>(it->second));
    if (k < 0) {
      it = index.erase(it);
      ++out.dropped_keyframes;
    } else {
      (it++)->second = k;
    }
  }
  try {
    error_model::validate(out.sample, error_model::EdgeFeatures::kSize);
    out.ok = true;
  } catch (const std::invalid_argument& e) {
    out.message = e.what();
  }
  if (out.ok && hessian_baseline && out.sample.num_keyframes() > baseline_max_keyframes) {
    out.baseline_message =
        "Hessian baseline skipped: " + std::to_string(out.sample.num_keyframes()) +
        " keyframes, more than the " + std::to_string(baseline_max_keyframes) +
        " allowed (its dense inverse costs n^3)";
  } else if (out.ok && hessian_baseline) {
    try {
      out.sample.baseline_sigma =
          error_model::compute_hessian_baseline(bundle_adjustment_of(slam, index, a)).sigma();
      out.baseline = true;
    } catch (const std::exception& e) {  // invalid_argument or runtime_error: named, not fatal
      out.baseline_message = e.what();
    }
  }
  return out;
}

}  // namespace skyobs::mission
