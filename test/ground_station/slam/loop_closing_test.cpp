// SPDX-License-Identifier: MIT
// A rendered flight that returns over its start: a rectangle of 100 m legs joined by
// 90-degree turns of 40 m radius at 150 m (650 m), then 60 m more along the first leg. The
// opposite legs are 180 m apart (the image covers 177 x 133 m), so the start is out of the
// local map from the second turn on, and found again by the bag of words.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "rendered_sequence.hpp"
#include "skyobs/slam/monocular_slam.hpp"
#include "skyobs/slam/trajectory_error.hpp"

namespace skyobs::slam {
namespace {

using test_data::Shot;

constexpr int kEvery = 4;  // 8 Hz: 1.9 m between images

std::vector<Shot> fly_rectangle(double leg) {
  using namespace skyobs::sim;
  std::vector<skyobs::firmware::DubinsSegment> segments;
  skyobs::firmware::Pose2 p;
  p.p_W = Eigen::Vector2d(0.0, 0.0);
  p.psi = 0.0;
  for (int side = 0; side < 5; ++side) {
    skyobs::firmware::DubinsSegment s;
    s.start = p;
    s.length = side < 4 ? leg : 60.0;
    segments.push_back(s);
    p = s.end();
    if (side == 4) break;
    skyobs::firmware::DubinsSegment arc;
    arc.start = p;
    arc.turn_radius = test_data::kTurnRadius;
    arc.length = test_data::kTurnRadius * M_PI / 2;
    segments.push_back(arc);
    p = arc.end();
  }
  const gusts::VonKarmanGusts gust_field(
      gusts::VonKarmanParams::low_altitude(test_data::kAltitude, 7.7), 7);
  const gusts::GustyPathFlight flight(skyobs::firmware::DubinsPath(segments), test_data::kAltitude,
                                      test_data::kAirspeed, gust_field);
  const camera::CameraConfig cam;
  std::vector<Shot> shots;
  const auto samples = flight.fly(cam.rate_hz);
  for (std::size_t k = 0; k < samples.size(); k += kEvery) {
    const auto& s = samples[k];
    shots.push_back(Shot{static_cast<std::int64_t>(std::llround(s.t * 1e6)),
                         camera::camera_pose(s.p_W, s.roll, s.pitch, s.yaw)});
  }
  return shots;
}

AlignedError ate(const std::vector<StampedPose>& keyframes,
                 const std::map<std::int64_t, Eigen::Vector3d>& truth) {
  std::vector<Eigen::Vector3d> est, gt;
  for (const StampedPose& p : keyframes) {
    est.push_back(p.X_MC.translation());
    gt.push_back(truth.at(p.utime));
  }
  return absolute_trajectory_error(est, gt);
}

TEST(SlamLoopClosingTest, ClosesTheRectangleAndCutsTheError) {
  const std::vector<Shot> shots = fly_rectangle(100.0);
  test_data::Renderer renderer;
  std::map<std::int64_t, Eigen::Vector3d> truth;
  for (const Shot& s : shots) truth[s.utime] = s.X_WC.translation();
  std::vector<cv::Mat> images;  // 380 x 480 kB, kept for the second run
  for (const Shot& s : shots) images.push_back(renderer.render(s));
  SlamConfig config;
  config.camera = renderer.pinhole();
  // Injected drift: without the local bundle adjustment the map drifts by about a metre
  // around the rectangle (measured 0.93 m keyframe ATE, against 0.20 m with it), which the
  // loop closure must take out.
  config.local_mapper.bundle_adjustment = false;
  MonocularSlam slam(config);
  std::vector<StampedPose> before;
  int untracked = 0;
  bool initialised = false;
  std::pair<std::int64_t, std::int64_t> loop_utimes;  // of the current and the loop keyframe
  for (std::size_t k = 0; k < shots.size(); ++k) {
    const auto pre = slam.keyframe_trajectory();
    const TrackResult r = slam.track(shots[k].utime, images[k]);
    if (initialised && r.status != TrackingStatus::kTracking) ++untracked;
    initialised = initialised || r.status == TrackingStatus::kInitialised;
    if (r.loop_closed && before.empty()) {
      before = pre;
      loop_utimes = {slam.map().keyframe(slam.loops().front().keyframe)->frame().utime,
                     slam.map().keyframe(slam.loops().front().loop_keyframe)->frame().utime};
    }
  }
  ASSERT_FALSE(slam.loops().empty()) << "no loop closed";
  // The loop's global BA was handed over to a thread (LoopCloserConfig::
  // global_ba_handover_keyframes, more than the keyframes left in the flight): merged at the
  // end of the run.
  EXPECT_FALSE(slam.loops().front().global_ba.converged);
  slam.finish();
  EXPECT_TRUE(slam.loops().front().global_ba.converged);
  EXPECT_GT(slam.loops().front().global_ba.final_cost, 0.0);
  ASSERT_EQ(untracked, 0);
  const LoopResult& loop = slam.loops().front();
  const AlignedError e_before = ate(before, truth);
  // The same keyframes after the loop closure and the global bundle adjustment.
  // (Those of them that keyframe culling has not removed since, found by timestamp.)
  std::set<std::int64_t> stamps;
  for (const StampedPose& p : before) stamps.insert(p.utime);
  std::vector<StampedPose> after_all;
  for (const StampedPose& p : slam.keyframe_trajectory()) {
    if (stamps.count(p.utime) > 0) after_all.push_back(p);
  }
  const AlignedError e_after = ate(after_all, truth);
  const AlignedError e_final = ate(slam.keyframe_trajectory(), truth);
  std::printf(
      "%zu images, %zu keyframes (%d culled); loop %ld -> %ld (%d matches, %d fused, Sim3 scale "
      "%.4f); keyframe ATE "
      "before the loop %.3f m, after %.3f m (over %.1f m); whole flight %.3f m over %.1f m\n",
      shots.size(), slam.map().num_keyframes(), slam.culled_keyframes(), loop.keyframe,
      loop.loop_keyframe, loop.matches, loop.fused, loop.S_cl.s, e_before.ate_rmse,
      e_after.ate_rmse, e_before.trajectory_length, e_final.ate_rmse, e_final.trajectory_length);
  // The drift is visible before the loop: over 0.5 m (measured 0.77 m, 0.14 % of 547 m,
  // three ground pixels of 0.25 m).
  EXPECT_GT(e_before.ate_rmse, 0.5);
  // The Sim3 correction, essential-graph optimisation and global bundle adjustment cut it by
  // at least 4x (measured 5.9x: 0.130 m; whole crop missions aim at 5x on the end-to-start
  // error), and the whole flight ends within 0.1 % of its length (0.70 m; measured 0.246 m,
  // 0.126 m with the global BA inside the loop's step: the three keyframes after the loop are
  // then tracked on a map already bundle-adjusted, here only once merged, and this test has
  // no local BA to refine them), the straight leg's bound of monocular_slam_test: the loop
  // has undone the drift.
  EXPECT_LT(e_after.ate_rmse, 0.25 * e_before.ate_rmse);
  EXPECT_LT(e_final.ate_rmse, 0.001 * e_final.trajectory_length);
  // It closes on the first keyframes, from the last leg back over the start.
  EXPECT_LE(loop.loop_keyframe, 3);
  EXPECT_GT(loop.matches, 100);
  EXPECT_LT(std::abs(loop.S_cl.s - 1.0), 0.05);
  // The similarity itself against the truth: the current keyframe's centre in the loop
  // keyframe's camera frame, in metres (the map's scale from the alignment before the loop).
  // A Sim3 from the 3-D fit of the few points both keyframes see (23 here) is metres off at
  // 150 m (measured 8.5 m, 3.5 m once refined on the pixels), re-estimated on the 287
  // projected matches it is within the map's own scale drift: measured 2.02 m (3.4 % of the
  // 59 m between the two keyframes), bound 2.5 m, below the 3.5 m of the pixel refinement.
  std::map<std::int64_t, Eigen::Isometry3d> X_WC;
  for (const Shot& s : shots) X_WC[s.utime] = s.X_WC;
  const Eigen::Vector3d p_LC_true =
      X_WC.at(loop_utimes.second).inverse() * X_WC.at(loop_utimes.first).translation();
  const Eigen::Vector3d p_LC = e_before.scale * (loop.S_cl.inverse() * Eigen::Vector3d::Zero());
  std::printf("loop similarity: centre %.2f m off over %.1f m (%d Sim3 inliers, %d pose inliers)\n",
              (p_LC - p_LC_true).norm(), p_LC_true.norm(), loop.sim3_inliers, loop.pose_inliers);
  EXPECT_LT((p_LC - p_LC_true).norm(), 2.5);
  EXPECT_GE(loop.sim3_inliers, LoopCloserConfig{}.min_bow_matches);
  EXPECT_GE(loop.pose_inliers, LoopCloserConfig{}.min_pose_inliers);
  EXPECT_EQ(slam.map().loop_edges().size(), slam.loops().size());
  // The correction against the path since the loop keyframe (the aliasing guard).
  std::printf("loop correction %.3f after a path of %.1f (map units): %.4f of it, bound %.2f\n",
              loop.correction, loop.path, loop.correction / loop.path,
              LoopCloserConfig{}.max_correction_per_path);
  EXPECT_GT(loop.correction, 0.0);
  EXPECT_GT(loop.path, 10.0 * loop.correction);
  EXPECT_LE(loop.correction, LoopCloserConfig{}.max_correction_per_path * loop.path);
  // A detection that is not closed says which test the candidate failed.
  for (const LoopResult& r : slam.rejected_loops()) {
    EXPECT_TRUE(r.detected && !r.closed);
    EXPECT_FALSE(r.message.empty()) << "keyframe " << r.keyframe;
  }

  // Deterministic through the loop closure too (seeded RANSAC, single-threaded Ceres, ordered
  // traversals): a second run gives the same keyframe poses, bit for bit.
  MonocularSlam again(config);
  for (std::size_t k = 0; k < shots.size(); ++k) again.track(shots[k].utime, images[k]);
  again.finish();
  const auto a = slam.keyframe_trajectory();
  const auto b = again.keyframe_trajectory();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(again.loops().size(), slam.loops().size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].utime, b[k].utime);
    EXPECT_EQ(
        std::memcmp(a[k].X_MC.matrix().data(), b[k].X_MC.matrix().data(), 16 * sizeof(double)), 0)
        << "keyframe " << k;
  }

