// SPDX-License-Identifier: MIT
// The global BA handed over to a thread (GlobalBundleAdjustmentJob): merged into a map that
// did not change meanwhile it is the synchronous global BA, bit for bit; what was made
// meanwhile follows the keyframes it hangs from; a cancelled job leaves the map alone.
#include "skyobs/slam/global_bundle_adjustment.hpp"

#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "skyobs/slam/geometry.hpp"

namespace skyobs::slam {
namespace {

PinholeCamera crop_camera() {
  return PinholeCamera::from_hfov(800, 600, 61.0 * M_PI / 180.0);
}

// Nadir camera over centre c.
Eigen::Isometry3d nadir(const Eigen::Vector3d& c) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return make_isometry(R, -(R * c));
}

// Six nadir keyframes 10 m apart at 150 m over 400 ground points, seen by all but the first
// (the gauge: 300 of them); keyframes 1-5 off by 0.3 m and the points by 0.3 m, pixels with
// 0.5 px of noise (seeded).
struct Scene {
  Map map;
  std::vector<Eigen::Vector3d> p_true;
};

Frame nadir_frame(const PinholeCamera& cam, const Eigen::Isometry3d& X_CM,
                  const std::vector<Eigen::Vector3d>& p, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, 0.5);
  Frame f;
  f.width = 800;
  f.height = 600;
  f.level_scale = {1.0f};
  f.descriptors = cv::Mat(static_cast<int>(p.size()), 32, CV_8UC1, cv::Scalar(0));
  for (const Eigen::Vector3d& q : p) {
    const Eigen::Vector2d uv = cam.project(X_CM * q) + Eigen::Vector2d(noise(*rng), noise(*rng));
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())),
                             31.0f, 0.0f, 1.0f, 0);
  }
  f.build_grid();
  return f;
}

void make_scene(const PinholeCamera& cam, Scene* s) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-50.0, 50.0), w(-35.0, 35.0), h(-2.0, 2.0);
  std::normal_distribution<double> drift(0.0, 0.3);
  for (int i = 0; i < 400; ++i) s->p_true.emplace_back(u(rng), w(rng), h(rng));
  std::vector<KeyFrame*> kfs;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Isometry3d X = nadir(Eigen::Vector3d(10.0 * k - 25.0, 0.0, 150.0));
    Frame f = nadir_frame(cam, X, s->p_true, &rng);
    f.id = k;
    f.X_CM = X;
    if (k > 0) f.X_CM.translation() += Eigen::Vector3d(drift(rng), drift(rng), drift(rng));
    kfs.push_back(s->map.add_keyframe(f));
  }
  for (std::size_t i = 0; i < s->p_true.size(); ++i) {
    MapPoint* mp =
        s->map.add_point(s->p_true[i] + Eigen::Vector3d(drift(rng), drift(rng), drift(rng)), 0);
    for (KeyFrame* kf : kfs) {
      if (kf->id() > 0 || i < 300) s->map.add_observation(kf, static_cast<int>(i), mp);
    }
    s->map.update_point(mp);
  }
  for (KeyFrame* kf : kfs) s->map.update_connections(kf);
}

bool same_bits(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), 16 * sizeof(double)) == 0;
}

// The same points, positions bit for bit and observation counts.
void expect_same_points(const Map& x, const Map& y) {
  const std::vector<MapPoint*> a = x.points(), b = y.points();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::memcmp(a[k]->p_M().data(), b[k]->p_M().data(), 3 * sizeof(double)), 0)
        << "point " << k;
    EXPECT_EQ(a[k]->num_observations(), b[k]->num_observations()) << "point " << k;
  }
}

