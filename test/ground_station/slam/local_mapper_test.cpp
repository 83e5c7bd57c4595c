// SPDX-License-Identifier: MIT
// The local mapper's duplicate fusion (ORB-SLAM's SearchInNeighbors) on a synthetic scene:
// two keyframes 20 m apart over ground 150 m below, whose keypoints are the exact projections
// of the scene's points.
#include "skyobs/slam/local_mapper.hpp"

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "skyobs/slam/matcher.hpp"

namespace skyobs::slam {
namespace {

constexpr double kHeight = 150.0;  // [m] ground depth along the optical axis

struct Keypoint {
  Eigen::Vector3d p_M;  // where the keypoint's ground point is (its pixel is its projection)
  int descriptor;       // which of the scene's descriptors
};

// A frame at X_MC = translation (x, 0, 0) whose keypoints see the given points.
Frame frame_at(long id, double x, const std::vector<Keypoint>& seen,
               const std::vector<std::array<std::uint8_t, 32>>& d, const PinholeCamera& cam) {
  Frame f;
  f.id = id;
  f.width = cam.width;
  f.height = cam.height;
  f.level_scale = {1.0f, 1.2f};
  f.X_CM = Eigen::Isometry3d(Eigen::Translation3d(-x, 0.0, 0.0));
  f.descriptors = cv::Mat(static_cast<int>(seen.size()), 32, CV_8UC1);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const Eigen::Vector2d uv = cam.project(f.X_CM * seen[i].p_M);
    EXPECT_TRUE(cam.in_image(uv)) << "keypoint " << i;
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())),
                             31.0f, 0.0f, 1.0f, 0);
    std::copy(d[static_cast<std::size_t>(seen[i].descriptor)].begin(),
              d[static_cast<std::size_t>(seen[i].descriptor)].end(),
              f.descriptors.ptr<std::uint8_t>(static_cast<int>(i)));
  }
  f.build_grid();
  return f;
}

Eigen::Vector3d ground(int k) {  // 8 x 10 points 10 m apart (45 px in the image)
  return {-35.0 + 10.0 * (k % 8), -45.0 + 10.0 * (k / 8), kHeight};
}

TEST(SlamLocalMapperTest, FusesTheDuplicatesOfANeighbourAndAddsTheObservationsItMissed) {
  const PinholeCamera cam;
  std::mt19937 rng(5);
  std::vector<std::array<std::uint8_t, 32>> d(100);
  for (auto& row : d) {
    for (auto& byte : row) byte = static_cast<std::uint8_t>(rng() & 0xff);
  }
  // Ground points 0-19: one map point seen by both keyframes (their covisibility edge);
  // 20-49: each keyframe has its own copy, B's 5 cm off (0.2 px); 50-54: B's copy 3 m off
  // (14 px: another place); 55-59: B's copy with another descriptor; 60-64: a point of A
  // only, where B has a keypoint without a point.
  std::vector<Keypoint> a, b;
  for (int k = 0; k < 65; ++k) {
    a.push_back({ground(k), k});
    Eigen::Vector3d p = ground(k);
    if (k >= 20 && k < 50) p.x() += 0.05;
    if (k >= 50 && k < 55) p.x() += 3.0;
    b.push_back({p, k >= 55 && k < 60 ? k + 35 : k});
  }
  Map map;
  KeyFrame* ka = map.add_keyframe(frame_at(0, 0.0, a, d, cam));
  KeyFrame* kb = map.add_keyframe(frame_at(1, 20.0, b, d, cam));
  for (int k = 0; k < 65; ++k) {
    if (k < 20) {
      MapPoint* mp = map.add_point(a[static_cast<std::size_t>(k)].p_M, 0);
      map.add_observation(ka, k, mp);
      map.add_observation(kb, k, mp);
      map.update_point(mp);
      continue;
    }
    MapPoint* pa = map.add_point(a[static_cast<std::size_t>(k)].p_M, 0);
    map.add_observation(ka, k, pa);
    map.update_point(pa);
    if (k >= 60) continue;
    MapPoint* pb = map.add_point(b[static_cast<std::size_t>(k)].p_M, 1);
    map.add_observation(kb, k, pb);
    map.update_point(pb);
  }
  map.update_connections(kb);
  ASSERT_EQ(ka->weight(1), 20);
  ASSERT_EQ(map.num_points(), 20u + 45u + 40u);

  // The search alone: B's points into A pair the 30 copies and nothing else.
  std::vector<MapPoint*> own;
  for (MapPoint* mp : kb->frame().map_points) {
    if (mp != nullptr) own.push_back(mp);
  }
  const auto pairs = matcher::search_for_fusion(*ka, own, cam, 3.0);
  ASSERT_EQ(pairs.size(), 30u);
  for (const auto& [i, mp] : pairs) {
    EXPECT_GE(i, 20);
    EXPECT_LT(i, 50);
    EXPECT_EQ(mp, kb->map_point(static_cast<std::size_t>(i)));
  }

  LocalMapperConfig config;
  config.fusion_neighbours = 20;  // ORB-SLAM's monocular value
  LocalMapper mapper(cam, config, OptimizerConfig{});
  EXPECT_EQ(mapper.fuse_neighbours(&map, kb), 35);
  map.update_connections(kb);
  EXPECT_EQ(ka->weight(1), 20 + 30 + 5);
  EXPECT_EQ(map.num_points(), 20u + 30u + 5u + 10u + 10u);
  for (int k = 0; k < 65; ++k) {
    const MapPoint* pa = ka->map_point(static_cast<std::size_t>(k));
    const MapPoint* pb = kb->map_point(static_cast<std::size_t>(k));
    ASSERT_NE(pa, nullptr) << k;
    ASSERT_NE(pb, nullptr) << k;
    EXPECT_FALSE(pa->bad() || pb->bad()) << k;
    if (k < 50 || k >= 60) {
      EXPECT_EQ(pa, pb) << "ground point " << k << " should be one map point";
      EXPECT_EQ(pa->num_observations(), 2) << k;
    } else {
      EXPECT_NE(pa, pb) << "ground point " << k << " is not the same place";
    }
  }
  // Nothing left to fuse.
  EXPECT_EQ(mapper.fuse_neighbours(&map, kb), 0);
}

TEST(SlamLocalMapperTest, RejectsABadFusionConfig) {
  LocalMapperConfig c;
  c.fusion_neighbours = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = LocalMapperConfig{};
  c.fusion_radius = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = LocalMapperConfig{};
  c.fusion_neighbours = 0;  // no fusion (the default)
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace skyobs::slam
