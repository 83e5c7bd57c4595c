// SPDX-License-Identifier: MIT
#include "skyobs/slam/map.hpp"

#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

namespace skyobs::slam {
namespace {

// A frame of n keypoints on a line, with distinct descriptors.
Frame synthetic_frame(long id, int n) {
  Frame f;
  f.id = id;
  f.width = 800;
  f.height = 600;
  f.level_scale = {1.0f, 1.2f};
  f.descriptors = cv::Mat(n, 32, CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < n; ++i) {
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(10 + i), 300.0f), 31.0f, 0.0f, 1.0f, 0);
    f.descriptors.at<std::uint8_t>(i, i % 32) = static_cast<std::uint8_t>(1 + i);
  }
  f.build_grid();
  return f;
}

// Points seen by the listed keyframes, each keyframe using its next free keypoint.
void share(Map* map, const std::vector<KeyFrame*>& kfs, int count, std::vector<int>* next) {
  for (int k = 0; k < count; ++k) {
    MapPoint* mp = map->add_point(Eigen::Vector3d(0.0, 0.0, 1.0), kfs.front()->id());
    for (KeyFrame* kf : kfs)
      map->add_observation(kf, (*next)[static_cast<std::size_t>(kf->id())]++, mp);
    map->update_point(mp);
  }
}