TEST(SlamGlobalBundleAdjustmentJobTest,
     MergedIntoAnUnchangedMapItIsTheSynchronousBundleAdjustment) {
  const PinholeCamera cam = crop_camera();
  Scene sync, handed;
  make_scene(cam, &sync);
  make_scene(cam, &handed);
  OptimizerConfig config;
  config.dense_schur_max_keyframes = 2;  // the sparse path of a large map's global BA
  const OptimizationSummary s = global_bundle_adjustment(&sync.map, cam, 10, config);
  ASSERT_TRUE(s.converged);
  GlobalBundleAdjustmentJob job(handed.map, cam, 10, config);
  const GlobalBaMerge m = job.merge(&handed.map);
  ASSERT_TRUE(m.summary.converged);
  EXPECT_EQ(m.summary.final_cost, s.final_cost);
  EXPECT_LT(m.summary.final_cost, 0.2 * m.summary.initial_cost);
  EXPECT_GE(m.cpu_s, 0.0);
  EXPECT_EQ(m.keyframes_set, 6);
  EXPECT_EQ(m.keyframes_propagated, 0);
  EXPECT_EQ(m.points_set, 400);
  EXPECT_EQ(m.points_moved, 0);
  for (const auto& [id, kf] : sync.map.keyframes()) {
    EXPECT_TRUE(same_bits(kf->X_CM(), handed.map.keyframe(id)->X_CM())) << "keyframe " << id;
  }
  expect_same_points(sync.map, handed.map);
}

TEST(SlamGlobalBundleAdjustmentJobTest, WhatWasMadeMeanwhileFollowsItsKeyframes) {
  const PinholeCamera cam = crop_camera();
  Scene scene;
  make_scene(cam, &scene);
  Map& map = scene.map;
  GlobalBundleAdjustmentJob job(map, cam, 10, OptimizerConfig{});
  // Meanwhile (tracking goes on): a seventh keyframe that sees the old points and one new
  // point of its own; its parent is then keyframe 1 (400 shared points; the gauge 300).
  std::mt19937 rng(8);
  const Eigen::Isometry3d X7 = nadir(Eigen::Vector3d(35.0, 1.0, 150.0));
  std::vector<Eigen::Vector3d> seen = scene.p_true;
  seen.emplace_back(30.0, 5.0, 0.0);
  Frame f = nadir_frame(cam, X7, seen, &rng);
  f.id = 6;
  f.X_CM = X7;
  KeyFrame* kf = map.add_keyframe(f);
  const std::vector<MapPoint*> old_points = map.points();
  for (std::size_t i = 0; i < old_points.size(); ++i)
    map.add_observation(kf, static_cast<int>(i), old_points[i]);
  MapPoint* fresh = map.add_point(seen.back(), kf->id());
  map.add_observation(kf, static_cast<int>(seen.size() - 1), fresh);
  map.update_connections(kf);
  ASSERT_EQ(kf->parent(), 1);
  const long parent = kf->parent();
  const Eigen::Isometry3d X_child_parent = kf->X_CM() * map.keyframe(parent)->X_CM().inverse();
  const Eigen::Vector3d p_C = kf->X_CM() * fresh->p_M();
  const Eigen::Isometry3d parent_before = map.keyframe(parent)->X_CM();

  const GlobalBaMerge m = job.merge(&map);
  ASSERT_TRUE(m.summary.converged);
  EXPECT_EQ(m.keyframes_set, 6);
  EXPECT_EQ(m.keyframes_propagated, 1);
  EXPECT_EQ(m.points_set, 400);
  EXPECT_EQ(m.points_moved, 1);
  // The parent moved, and its child with it, their relative pose kept; the new point kept
  // its place in its first keyframe.
  EXPECT_GT((map.keyframe(parent)->X_CM().translation() - parent_before.translation()).norm(),
            1e-3);
  const Eigen::Isometry3d X_after = kf->X_CM() * map.keyframe(parent)->X_CM().inverse();
  EXPECT_TRUE(X_after.isApprox(X_child_parent, 1e-9));
  EXPECT_LT((kf->X_CM() * fresh->p_M() - p_C).norm(), 1e-9);
}

TEST(SlamGlobalBundleAdjustmentJobTest, ACancelledJobLeavesTheMapAlone) {
  const PinholeCamera cam = crop_camera();
  Scene scene, reference;
  make_scene(cam, &scene);
  make_scene(cam, &reference);
  {
    GlobalBundleAdjustmentJob job(scene.map, cam, 10, OptimizerConfig{});
    EXPECT_GE(job.cancel(), 0.0);
  }
  {
    GlobalBundleAdjustmentJob dropped(scene.map, cam, 10, OptimizerConfig{});
  }  // destroyed: cancelled
  for (const auto& [id, kf] : reference.map.keyframes()) {
    EXPECT_TRUE(same_bits(kf->X_CM(), scene.map.keyframe(id)->X_CM())) << "keyframe " << id;
  }
  expect_same_points(reference.map, scene.map);
}

}  // namespace
}  // namespace skyobs::slam
