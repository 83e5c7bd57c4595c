// SPDX-License-Identifier: MIT
#include "skyobs/slam/monocular_slam.hpp"

#include <algorithm>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "skyobs/slam/matcher.hpp"

namespace skyobs::slam {
namespace {

// The pose of one frame step out of a motion over `steps` frames (rotation angle and
// translation divided evenly: exact for a screw motion of small rotation).
Eigen::Isometry3d fraction(const Eigen::Isometry3d& X, int steps) {
  const Eigen::AngleAxisd aa(X.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(aa.angle() / steps, aa.axis()).toRotationMatrix();
  out.translation() = X.translation() / steps;
  return out;
}

void drop_outliers(Frame* f) {
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (f->outliers[i]) {
      f->map_points[i] = nullptr;
      f->outliers[i] = false;
    }
  }
}

}  // namespace

const char* to_string(TrackingStatus s) {
  switch (s) {
    case TrackingStatus::kInitialising:
      return "initialising";
    case TrackingStatus::kInitialised:
      return "initialised";
    case TrackingStatus::kTracking:
      return "tracking";
    case TrackingStatus::kLost:
      return "lost";
    case TrackingStatus::kBadImage:
      return "bad_image";
    case TrackingStatus::kTooFewFeatures:
      return "too_few_features";
  }
  return "?";
}

void SlamConfig::validate() const {
  camera.validate();
  orb.validate();
  initializer.validate();
  local_mapper.validate();
  loop_closer.validate();
  auto fail = [](const std::string& what) { throw std::invalid_argument("SlamConfig: " + what); };
  if (!(init_window > 0.0))
    fail("init_window " + std::to_string(init_window) + " px, expected > 0");
  if (init_min_matches < initializer.min_triangulated)
    fail("init_min_matches " + std::to_string(init_min_matches) +
         ", expected >= initializer.min_triangulated");
  if (!(track_radius > 0.0))
    fail("track_radius " + std::to_string(track_radius) + " px, expected > 0");
  if (!(local_map_radius > 0.0))
    fail("local_map_radius " + std::to_string(local_map_radius) + " px, expected > 0");
  if (min_tracked < 10) fail("min_tracked " + std::to_string(min_tracked) + ", expected >= 10");
  if (!(keyframe_ratio > 0.0 && keyframe_ratio <= 1.0))
    fail("keyframe_ratio " + std::to_string(keyframe_ratio) + ", expected in (0, 1]");
  if (max_keyframe_interval < 1)
    fail("max_keyframe_interval " + std::to_string(max_keyframe_interval) + ", expected >= 1");
  if (optimizer.dense_schur_max_keyframes < 0)
    fail("optimizer.dense_schur_max_keyframes " +
         std::to_string(optimizer.dense_schur_max_keyframes) + ", expected >= 0");
  if (local_keyframe_neighbours < 0)
    fail("local_keyframe_neighbours " + std::to_string(local_keyframe_neighbours) +
         ", expected >= 0");
  if (local_map_max_keyframes < 0)
    fail("local_map_max_keyframes " + std::to_string(local_map_max_keyframes) +
         ", expected >= 0 (0: no cap)");
  if (!(culling_redundancy > 0.0 && culling_redundancy <= 1.0))
    fail("culling_redundancy " + std::to_string(culling_redundancy) + ", expected in (0, 1]");
  if (min_features < 10) fail("min_features " + std::to_string(min_features) + ", expected >= 10");
}

MonocularSlam::MonocularSlam(const SlamConfig& config)
    : config_((config.validate(), config)),  // validated before any member uses it
      vocabulary_(Vocabulary::load(config.vocabulary_path)),
      extractor_(config.orb),
      local_mapper_(config.camera, config.local_mapper, config.optimizer),
      loop_closer_(config.camera, config.loop_closer, config.optimizer) {}

TrackResult MonocularSlam::track(std::int64_t utime, const cv::Mat& image) {
  TrackResult r;
  r.frame_id = next_frame_++;
  const PinholeCamera& cam = config_.camera;
  if (image.empty()) {
    r.status = TrackingStatus::kBadImage;
    r.message = "empty image";
  } else if (image.cols != cam.width || image.rows != cam.height) {
    r.status = TrackingStatus::kBadImage;
    r.message = "image " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                " px, expected " + std::to_string(cam.width) + "x" + std::to_string(cam.height);
  } else if (image.type() != CV_8UC1 && image.type() != CV_8UC3) {
    r.status = TrackingStatus::kBadImage;
    r.message = "image type " + std::to_string(image.type()) + ", expected CV_8UC1 or CV_8UC3";
  }
  if (r.status == TrackingStatus::kBadImage) {
    if (initialised()) ++skipped_;
    return r;
  }
  cv::Mat grey = image;
  if (image.type() == CV_8UC3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  Frame f;
  {
    ScopedCpuTimer timer(&times_.extraction);
    f = extractor_.extract(r.frame_id, utime, grey);
  }
  const int features = static_cast<int>(f.size());
  if (features < config_.min_features) {
    r.status = TrackingStatus::kTooFewFeatures;
    r.features = features;
    r.message =
        std::to_string(features) + " features, expected " + std::to_string(config_.min_features);
    if (initialised()) ++skipped_;
    return r;
  }
  TrackResult out;
  if (initialised()) {
    out = track_frame(std::move(f));  // times its stages itself
  } else {
    ScopedCpuTimer timer(&times_.initialisation);
    out = initialise(std::move(f));
  }
  out.frame_id = r.frame_id;
  out.features = features;
  return out;
}

void MonocularSlam::reset_initialisation(Frame* f) {
  prev_matched_.resize(f->size());
  for (std::size_t i = 0; i < f->size(); ++i) prev_matched_[i] = f->pixel(i);
  init_ref_ = std::move(*f);
}

TrackResult MonocularSlam::initialise(Frame f) {
  TrackResult r;
  r.status = TrackingStatus::kInitialising;
  if (!init_ref_) {
    reset_initialisation(&f);
    r.message = "initialisation reference";
    return r;
  }
  std::vector<int> matches;
  const int n = matcher::search_for_initialization(*init_ref_, f, config_.init_window, 0.9,
                                                   &prev_matched_, &matches);
  if (n < config_.init_min_matches) {
    r.message = "only " + std::to_string(n) + " matches with the reference: new reference";
    reset_initialisation(&f);
    return r;
  }
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<double> sigma2;
  std::vector<std::pair<int, int>> pairs;  // (keypoint in the reference, keypoint in f)
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (matches[i] < 0) continue;
    x1.push_back(init_ref_->pixel(i));
    x2.push_back(f.pixel(static_cast<std::size_t>(matches[i])));
    sigma2.push_back(init_ref_->sigma2(i));
    pairs.emplace_back(static_cast<int>(i), matches[i]);
  }
  const TwoViewResult tv =
      reconstruct_two_views(x1, x2, sigma2, config_.camera, config_.initializer);
  if (!tv.success) {
    r.message = tv.message;
    return r;
  }
  if (!create_initial_map(std::move(f), tv, pairs)) {
    r.message = tv.message + "; initial map rejected: new reference";
    return r;
  }
  r.status = TrackingStatus::kInitialised;
  r.message = tv.message;
  r.tracked = last_->tracked();
  r.new_keyframe = true;
  r.X_MC = last_->X_MC();
  return r;
}

bool MonocularSlam::create_initial_map(Frame f, const TwoViewResult& tv,
                                       const std::vector<std::pair<int, int>>& pairs) {
  Frame f0 = *init_ref_;
  f0.X_CM = Eigen::Isometry3d::Identity();
  for (Frame* g : {&f0, &f}) {
    std::fill(g->map_points.begin(), g->map_points.end(), nullptr);
    std::fill(g->outliers.begin(), g->outliers.end(), false);
  }
  f.X_CM = tv.X_C2C1;
  const long steps = std::max(1L, f.id - f0.id);
  const long frame_id = f.id;
  KeyFrame* k0 = add_keyframe(std::move(f0));
  KeyFrame* k1 = add_keyframe(std::move(f));
  for (std::size_t k = 0; k < tv.triangulated.size(); ++k) {
    if (!tv.triangulated[k]) continue;
    MapPoint* mp = map_.add_point(tv.p_C1[k], k0->id());
    map_.add_observation(k0, pairs[k].first, mp);
    map_.add_observation(k1, pairs[k].second, mp);
    map_.update_point(mp);
  }
  map_.update_connections(k0);
  map_.update_connections(k1);
  global_bundle_adjustment(&map_, config_.camera, 20, config_.optimizer);
  const double median = map_.median_depth(*k0);
  if (!(median > 0.0) || k1->frame().tracked() < config_.init_min_matches) {
    Frame current = k1->frame();
    map_ = Map();
    places_ = PlaceDatabase();
    reset_initialisation(&current);
    return false;
  }
  // Scale: median depth of the first keyframe 1 (ORB-SLAM's normalisation).
  const double scale = 1.0 / median;
  Eigen::Isometry3d X = k1->X_CM();
  X.translation() *= scale;
  k1->set_X_CM(X);
  for (MapPoint* mp : map_.points()) mp->set_p_M(mp->p_M() * scale);
  local_mapper_.add_recent(map_.points());
  init_ref_.reset();
  prev_matched_.clear();
  last_ = k1->frame();
  velocity_ = fraction(k1->X_CM(), static_cast<int>(steps));
  reference_ = k1;
  last_keyframe_frame_ = frame_id;
  skipped_ = 0;
  return true;
}

TrackResult MonocularSlam::track_frame(Frame f) {
  TrackResult r;
  const double cpu0 = thread_cpu_seconds();
  Eigen::Isometry3d predicted = last_->X_CM;
  for (int s = 0; s <= skipped_; ++s) predicted = velocity_ * predicted;
  f.X_CM = predicted;
  // Motion-model search; the camera of a gusty flight turns unpredictably by a degree or two
  // between images at 10 Hz (10-20 px), so a search that leaves too few inliers is redone
  // from the same prediction in a window three times as wide.
  const double radius = config_.track_radius * (lost_ ? 4.0 : 1.0) * (1 + skipped_);
  const int wanted = std::max(config_.min_tracked, last_->tracked() / 2);
  for (const double window : {radius, 3.0 * radius}) {
    std::fill(f.map_points.begin(), f.map_points.end(), nullptr);
    f.X_CM = predicted;
    if (matcher::search_from_last_frame(&f, *last_, config_.camera, window) < 10) continue;
    int inliers = 0;
    {
      ScopedCpuTimer timer(&times_.pose_optimisation);
      inliers = optimize_pose(&f, config_.camera, config_.optimizer).inliers;
    }
    drop_outliers(&f);
    if (inliers >= wanted) break;
  }
  track_local_map(&f);
  r.tracked = f.tracked();
  if (r.tracked < config_.min_tracked && lost_) {
    // Lost already once: the motion model cannot bridge it; look for the place in the map.
    Frame g = f;
    std::fill(g.map_points.begin(), g.map_points.end(), nullptr);
    std::fill(g.outliers.begin(), g.outliers.end(), false);
    if (relocalise(&g)) {
      f = std::move(g);
      r.tracked = f.tracked();
      r.relocalised = true;
      velocity_ = Eigen::Isometry3d::Identity();  // unknown after a jump
      skipped_ = 1;  // so that the velocity is not estimated from the jump
    }
  }
  if (r.tracked < config_.min_tracked) {
    lost_ = true;
    ++skipped_;
    r.status = TrackingStatus::kLost;
    r.message = "only " + std::to_string(r.tracked) + " inliers, expected " +
                std::to_string(config_.min_tracked);
    times_.tracking += thread_cpu_seconds() - cpu0;
    return r;
  }
  if (skipped_ == 0) velocity_ = f.X_CM * last_->X_CM.inverse();
  if (r.relocalised) velocity_ = Eigen::Isometry3d::Identity();
  lost_ = false;
  skipped_ = 0;
  r.status = TrackingStatus::kTracking;
  times_.tracking += thread_cpu_seconds() - cpu0;
  if (need_keyframe(f)) {
    insert_keyframe(f, &r);
    r.new_keyframe = true;
  } else {
    last_ = std::move(f);
  }
  r.X_MC = last_->X_MC();
  return r;
}

// ORB-SLAM's Relocalization: the candidates of the place database, each matched to the
// frame by bag of words; the pose comes from EPnP in RANSAC (OpenCV's, of fixed seed) and is
// refined by the pose optimisation and the local-map search. The first candidate that gives
// min_tracked inliers wins.
bool MonocularSlam::relocalise(Frame* f) {
  constexpr int kMinMatches = 15;
  const cv::Matx33d K(config_.camera.fx, 0, config_.camera.cx, 0, config_.camera.fy,
                      config_.camera.cy, 0, 0, 1);
  for (const long id : relocalisation_candidates(f)) {
    KeyFrame* kf = map_.keyframe(id);
    int n = 0;
    const std::vector<MapPoint*> matched = matcher::search_by_bow(*kf, *f, 0.75, &n);
    if (n < kMinMatches) continue;
    std::vector<cv::Point3f> object;
    std::vector<cv::Point2f> image;
    std::vector<std::pair<int, MapPoint*>> candidates;
    for (std::size_t i = 0; i < matched.size(); ++i) {
      MapPoint* mp = matched[i];
      if (mp == nullptr) continue;
      candidates.emplace_back(static_cast<int>(i), mp);
      object.emplace_back(static_cast<float>(mp->p_M().x()), static_cast<float>(mp->p_M().y()),
                          static_cast<float>(mp->p_M().z()));
      image.emplace_back(f->keypoints[i].pt);
    }
    if (static_cast<int>(candidates.size()) < kMinMatches) continue;
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    if (!cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, 300, 4.0f, 0.99,
                            inliers, cv::SOLVEPNP_EPNP) ||
        static_cast<int>(inliers.size()) < kMinMatches) {
      continue;
    }
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d Re;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) Re(a, b) = R(a, b);
    }
    f->X_CM = Eigen::Isometry3d::Identity();
    f->X_CM.linear() = Re;
    f->X_CM.translation() =
        Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    std::fill(f->map_points.begin(), f->map_points.end(), nullptr);
    for (const int k : inliers) {
      const auto& [i, mp] = candidates[static_cast<std::size_t>(k)];
      f->map_points[static_cast<std::size_t>(i)] = mp;
    }
    optimize_pose(f, config_.camera, config_.optimizer);
    drop_outliers(f);
    if (f->tracked() < kMinMatches) continue;
    reference_ = kf;
    track_local_map(f);
    if (f->tracked() >= config_.min_tracked) return true;
  }
  std::fill(f->map_points.begin(), f->map_points.end(), nullptr);
  return false;
}

