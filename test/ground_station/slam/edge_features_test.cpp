// SPDX-License-Identifier: MIT
#include "skyobs/slam/edge_features.hpp"

#include <numeric>
#include <stdexcept>

#include <gtest/gtest.h>

namespace skyobs::slam {
namespace {

Frame frame_of(long id, int n) {
  Frame f;
  f.id = id;
  f.width = 800;
  f.height = 600;
  f.level_scale = {1.0f};
  f.descriptors = cv::Mat(n, 32, CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < n; ++i)
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(i), 300.0f), 31.0f, 0.0f, 1.0f, 0);
  f.map_points.assign(static_cast<std::size_t>(n), nullptr);
  f.outliers.assign(static_cast<std::size_t>(n), false);
  f.build_grid();
  return f;
}

// Cameras at x = 0 and x = 1 (and a third at x = 0.5): 20 near points (z = 1) seen by the
// first two only, 15 far ones (z = 10) seen by all three.
TEST(SlamEdgeFeaturesTest, HistogramsOfTheSharedLandmarks) {
  Map map;
  std::vector<KeyFrame*> kf;
  const double x[3] = {0.0, 1.0, 0.5};  // camera centres, looking along +z
  for (int k = 0; k < 3; ++k) {
    Frame f = frame_of(k, 40);
    f.X_CM = Eigen::Isometry3d(Eigen::Translation3d(-x[k], 0.0, 0.0));
    kf.push_back(map.add_keyframe(f));
  }
  ASSERT_NEAR(kf[1]->X_MC().translation().x(), 1.0, 1e-12);
  ASSERT_NEAR(kf[2]->X_MC().translation().x(), 0.5, 1e-12);
  for (int i = 0; i < 20; ++i) {
    MapPoint* mp = map.add_point(Eigen::Vector3d(0.5, 0.0, 1.0), 0);
    map.add_observation(kf[0], i, mp);
    map.add_observation(kf[1], i, mp);
    map.update_point(mp);
  }
  for (int i = 20; i < 35; ++i) {
    MapPoint* mp = map.add_point(Eigen::Vector3d(0.5, 0.0, 10.0), 0);
    for (KeyFrame* k : kf) map.add_observation(k, i, mp);
    map.update_point(mp);
  }
  for (KeyFrame* k : kf) map.update_connections(k);
  EdgeFeatureRanges ranges;
  ranges.observations_max = 2.0;
  const Vocabulary v = Vocabulary::load(default_vocabulary_path());
  const auto features = covisibility_edge_features(map, v, ranges);
  ASSERT_EQ(features.size(), 3u);
  const CovisibilityEdgeFeatures& f = features[0];
  EXPECT_EQ(f.i, 0);
  EXPECT_EQ(f.j, 1);
  EXPECT_EQ(f.weight, 35);
  // Near: parallax 2 atan(0.5) = 0.93 rad >= 0.35, last bin; distance 1.118 -> bin 2; no
  // other observer -> bin 0. Far: parallax 2 atan(0.05) = 0.0999 rad -> bin 2; distance
  // 10.01 -> last bin; one other observer -> bin 4 of [0, 2).
  EXPECT_EQ(f.parallax[7], 20);
  EXPECT_EQ(f.parallax[2], 15);
  EXPECT_EQ(f.distance[2], 20);
  EXPECT_EQ(f.distance[7], 15);
  EXPECT_EQ(f.observations[0], 20);
  EXPECT_EQ(f.observations[4], 15);
  EXPECT_EQ(std::accumulate(f.saliency.begin(), f.saliency.end(), 0), 35);
  // The idf of the word of a descriptor, in its bin.
  const double s = v.saliency(kf[0]->frame().descriptor(0));
  EXPECT_GE(s, 0.0);
  EXPECT_EQ(f.saliency[static_cast<std::size_t>(
                std::min(7, static_cast<int>(s / ranges.saliency_max * 8)))],
            35);
  EXPECT_EQ(features[1].weight, 15);  // 0-2
  ranges.parallax_max = 0.0;
  EXPECT_THROW(covisibility_edge_features(map, v, ranges), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