  // With a bound below this loop's correction, the same loop is refused as an alias, and
  // the refusal names the test (up to the loop's image: nothing differs before it).
  SlamConfig strict = config;
  strict.loop_closer.max_correction_per_path = 0.5 * loop.correction / loop.path;
  MonocularSlam guarded(strict);
  for (std::size_t k = 0; k < shots.size() && shots[k].utime <= loop_utimes.first; ++k) {
    guarded.track(shots[k].utime, images[k]);
  }
  EXPECT_TRUE(guarded.loops().empty());
  bool named = false;
  for (const LoopResult& r : guarded.rejected_loops()) {
    named = named || r.message.find("moves the keyframe by") != std::string::npos;
  }
  EXPECT_TRUE(named) << "no loop refused for its correction";

  // Likewise the loop is refused when it has fewer pose inliers than required
  // (LoopCloserConfig::min_pose_inliers).
  SlamConfig few = config;
  few.loop_closer.min_pose_inliers = loop.pose_inliers + 1;
  MonocularSlam unconvinced(few);
  for (std::size_t k = 0; k < shots.size() && shots[k].utime <= loop_utimes.first; ++k) {
    unconvinced.track(shots[k].utime, images[k]);
  }
  EXPECT_TRUE(unconvinced.loops().empty());
  named = false;
  for (const LoopResult& r : unconvinced.rejected_loops()) {
    named = named || r.message.find("inliers of the pose") != std::string::npos;
  }
  EXPECT_TRUE(named) << "no loop refused for its pose inliers";
  LoopCloserConfig bad;
  bad.min_pose_inliers = 2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