void MonocularSlam::track_local_map(Frame* f) {
  const double cpu0 = thread_cpu_seconds();
  std::map<long, int> shared;
  for (std::size_t i = 0; i < f->size(); ++i) {
    const MapPoint* mp = f->map_points[i];
    if (mp == nullptr || mp->bad()) continue;
    for (const auto& [kf_id, k] : mp->observations()) ++shared[kf_id];
  }
  if (shared.empty() && reference_ != nullptr) shared[reference_->id()] = 1;
  long best = -1;
  int best_n = 0;
  for (const auto& [id, n] : shared) {
    if (n > best_n) {
      best_n = n;
      best = id;
    }
  }
  if (best >= 0) reference_ = map_.keyframe(best);
  // The keyframes sharing most points first (ties by id), then their neighbours in that
  // order, until the cap (with none, the order does not change the set).
  std::vector<std::pair<int, long>> by_shared;  // (-shared, id)
  for (const auto& [id, n] : shared) by_shared.emplace_back(-n, id);
  std::sort(by_shared.begin(), by_shared.end());
  const std::size_t cap = config_.local_map_max_keyframes > 0
                              ? static_cast<std::size_t>(config_.local_map_max_keyframes)
                              : std::numeric_limits<std::size_t>::max();
  std::set<long> local;
  for (const auto& [neg_n, id] : by_shared) {
    if (local.size() >= cap) break;
    local.insert(id);
  }
  for (const auto& [neg_n, id] : by_shared) {
    if (local.size() >= cap || local.count(id) == 0) break;
    for (const long nb : map_.keyframe(id)->best_covisible(config_.local_keyframe_neighbours)) {
      if (local.size() >= cap) break;
      local.insert(nb);
    }
  }
  std::vector<MapPoint*> points;
  const long pass = map_.new_pass();
  for (const long id : local) {
    for (MapPoint* mp : map_.keyframe(id)->frame().map_points) {
      if (mp != nullptr && !mp->bad() && mp->first_visit(pass)) points.push_back(mp);
    }
  }
  ++local_map_totals_.frames;
  local_map_totals_.keyframes += static_cast<long>(local.size());
  local_map_totals_.points += static_cast<long>(points.size());
  std::vector<MapPoint*> visible;
  for (MapPoint* mp : f->map_points) {
    if (mp != nullptr) mp->increase_visible();
  }
  matcher::search_by_projection(f, points, config_.camera, config_.local_map_radius, 0.8, &visible);
  for (MapPoint* mp : visible) mp->increase_visible();
  const double cpu1 = thread_cpu_seconds();
  times_.local_map_search += cpu1 - cpu0;
  optimize_pose(f, config_.camera, config_.optimizer);
  times_.pose_optimisation += thread_cpu_seconds() - cpu1;
  drop_outliers(f);
  for (MapPoint* mp : f->map_points) {
    if (mp != nullptr) mp->increase_found();
  }
}