TEST(SlamMapTest, CovisibilityEdgesNeedFifteenSharedPoints) {
  Map map;
  std::vector<KeyFrame*> kf;
  for (int i = 0; i < 4; ++i) kf.push_back(map.add_keyframe(synthetic_frame(i, 100)));
  std::vector<int> next(4, 0);
  share(&map, {kf[0], kf[1]}, 20, &next);
  share(&map, {kf[1], kf[2]}, 16, &next);
  share(&map, {kf[0], kf[2]}, 5, &next);  // below the threshold
  share(&map, {kf[2], kf[3]}, 4, &next);  // kf 3's only neighbour: kept though weak
  for (KeyFrame* k : kf) map.update_connections(k);

  EXPECT_EQ(kf[0]->weight(1), 20);
  EXPECT_EQ(kf[1]->weight(0), 20);
  EXPECT_EQ(kf[1]->weight(2), 16);
  EXPECT_EQ(kf[0]->weight(2), 0);
  EXPECT_EQ(kf[3]->weight(2), 4);
  EXPECT_EQ(kf[1]->best_covisible(-1), (std::vector<long>{0, 2}));
  EXPECT_EQ(kf[1]->best_covisible(1), (std::vector<long>{0}));
  const auto edges = map.covisibility_edges();
  ASSERT_EQ(edges.size(), 3u);
  EXPECT_EQ(edges[0].i, 0);
  EXPECT_EQ(edges[0].j, 1);
  EXPECT_EQ(edges[0].weight, 20);
  // Spanning tree: each keyframe under its heaviest neighbour when it joined.
  EXPECT_EQ(kf[0]->parent(), -1);
  EXPECT_EQ(kf[1]->parent(), 0);
  EXPECT_EQ(kf[2]->parent(), 1);
  EXPECT_EQ(kf[3]->parent(), 2);
  EXPECT_EQ(map.spanning_tree(), (std::vector<std::pair<long, long>>{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_EQ(kf[1]->children(), (std::set<long>{2}));
}

// A keyframe whose only edge is a weak one to a neighbour that has better ones keeps that
// edge when the neighbour's connections are updated: it never sits alone in the graph while
// it shares points (every later snapshot would be disconnected).
TEST(SlamMapTest, AKeyframeKeepsItsBestEdgeWhenItsNeighbourUpdates) {
  Map map;
  std::vector<KeyFrame*> kf;
  for (int i = 0; i < 4; ++i) kf.push_back(map.add_keyframe(synthetic_frame(i, 100)));
  std::vector<int> next(4, 0);
  share(&map, {kf[0], kf[1]}, 20, &next);
  share(&map, {kf[1], kf[2]}, 16, &next);
  share(&map, {kf[2], kf[3]}, 4, &next);
  for (KeyFrame* k : kf) map.update_connections(k);
  ASSERT_EQ(kf[3]->weight(2), 4);
  ASSERT_EQ(map.covisibility_components().size(), 1u);

  map.update_connections(kf[2]);  // kf 3 is not kf 2's best, and has 4 < 15 points with it
  EXPECT_EQ(kf[3]->weight(2), 4);
  EXPECT_EQ(kf[2]->weight(3), 4);
  EXPECT_EQ(kf[2]->best_covisible(-1), (std::vector<long>{1, 3}));
  EXPECT_EQ(map.covisibility_components(), (std::vector<std::vector<long>>{{0, 1, 2, 3}}));

  // Once kf 3 shares nothing any more, it is alone: a component of its own.
  for (std::size_t i = 0; i < kf[3]->frame().size(); ++i) {
    MapPoint* mp = kf[3]->map_point(i);
    if (mp != nullptr) map.erase_observation(kf[3], mp);
  }
  map.update_connections(kf[2]);
  EXPECT_EQ(kf[3]->weight(2), 0);
  EXPECT_TRUE(kf[3]->connections().empty());
  EXPECT_EQ(map.covisibility_components(), (std::vector<std::vector<long>>{{0, 1, 2}, {3}}));
}

TEST(SlamMapTest, ComponentsAreListedLargestFirst) {
  Map map;
  std::vector<KeyFrame*> kf;
  for (int i = 0; i < 6; ++i) kf.push_back(map.add_keyframe(synthetic_frame(i, 100)));
  std::vector<int> next(6, 0);
  share(&map, {kf[0], kf[1]}, 20, &next);
  share(&map, {kf[2], kf[3]}, 20, &next);
  share(&map, {kf[3], kf[4]}, 20, &next);
  for (KeyFrame* k : kf) map.update_connections(k);
  EXPECT_EQ(map.covisibility_components(),
            (std::vector<std::vector<long>>{{2, 3, 4}, {0, 1}, {5}}));
}

TEST(SlamMapTest, EssentialGraphIsTheTreeAndTheStrongEdges) {
  Map map;
  std::vector<KeyFrame*> kf;
  for (int i = 0; i < 3; ++i) kf.push_back(map.add_keyframe(synthetic_frame(i, 400)));
  std::vector<int> next(3, 0);
  share(&map, {kf[0], kf[1]}, 120, &next);
  share(&map, {kf[1], kf[2]}, 30, &next);
  share(&map, {kf[0], kf[2]}, 110, &next);
  for (KeyFrame* k : kf) map.update_connections(k);
  // Tree: 1 under 0 (its only neighbour when it joined), 2 under 0 (110 > 30).
  EXPECT_EQ(kf[2]->parent(), 0);
  const auto strong = map.essential_graph(100);
  ASSERT_EQ(strong.size(), 2u);  // 0-1 (120, tree and strong), 0-2 (110, tree and strong)
  EXPECT_EQ(strong[0].j, 1);
  EXPECT_EQ(strong[1].j, 2);
  EXPECT_EQ(map.essential_graph(20).size(), 3u);  // with 1-2 (30)
}

TEST(SlamMapTest, ErasingObservationsTurnsAPointBadAndDetachesIt) {
  Map map;
  KeyFrame* a = map.add_keyframe(synthetic_frame(0, 10));
  KeyFrame* b = map.add_keyframe(synthetic_frame(1, 10));
  KeyFrame* c = map.add_keyframe(synthetic_frame(2, 10));
  MapPoint* mp = map.add_point(Eigen::Vector3d(1, 2, 3), 0);
  map.add_observation(a, 3, mp);
  map.add_observation(b, 4, mp);
  map.add_observation(c, 5, mp);
  EXPECT_EQ(mp->num_observations(), 3);
  map.erase_observation(b, mp);
  EXPECT_FALSE(mp->bad());
  EXPECT_EQ(b->map_point(4), nullptr);
  map.erase_observation(c, mp);  // one observation left: no longer a landmark
  EXPECT_TRUE(mp->bad());
  EXPECT_EQ(a->map_point(3), nullptr);
  EXPECT_EQ(map.num_points(), 0u);
}

TEST(SlamMapTest, AKeypointObservesOnePoint) {
  Map map;
  KeyFrame* a = map.add_keyframe(synthetic_frame(0, 10));
  MapPoint* p = map.add_point(Eigen::Vector3d(1, 2, 3), 0);
  MapPoint* q = map.add_point(Eigen::Vector3d(1, 2, 4), 0);
  map.add_observation(a, 1, p);
  EXPECT_THROW(map.add_observation(a, 1, q), std::invalid_argument);
}

TEST(SlamMapTest, RepresentativeDescriptorIsTheMedoid) {
  Map map;
  std::vector<KeyFrame*> kf;
  for (int i = 0; i < 3; ++i) kf.push_back(map.add_keyframe(synthetic_frame(i, 4)));
  // Descriptors of keypoint 0: 0x00, 0x0f, 0x1f (distances 4, 5, 1): the median distances are
  // 4, 1, 1; the earlier of the tied keyframes wins.
  const std::uint8_t bytes[3] = {0x00, 0x0f, 0x1f};
  for (int i = 0; i < 3; ++i) {
    cv::Mat d = kf[static_cast<std::size_t>(i)]->frame().descriptors;
    d.row(0).setTo(cv::Scalar(0));
    d.at<std::uint8_t>(0, 0) = bytes[i];
  }
  MapPoint* mp = map.add_point(Eigen::Vector3d(0, 0, 5), 0);
  for (KeyFrame* k : kf) map.add_observation(k, 0, mp);
  map.update_point(mp);
  EXPECT_EQ(mp->descriptor()[0], 0x0f);
}

// Culling keyframe 1 of the chain 0 - 1 - 2, 3: its child 2 moves under the candidate it shares
// most with (0, its grandparent), points it held with one other keyframe turn bad, and the
// edges go; the first keyframe and loop keyframes are never removed.
TEST(SlamMapTest, ErasingAKeyframeReparentsItsChildren) {
  Map map;
  std::vector<KeyFrame*> kf;
  for (int i = 0; i < 4; ++i) kf.push_back(map.add_keyframe(synthetic_frame(i, 100)));
  std::vector<int> next(4, 0);
  share(&map, {kf[0], kf[1]}, 20, &next);
  share(&map, {kf[0], kf[1], kf[2]}, 20, &next);
  share(&map, {kf[1], kf[2], kf[3]}, 20, &next);
  for (KeyFrame* k : kf) map.update_connections(k);
  ASSERT_EQ(kf[2]->parent(), 1);
  ASSERT_EQ(kf[3]->parent(), 1);
  const std::size_t points = map.num_points();
  EXPECT_FALSE(map.erase_keyframe(kf[0]));  // the gauge
  map.add_loop_edge(3, 0);
  EXPECT_FALSE(map.erase_keyframe(kf[3]));  // closes a loop
  ASSERT_TRUE(map.erase_keyframe(kf[1]));
  EXPECT_EQ(map.num_keyframes(), 3u);
  EXPECT_EQ(map.num_points(), points - 20);  // those seen by 0 and 1 only
  EXPECT_EQ(kf[2]->parent(), 0);             // 20 points shared with 0
  EXPECT_EQ(kf[3]->parent(), 2);             // 20 with 2, none with 0
  EXPECT_EQ(kf[0]->children(), (std::set<long>{2}));
  EXPECT_EQ(kf[0]->weight(1), 0);
  EXPECT_EQ(kf[2]->weight(3), 20);
  for (const auto& [child, parent] : std::vector<std::pair<long, long>>{{2, 0}, {3, 2}}) {
    EXPECT_EQ(map.keyframe(child)->parent(), parent);
  }
  for (MapPoint* mp : map.points()) EXPECT_EQ(mp->observations().count(1), 0u);
}

}  // namespace
}  // namespace skyobs::slam
