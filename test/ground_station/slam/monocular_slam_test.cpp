// SPDX-License-Identifier: MIT
#include "skyobs/slam/monocular_slam.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rendered_sequence.hpp"
#include "skyobs/slam/trajectory_error.hpp"

namespace skyobs::slam {
namespace {

using test_data::Renderer;
using test_data::Shot;

// The crop camera at 32 / 3 = 10.7 Hz: 1.4 m between images at 15 m/s.
constexpr int kEvery = 3;

struct Sequence {
  std::vector<Shot> shots;
  std::vector<cv::Mat> images;
};

Sequence render(double straight, double turn) {
  Sequence s;
  s.shots = test_data::fly(straight, turn, kEvery);
  Renderer renderer;
  for (const Shot& shot : s.shots) s.images.push_back(renderer.render(shot));
  return s;
}

struct SlamRun {
  std::vector<TrackResult> results;
  std::vector<StampedPose> keyframes;
  std::size_t points = 0;
  std::size_t edges = 0;
  std::size_t tree_edges = 0;
  int weak_edges = 0;    // covisibility edges under Map::kCovisibilityThreshold
  double seconds = 0.0;  // [s] wall time of the SLAM alone: a figure, never asserted
};

SlamRun run(const Sequence& s) {
  SlamConfig config;
  config.camera = Renderer().pinhole();
  MonocularSlam slam(config);
  SlamRun r;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < s.shots.size(); ++k)
    r.results.push_back(slam.track(s.shots[k].utime, s.images[k]));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.keyframes = slam.keyframe_trajectory();
  r.points = slam.map().num_points();
  r.edges = slam.map().covisibility_edges().size();
  r.tree_edges = slam.map().spanning_tree().size();
  for (const Map::Edge& e : slam.map().covisibility_edges())
    r.weak_edges += e.weight < Map::kCovisibilityThreshold ? 1 : 0;
  return r;
}

AlignedError keyframe_ate(const SlamRun& r, const Sequence& s) {
  std::map<std::int64_t, Eigen::Vector3d> truth;
  for (const Shot& shot : s.shots) truth[shot.utime] = shot.X_WC.translation();
  std::vector<Eigen::Vector3d> est, gt;
  for (const StampedPose& p : r.keyframes) {
    est.push_back(p.X_MC.translation());
    gt.push_back(truth.at(p.utime));
  }
  return absolute_trajectory_error(est, gt);
}

// Frames after initialisation that were not tracked.
int untracked_after_initialisation(const SlamRun& r) {
  bool initialised = false;
  int n = 0;
  for (const TrackResult& t : r.results) {
    if (initialised && t.status != TrackingStatus::kTracking) ++n;
    initialised = initialised || t.status == TrackingStatus::kInitialised;
  }
  return initialised ? n : -1;
}

// A straight leg of 250 m and a 92-degree turn of radius 40 m at 150 m, through light
// gusts: the start of every crop mission.
TEST(MonocularSlamTest, TracksAStraightLegAndATurnWithinTheAteBound) {
  const Sequence s = render(250.0, 1.6);
  const SlamRun r = run(s);
  ASSERT_EQ(untracked_after_initialisation(r), 0);
  // Initialisation within the first second of flight.
  int first = 0;
  while (r.results[static_cast<std::size_t>(first)].status != TrackingStatus::kInitialised) ++first;
  EXPECT_LT(first, 11);
  const AlignedError e = keyframe_ate(r, s);
  std::printf(
      "%zu frames (10.7 Hz), initialised at %d, %zu keyframes, %zu map points, %zu covisibility "
      "edges, "
      "keyframe ATE %.3f m RMSE (max %.3f m) over %.1f m, scale %.1f, %.1f frames per wall "
      "second\n",
      s.shots.size(), first, r.keyframes.size(), r.points, r.edges, e.ate_rmse, e.ate_max,
      e.trajectory_length, e.scale, s.shots.size() / r.seconds);
  // The target is 0.5 % of the length for whole crop missions, whose loops cap the drift
  // (loop_closing_test); this 300 m leg has no loop to close, so the bound is the tighter
  // 0.1 % (30 cm: 1.2 ground pixels at 0.25 m, the texture's scale).
  EXPECT_LT(e.ate_rmse, 0.001 * e.trajectory_length);
  EXPECT_GT(r.keyframes.size(), 10u);
  EXPECT_GT(r.points, 1000u);
  EXPECT_GE(r.edges, r.keyframes.size() - 1);
  EXPECT_EQ(r.tree_edges, r.keyframes.size() - 1);  // every keyframe but the first has a parent
  EXPECT_EQ(r.weak_edges, 0);  // on a well-tracked leg every edge shares >= 15 points
}

// Twice, once with OpenCV's worker threads and once with one thread: the parallel loops of
// cv::ORB write disjoint outputs and Ceres runs on one thread, so nothing may differ.
TEST(MonocularSlamTest, SameImagesSameKeyframePosesBitForBit) {
  const Sequence s = render(90.0, 0.0);
  const SlamRun a = run(s);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const SlamRun b = run(s);
  cv::setNumThreads(threads);
  ASSERT_EQ(untracked_after_initialisation(a), 0);
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  ASSERT_GT(a.keyframes.size(), 3u);
  for (std::size_t k = 0; k < a.keyframes.size(); ++k) {
    EXPECT_EQ(a.keyframes[k].utime, b.keyframes[k].utime);
    EXPECT_EQ(std::memcmp(a.keyframes[k].X_MC.matrix().data(), b.keyframes[k].X_MC.matrix().data(),
                          16 * sizeof(double)),
              0)
        << "keyframe " << k;
  }
  for (std::size_t k = 0; k < a.results.size(); ++k) {
    EXPECT_EQ(std::memcmp(a.results[k].X_MC.matrix().data(), b.results[k].X_MC.matrix().data(),
                          16 * sizeof(double)),
              0)
        << "frame " << k;
  }
  EXPECT_EQ(a.points, b.points);

  // Change indication (docs/conventions.md): the keyframe positions of this run against a
  // committed trace. A deliberate change regenerates it with SKYOBS_SLAM_UPDATE_REFERENCE=1
  // and shows up in review; a tolerance of 1e-6 map units (0.15 mm) absorbs only last-digit
  // printing.
  const std::string path = std::string(SKYOBS_SLAM_TEST_DATA_DIR) + "/keyframes_90m.csv";
  if (std::getenv("SKYOBS_SLAM_UPDATE_REFERENCE") != nullptr) {
    std::ofstream out(path);
    out << "# keyframes of MonocularSlamTest.SameImagesSameKeyframePosesBitForBit: utime [us], "
           "p_MC [map units]\n";
    char line[160];
    for (const StampedPose& p : a.keyframes) {
      std::snprintf(line, sizeof line, "%lld,%.9g,%.9g,%.9g\n", static_cast<long long>(p.utime),
                    p.X_MC.translation().x(), p.X_MC.translation().y(), p.X_MC.translation().z());
      out << line;
    }
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot read " << path;
  std::string line;
  std::getline(in, line);  // header
  std::size_t k = 0;
  while (std::getline(in, line)) {
    long long utime = 0;
    double x = 0, y = 0, z = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf", &utime, &x, &y, &z), 4) << line;
    ASSERT_LT(k, a.keyframes.size()) << "the reference has more keyframes";
    EXPECT_EQ(a.keyframes[k].utime, utime) << "keyframe " << k;
    EXPECT_LT((a.keyframes[k].X_MC.translation() - Eigen::Vector3d(x, y, z)).norm(), 1e-6)
        << "keyframe " << k;
    ++k;
  }
  EXPECT_EQ(k, a.keyframes.size()) << "the reference has fewer keyframes";
}

TEST(MonocularSlamTest, BadImagesGiveAStatusAndTrackingResumes) {
  Sequence s = render(90.0, 0.0);
  SlamConfig config;
  config.camera = Renderer().pinhole();
  MonocularSlam slam(config);
  std::vector<TrackResult> r;
  for (std::size_t k = 0; k < s.shots.size(); ++k) {
    cv::Mat image = s.images[k];
    if (k == 30) image = cv::Mat(600, 800, CV_8UC1, cv::Scalar(0));   // blank
    if (k == 31) image = cv::Mat(480, 640, CV_8UC1, cv::Scalar(90));  // wrong size
    if (k == 32) image = cv::Mat(600, 800, CV_32FC1, cv::Scalar(0));  // wrong encoding
    if (k == 33) image = cv::Mat();                                   // nothing
    r.push_back(slam.track(s.shots[k].utime, image));
  }
  EXPECT_EQ(r[30].status, TrackingStatus::kTooFewFeatures);
  EXPECT_EQ(r[31].status, TrackingStatus::kBadImage);
  EXPECT_NE(r[31].message.find("640x480"), std::string::npos) << r[31].message;
  EXPECT_EQ(r[32].status, TrackingStatus::kBadImage);
  EXPECT_EQ(r[33].status, TrackingStatus::kBadImage);
  // Four images (5.6 m) missed: the motion model bridges them.
  for (std::size_t k = 34; k < r.size(); ++k)
    EXPECT_EQ(r[k].status, TrackingStatus::kTracking) << k << ": " << r[k].message;
  // A colour image is accepted (converted to grey).
  cv::Mat colour;
  cv::cvtColor(s.images.back(), colour, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(slam.track(s.shots.back().utime + 93750, colour).status, TrackingStatus::kTracking);
}

// A pose jump: after 45 images the camera is suddenly back where it was at image 20 (35 m
// behind) and turned by 180 degrees about its axis (the images rotated by half a turn: exactly
// that camera, as cx, cy are the image centre). The motion model cannot follow; tracking is
// lost, then relocalised in the map, and the poses agree with the first pass.
TEST(MonocularSlamTest, RelocalisesAfterAPoseJump) {
  const Sequence s = render(90.0, 0.0);
  SlamConfig config;
  config.camera = Renderer().pinhole();
  MonocularSlam slam(config);
  std::vector<TrackResult> first;
  for (std::size_t k = 0; k < 45; ++k) first.push_back(slam.track(s.shots[k].utime, s.images[k]));
  ASSERT_EQ(first.back().status, TrackingStatus::kTracking);
  std::int64_t utime = s.shots[44].utime;
  std::vector<TrackResult> second;
  for (std::size_t k = 20; k < 32; ++k) {
    cv::Mat turned;
    cv::rotate(s.images[k], turned, cv::ROTATE_180);
    second.push_back(slam.track(utime += 93750, turned));
  }
  EXPECT_EQ(second[0].status, TrackingStatus::kLost);
  ASSERT_EQ(second[1].status, TrackingStatus::kTracking) << second[1].message;
  EXPECT_TRUE(second[1].relocalised);
  const Eigen::Matrix3d R_half =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t j = 1; j < second.size(); ++j) {
    const TrackResult& a = first[20 + j];
    const TrackResult& b = second[j];
    EXPECT_EQ(b.status, TrackingStatus::kTracking) << j;
    // Same place to 0.01 map units (1.5 m): the first pass was tracked on a younger map that
    // local bundle adjustment has since moved by a few decimetres.
    EXPECT_LT((b.X_MC.translation() - a.X_MC.translation()).norm(), 0.01) << j;
    EXPECT_LT(Eigen::AngleAxisd(b.X_MC.linear().transpose() * a.X_MC.linear() * R_half).angle(),
              0.01)
        << j;
  }
}

// Keyframes every other image (max_keyframe_interval 2, 2.8 m apart on a 133 m-long
// footprint): most see nothing the others do not, and culling removes them without losing
// track or accuracy.
TEST(MonocularSlamTest, CullsRedundantKeyframes) {
  const Sequence s = render(90.0, 0.0);
  std::vector<std::size_t> kept;
  std::vector<int> culled;
  for (const bool culling : {false, true}) {
    SlamConfig config;
    config.camera = Renderer().pinhole();
    config.max_keyframe_interval = 2;
    config.keyframe_culling = culling;
    MonocularSlam slam(config);
    bool initialised = false;
    for (std::size_t k = 0; k < s.shots.size(); ++k) {
      const TrackResult r = slam.track(s.shots[k].utime, s.images[k]);
      if (initialised) {
        EXPECT_EQ(r.status, TrackingStatus::kTracking) << k << ": " << r.message;
      }
      initialised = initialised || r.status == TrackingStatus::kInitialised;
    }
    SlamRun run;
    run.keyframes = slam.keyframe_trajectory();
    const AlignedError e = keyframe_ate(run, s);
    std::printf("culling %s: %zu keyframes (%d culled), ATE %.3f m over %.1f m\n",
                culling ? "on" : "off", run.keyframes.size(), slam.culled_keyframes(), e.ate_rmse,
                e.trajectory_length);
    EXPECT_LT(e.ate_rmse, 0.001 * e.trajectory_length);
    kept.push_back(run.keyframes.size());
    culled.push_back(slam.culled_keyframes());
    // Every remaining keyframe but the first still has a parent in the spanning tree.
    EXPECT_EQ(slam.map().spanning_tree().size(), run.keyframes.size() - 1);
  }
  EXPECT_EQ(culled[0], 0);
  EXPECT_GT(culled[1], 0);
  EXPECT_LT(kept[1], kept[0]);
}

// SlamConfig::local_map_max_keyframes and LocalMapperConfig::bundle_adjustment_max_keyframes:
// with keyframes every second image the uncapped local map holds more than 3 keyframes; capped
// at 3 (and the local BA at 2 covisible), it holds at most 3 and the leg is tracked as well.
TEST(MonocularSlamTest, CapsTheLocalMapAndTheLocalBundleAdjustment) {
  const Sequence s = render(90.0, 0.0);
  std::vector<double> keyframes_per_frame;
  for (const int cap : {0, 3}) {
    SlamConfig config;
    config.camera = Renderer().pinhole();
    config.max_keyframe_interval = 2;
    config.local_map_max_keyframes = cap;
    config.local_mapper.bundle_adjustment_max_keyframes = cap == 0 ? 0 : 2;
    MonocularSlam slam(config);
    bool initialised = false;
    for (std::size_t k = 0; k < s.shots.size(); ++k) {
      const TrackResult r = slam.track(s.shots[k].utime, s.images[k]);
      if (initialised) {
        EXPECT_EQ(r.status, TrackingStatus::kTracking)
            << "cap " << cap << ", image " << k << ": " << r.message;
      }
      initialised = initialised || r.status == TrackingStatus::kInitialised;
    }
    const LocalMapTotals& t = slam.local_map_totals();
    ASSERT_GT(t.frames, 0);
    keyframes_per_frame.push_back(static_cast<double>(t.keyframes) / static_cast<double>(t.frames));
    SlamRun run;
    run.keyframes = slam.keyframe_trajectory();
    const AlignedError e = keyframe_ate(run, s);
    std::printf(
        "local map cap %d: %.2f local keyframes per frame, %zu keyframes, ATE %.3f m over %.1f m\n",
        cap, keyframes_per_frame.back(), run.keyframes.size(), e.ate_rmse, e.trajectory_length);
    EXPECT_LT(e.ate_rmse, 0.001 * e.trajectory_length) << "cap " << cap;
  }
  EXPECT_GT(keyframes_per_frame[0], 3.0);
  EXPECT_LE(keyframes_per_frame[1], 3.0);
  SlamConfig bad;
  bad.local_map_max_keyframes = -1;
  EXPECT_THROW(MonocularSlam{bad}, std::invalid_argument);
  bad = SlamConfig{};
  bad.local_mapper.bundle_adjustment_max_keyframes = -1;
  EXPECT_THROW(MonocularSlam{bad}, std::invalid_argument);
}

TEST(MonocularSlamTest, BlankImagesBeforeInitialisationAreSkipped) {
  SlamConfig config;
  config.camera = Renderer().pinhole();
  MonocularSlam slam(config);
  const TrackResult r = slam.track(0, cv::Mat(600, 800, CV_8UC1, cv::Scalar(200)));
  EXPECT_EQ(r.status, TrackingStatus::kTooFewFeatures);
  EXPECT_FALSE(slam.initialised());
}

TEST(MonocularSlamTest, RejectsABadConfig) {
  SlamConfig config;
  config.keyframe_ratio = 0.0;
  EXPECT_THROW(MonocularSlam{config}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