bool MonocularSlam::need_keyframe(const Frame& f) const {
  const int min_obs = map_.num_keyframes() <= 2 ? 2 : 3;
  int ref = 0;
  for (const MapPoint* mp : reference_->frame().map_points) {
    if (mp != nullptr && !mp->bad() && mp->num_observations() >= min_obs) ++ref;
  }
  const int tracked = f.tracked();
  const bool too_long = f.id - last_keyframe_frame_ >= config_.max_keyframe_interval;
  const bool too_few = tracked < config_.keyframe_ratio * ref;
  return (too_long || too_few) && tracked > 15;
}

void MonocularSlam::insert_keyframe(const Frame& f, TrackResult* r) {
  double cpu = thread_cpu_seconds();
  // Adds the CPU time since the last call to *stage.
  auto lap = [&cpu](double* stage) {
    const double now = thread_cpu_seconds();
    *stage += now - cpu;
    cpu = now;
  };
  KeyFrame* kf = add_keyframe(f);
  times_.local_bundle_adjustment += local_mapper_.process(&map_, kf).bundle_adjustment_cpu_s;
  reference_ = kf;
  last_keyframe_frame_ = f.id;
  lap(&times_.local_mapping);
  if (config_.keyframe_culling) culled_keyframes_ += cull_keyframes(kf);
  lap(&times_.culling);
  if (config_.loop_closing) {
    LoopResult loop = loop_closer_.process(&map_, kf, places_);
    lap(loop.closed || loop.merged_global_ba ? &times_.loop_correction : &times_.loop_detection);
    // A handed-over global BA's thread counts with the loop correction, cancelled or not.
    times_.loop_correction += loop.cancelled_global_ba_cpu_s;
    times_.global_ba_thread += loop.cancelled_global_ba_cpu_s;
    if (loop.merged_global_ba) {
      account(*loop.merged_global_ba);
      r->global_ba_merged = true;
    }
    if (loop.closed) {
      // The map around the camera was rescaled by the Sim3: so is the motion per image.
      velocity_.translation() /= loop.S_cl.s;
      loops_.push_back(std::move(loop));
      r->loop_closed = true;
    } else if (loop.detected) {
      rejected_loops_.push_back(std::move(loop));
    }
  }
  last_ = kf->frame();
}

void MonocularSlam::account(const GlobalBaMerge& merged) {
  times_.loop_correction += merged.cpu_s;
  times_.global_ba_thread += merged.cpu_s;
  if (!loops_.empty())
    loops_.back().global_ba = merged.summary;  // the last loop's: a newer cancels it
}

void MonocularSlam::finish() {
  const double cpu = thread_cpu_seconds();
  const std::optional<GlobalBaMerge> merged = loop_closer_.finish(&map_);
  if (!merged) return;
  times_.loop_correction += thread_cpu_seconds() - cpu;
  account(*merged);
}

// ORB-SLAM's KeyFrameCulling: a covisible keyframe of kf whose map points are, for more than
// culling_redundancy of them, seen by at least 3 other keyframes at the same or a finer
// scale (level <= its own + 1) adds nothing to the map and is removed.
int MonocularSlam::cull_keyframes(KeyFrame* kf) {
  int culled = 0;
  for (const long id : kf->best_covisible(-1)) {
    KeyFrame* k = map_.keyframe(id);
    int points = 0, redundant = 0;
    for (std::size_t i = 0; i < k->frame().size(); ++i) {
      const MapPoint* mp = k->map_point(i);
      if (mp == nullptr || mp->bad()) continue;
      ++points;
      if (mp->num_observations() <= 3) continue;
      const int level = k->frame().level(i);
      int others = 0;
      for (const auto& [other, j] : mp->observations()) {
        if (other == id) continue;
        if (map_.keyframe(other)->frame().level(static_cast<std::size_t>(j)) <= level + 1) ++others;
        if (others >= 3) break;
      }
      if (others >= 3) ++redundant;
    }
    if (points > 0 && redundant > config_.culling_redundancy * points && map_.erase_keyframe(k)) {
      places_.erase(id);
      ++culled;
    }
  }
  return culled;
}

KeyFrame* MonocularSlam::add_keyframe(Frame f) {
  f.compute_bow(vocabulary_);
  KeyFrame* kf = map_.add_keyframe(std::move(f));
  places_.add(kf->id(), kf->frame().bow);
  return kf;
}

std::vector<long> MonocularSlam::relocalisation_candidates(Frame* f) {
  f->compute_bow(vocabulary_);
  const auto found = places_.query(f->bow, {});
  std::map<long, double> score;
  for (const auto& c : found) score[c.keyframe] = c.score;
  std::vector<std::pair<double, long>> groups;  // (-accumulated score, best keyframe of the group)
  double best_group = 0.0;
  for (const auto& [id, s] : score) {
    double acc = s;
    long best = id;
    double best_s = s;
    for (const long nb : map_.keyframe(id)->best_covisible(10)) {
      const auto it = score.find(nb);
      if (it == score.end()) continue;
      acc += it->second;
      if (it->second > best_s) {
        best_s = it->second;
        best = nb;
      }
    }
    groups.emplace_back(-acc, best);
    best_group = std::max(best_group, acc);
  }
  std::sort(groups.begin(), groups.end());
  std::vector<long> out;
  std::set<long> taken;
  for (const auto& [neg_acc, id] : groups) {
    if (-neg_acc < 0.75 * best_group) break;
    if (taken.insert(id).second) out.push_back(id);
  }
  return out;
}

std::vector<StampedPose> MonocularSlam::keyframe_trajectory() const {
  std::vector<StampedPose> out;
  for (const auto& [id, kf] : map_.keyframes())
    out.push_back(StampedPose{kf->frame().utime, kf->X_MC()});
  return out;
}

}  // namespace skyobs::slam
