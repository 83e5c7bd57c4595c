// SPDX-License-Identifier: MIT
// skyobs::bridge_ros without a ROS master: the messages CloudView and GpMapView make.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <Eigen/Geometry>

#include "dsaam/envelope.hpp"
#include "skyobs/bridge_ros/cloud_view.hpp"
#include "skyobs/link/link_signing.hpp"
#include "skyobs/msgs/decode.hpp"

namespace skyobs::bridge_ros {
namespace {

constexpr double kExact = 1e-12;
constexpr double kTight = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

aircraft_state_t state(int uav, std::int64_t utime, Eigen::Vector3d p, double psi,
                       double turn_radius = kInf) {
  aircraft_state_t s{};
  s.utime = utime;
  s.uav_id = uav;
  for (int k = 0; k < 3; ++k) s.p_WB[k] = p[k];
  s.psi = psi;
  s.gamma = 0.0;
  s.airspeed = 15.0;
  s.energy_j = 1e5;
  s.command.utime = utime;
  s.command.uav_id = uav;
  s.command.plan_id = -1;
  s.command.slice_index = -1;
  s.command.turn_radius = turn_radius;
  s.command.p_in = 0.0;
  s.command.airspeed = 15.0;
  return s;
}

gp_model_t model(double w_east, double w_west) {
  // Samples at z = 1000 on a line x in [-200, 200]: w = w_east for x > 0, w_west for x < 0.
  gp_model_t m{};
  m.utime = 10'000'000;
  m.model_id = 1;
  for (auto& h : m.hyperparameters) {
    h.length_scale[0] = h.length_scale[1] = h.length_scale[2] = 40.0;
    h.length_scale_t = 1000.0;
    h.sigma_f = 2.0;
    h.sigma_n = 0.1;
    h.log_marginal_likelihood = std::nan("");
  }
  for (int i = 0; i <= 20; ++i) {
    for (double y : {-150.0, -50.0, 50.0, 150.0}) {
      gp_sample_t s{};
      s.utime = 10'000'000;
      s.p_W[0] = -200.0 + 20.0 * i;
      s.p_W[1] = y;
      s.p_W[2] = 1000.0;
      s.wind_W[2] = s.p_W[0] > 0 ? w_east : w_west;
      m.samples.push_back(s);
    }
  }
  m.num_samples = static_cast<int>(m.samples.size());
  return m;
}

CloudViewConfig config() {
  CloudViewConfig c;
  c.num_uavs = 2;
  c.map.slice_margin = 0.0;
  return c;
}

TEST(CloudViewTest, TransformIsWorldToBodyWithHeadingFromEast) {
  CloudView view(config());
  // Heading pi/2: flying north. Straight flight: no roll, level: no pitch.
  const ViewUpdate u = view.on_state(state(1, 2'500'000, {10, 20, 900}, M_PI / 2), /*truth=*/true);
  ASSERT_EQ(u.transforms.size(), 1u);
  const auto& tf = u.transforms[0];
  EXPECT_EQ(tf.header.frame_id, "world");
  EXPECT_EQ(tf.child_frame_id, "uav_1");
  EXPECT_EQ(tf.header.stamp, ros::Time(2, 500'000'000));
  EXPECT_NEAR(tf.transform.translation.z, 900.0, kExact);
  const auto& r = tf.transform.rotation;
  const Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  // Body x (forward) points north (+y), body y (left) points west (-x), body z up.
  EXPECT_TRUE((q * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), kTight));
  EXPECT_TRUE((q * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX(), kTight));
  ASSERT_TRUE(u.clock.has_value());
  EXPECT_EQ(*u.clock, ros::Time(2, 500'000'000));
}

TEST(CloudViewTest, LeftTurnBanksLeft) {
  CloudView view(config());
  const ViewUpdate u = view.on_state(state(0, 0, {0, 0, 900}, 0.0, /*turn_radius=*/40.0), true);
  const auto& r = u.transforms.at(0).transform.rotation;
  const Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  // Banked left: the left wing (body +y) points down.
  EXPECT_LT((q * Eigen::Vector3d::UnitY()).z(), -0.1);
}

TEST(CloudViewTest, TruthHidesTheEstimateButBothMoveTheClock) {
  CloudView view(config());
  EXPECT_EQ(view.on_state(state(0, 0, {0, 0, 900}, 0), false).transforms.size(), 1u);
  EXPECT_EQ(view.on_state(state(0, 100'000, {1, 0, 900}, 0), true).transforms.size(), 1u);
  const ViewUpdate u = view.on_state(state(0, 1'000'000, {5, 0, 900}, 0), false);
  EXPECT_TRUE(u.transforms.empty());
  ASSERT_TRUE(u.clock.has_value());
  // The path's first pose came from the estimate; the truth 0.1 s later is too soon for
  // another, and the later estimate is not shown.
  ASSERT_EQ(view.executed_path(0).poses.size(), 1u);
  EXPECT_EQ(view.executed_path(0).poses.back().pose.position.x, 0.0);
}

// A live station's status names the vehicles it holds stale: drawn grey, labelled so, until a
// status no longer names them; a name that only begins like a vehicle's is not it.
TEST(CloudViewTest, StaleVehiclesOfTheLiveStatusAreGreyedUntilBack) {
  CloudViewConfig c = config();
  c.num_uavs = 2;
  CloudView view(c);
  view.on_state(state(0, 1'000'000, {0, 0, 900}, 0), false);
  view.on_state(state(1, 1'000'000, {50, 0, 900}, 0), false);
  auto uav_marker = [&](const char* ns, int id) {
    for (const auto& m : view.markers().markers)
      if (m.ns == ns && m.id == id) return m;
    ADD_FAILURE() << "no marker " << ns << " " << id;
    return visualization_msgs::Marker{};
  };
  const auto yellow = uav_marker("uav", 1).color;
  mission_status_t s{};
  s.utime = 5'000'000;
  s.num_uavs = 2;
  s.energy_j = {1e5, 1e5};
  s.message = "stale: firmware1";
  const ViewUpdate u = view.on_status(s);
  EXPECT_TRUE(u.markers);
  ASSERT_TRUE(u.clock.has_value());
  EXPECT_EQ(*u.clock, ros::Time(5, 0));
  EXPECT_FALSE(view.stale(0));
  EXPECT_TRUE(view.stale(1));
  EXPECT_NE(uav_marker("uav", 1).color.b, yellow.b);
  EXPECT_EQ(uav_marker("uav", 0).color.b, yellow.b);
  EXPECT_EQ(uav_marker("uav_label", 1).text, "uav_1 (stale)");
  s.utime = 6'000'000;
  s.message = "stale: firmware10";  // another vehicle, not firmware1
  view.on_status(s);
  EXPECT_FALSE(view.stale(1));
  EXPECT_EQ(uav_marker("uav_label", 1).text, "uav_1");
  // Fed as datagrams too, signed as a live station signs them (the signature ignored).
  s.utime = 7'000'000;
  s.message = "stale: firmware0 firmware1";
  skyobs::link::LinkSigner signer(skyobs::link::make_link_key({{7}}, "test"), "station");
  const std::vector<std::uint8_t> b =
      skyobs::link::wire_bytes(&signer, "live/status", skyobs::msgs::encode(s));
  ASSERT_TRUE(view.feed("live/status", b.data(), b.size()).has_value());
  EXPECT_TRUE(view.stale(0));
  EXPECT_TRUE(view.stale(1));
}

TEST(CloudViewTest, ExecutedPathHasOnePosePerPeriod) {
  CloudView view(config());
  int published = 0;
  for (int k = 0; k <= 40; ++k) {  // 4 s of truth at 10 Hz
    const ViewUpdate u = view.on_state(state(0, k * 100'000, {1.5 * k, 0, 900}, 0), true);
    published += static_cast<int>(u.executed_paths.size());
  }
  EXPECT_EQ(published, 5);  // t = 0, 1, 2, 3, 4 s
  ASSERT_EQ(view.executed_path(0).poses.size(), 5u);
  EXPECT_EQ(view.executed_path(0).header.frame_id, "world");
  EXPECT_NEAR(view.executed_path(0).poses[2].pose.position.x, 30.0, kExact);
}

control_plan_t straight_plan(int uav, std::int64_t start, int slices) {
  control_plan_t p{};
  p.utime = start;
  p.uav_id = uav;
  p.plan_id = 3;
  p.start_utime = start;
  p.slice_duration_us = 1'000'000;
  p.airspeed = 15.0;
  p.num_slices = slices;
  p.turn_radius.assign(static_cast<std::size_t>(slices), kInf);
  // Level-flight power, so that the straight line stays level.
  const firmware::AircraftModel model(firmware::AircraftParams::mako());
  p.p_in.assign(static_cast<std::size_t>(slices), model.level_flight_power(15.0, kInf));
  p.utility = 0.75;
  return p;
}

TEST(CloudViewTest, StraightPlanInStillAirRollsOutAlongTheHeading) {
  CloudViewConfig c = config();
  c.rollout_step_s = 0.5;
  CloudView view(c);
  // The state is 2 s before the plan's start, flying straight east: propagated first.
  const firmware::AircraftModel model(firmware::AircraftParams::mako());
  aircraft_state_t s = state(0, 8'000'000, {0, 0, 900}, 0.0);
  s.command.p_in = model.level_flight_power(15.0, kInf);
  view.on_state(s, true);
  const ViewUpdate u = view.on_plan(straight_plan(0, 10'000'000, 20));
  ASSERT_EQ(u.planned_paths, std::vector<int>{0});
  const nav_msgs::Path& path = view.planned_path(0);
  ASSERT_FALSE(path.poses.empty());
  // From t = 8 s to t = 30 s at 15 m/s east, level.
  EXPECT_NEAR(path.poses.front().pose.position.x, 15.0 * 0.5, 1e-6);
  EXPECT_NEAR(path.poses.back().pose.position.x, 15.0 * 22.0, 1e-6);
  EXPECT_NEAR(path.poses.back().pose.position.y, 0.0, 1e-6);
  EXPECT_NEAR(path.poses.back().pose.position.z, 900.0, 1e-6);
  EXPECT_EQ(path.poses.back().header.stamp, ros::Time(30, 0));
  for (std::size_t i = 1; i < path.poses.size(); ++i) {
    EXPECT_LT(path.poses[i - 1].header.stamp, path.poses[i].header.stamp) << i;
  }
  // The plan is drawn in the marker array, coloured by its utility (0.75 of [0, 1]).
  bool found = false;
  for (const auto& m : view.markers().markers) {
    if (m.ns != "plans") continue;
    found = true;
    EXPECT_EQ(m.points.size(), path.poses.size());
    EXPECT_NEAR(m.color.g, 0.75, 1e-6);
    EXPECT_NEAR(m.color.r, 0.25, 1e-6);
  }
  EXPECT_TRUE(found);
}

TEST(CloudViewTest, PlanRollOutDriftsWithTheMeanWind) {
  CloudView still(config()), windy(config());
  // A uniform 2 m/s north wind everywhere: the GP mean is close to it near the samples.
  gp_model_t m = model(0.0, 0.0);
  for (auto& s : m.samples) s.wind_W[1] = 2.0;
  windy.on_gp_model(m);
  const aircraft_state_t s = state(0, 10'000'000, {0, 0, 1000}, 0.0);
  still.on_state(s, true);
  windy.on_state(s, true);
  still.on_plan(straight_plan(0, 10'000'000, 5));
  windy.on_plan(straight_plan(0, 10'000'000, 5));
  const double drift = windy.planned_path(0).poses.back().pose.position.y -
                       still.planned_path(0).poses.back().pose.position.y;
  // Each 1 s slice flies in the mean wind at its start (thesis 1.3): the drift is the sum.
  double expected = 0.0;
  for (const auto& p : windy.planned_path(0).poses) {
    const double t = p.header.stamp.toSec();
    if (t < 15.0 && std::abs(t - std::round(t)) < 1e-9) {
      const Eigen::Vector3d p_W(p.pose.position.x, p.pose.position.y, p.pose.position.z);
      expected += windy.map().mean_wind(p_W, t).y() * 1.0;
    }
  }
  EXPECT_NEAR(drift, expected, 1e-9);
  EXPECT_GT(drift, 0.7 * 2.0 * 5.0);  // the 2 m/s wind, as the GP sees it between its rows
}

TEST(CloudViewTest, OctreeIsOccupiedWhereTheUpdraftExceedsTheThreshold) {
  CloudView view(config());
  const ViewUpdate u = view.on_gp_model(model(/*east=*/2.0, /*west=*/-1.0));
  EXPECT_TRUE(u.octree);
  const octomap::ColorOcTree* tree = view.octree();
  ASSERT_NE(tree, nullptr);
  EXPECT_DOUBLE_EQ(tree->getResolution(), 10.0);
  auto occupied = [&](double x, double y, double z) {
    const octomap::ColorOcTreeNode* n = tree->search(x, y, z);
    return n != nullptr && tree->isNodeOccupied(n);
  };
  EXPECT_TRUE(occupied(105, 5, 995));
  EXPECT_TRUE(occupied(105, 5, 1005));
  EXPECT_FALSE(occupied(-105, 5, 995));
  // The box (400 x 400 x 20 m) is 40 x 40 x 2 voxels, all known, none outside it.
  std::size_t leaves = 0, full = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) {
    leaves += static_cast<std::size_t>(std::lround(std::pow(it.getSize() / 10.0, 3)));
    EXPECT_LE(std::abs(it.getZ() - 1000.0), 10.0);
    if (tree->isNodeOccupied(*it)) ++full;
  }
  EXPECT_EQ(leaves, 40u * 40u * 2u);
  EXPECT_GT(full, 40u * 2u * 10u);  // a good part of the east half (x > 0)
  EXPECT_LT(full, 40u * 2u * 25u);  // and not the west half
  // Coloured by w: red-ish where it is strongest.
  const octomap::ColorOcTreeNode* n = tree->search(105.0, 5.0, 995.0);
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->getColor().r, 255);
  EXPECT_EQ(n->getColor().b, 0);
  // The marker has one cube per occupied voxel.
  ASSERT_EQ(view.octree_markers().markers.size(), 1u);
  const auto& cubes = view.octree_markers().markers[0];
  EXPECT_EQ(cubes.type, visualization_msgs::Marker::CUBE_LIST);
  EXPECT_EQ(cubes.points.size(), full);
  EXPECT_EQ(cubes.colors.size(), full);
  // It writes as a .ot that reads back with its colours.
  const std::string path = ::testing::TempDir() + "bridge_ros_octree.ot";
  ASSERT_TRUE(tree->write(path));
  std::unique_ptr<octomap::AbstractOcTree> back(octomap::AbstractOcTree::read(path));
  auto* color_back = dynamic_cast<octomap::ColorOcTree*>(back.get());
  ASSERT_NE(color_back, nullptr);
  EXPECT_EQ(color_back->size(), tree->size());
}

TEST(CloudViewTest, OctreeWithoutUpdraftsDeletesItsMarker) {
  CloudView view(config());
  view.on_gp_model(model(0.0, 0.0));  // no updraft anywhere
  ASSERT_EQ(view.octree_markers().markers.size(), 1u);
  const auto& m = view.octree_markers().markers[0];
  EXPECT_TRUE(m.points.empty());
  EXPECT_EQ(m.action, visualization_msgs::Marker::DELETE);  // rviz rejects an empty CUBE_LIST
}

TEST(CloudViewTest, OctreeReachesDownToOctreeBottom) {
  CloudViewConfig c = config();
  c.map.octree_bottom = 900.0;  // voxel centres 905 ... 1005: 11 layers
  CloudView view(c);
  view.on_gp_model(model(2.0, -1.0));
  std::size_t leaves = 0;
  double z_min = 1e9;
  for (auto it = view.octree()->begin_leafs(); it != view.octree()->end_leafs(); ++it) {
    leaves += static_cast<std::size_t>(std::lround(std::pow(it.getSize() / 10.0, 3)));
    z_min = std::min(z_min, it.getZ() - it.getSize() / 2 + 5.0);
  }
  EXPECT_EQ(leaves, 40u * 40u * 11u);
  EXPECT_NEAR(z_min, 905.0, kTight);
  c.map.octree_bottom = 1010.0;  // not below the box's top
  EXPECT_THROW(CloudView{c}, std::invalid_argument);
}

TEST(CloudViewTest, SliceAtTheUavAltitudeHasWAndItsStd) {
  CloudView view(config());
  view.on_gp_model(model(2.0, -1.0));
  const ViewUpdate u = view.on_state(state(1, 11'000'000, {0, 0, 1000}, 0.0), true);
  ASSERT_EQ(u.slices, std::vector<int>{1});
  const sensor_msgs::PointCloud2& cloud = view.slice(1);
  EXPECT_EQ(cloud.header.frame_id, "world");
  std::vector<std::string> names;
  for (const auto& f : cloud.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "w", "w_std"}));
  EXPECT_EQ(cloud.width * cloud.height, 41u * 41u);
  EXPECT_TRUE(cloud.is_dense);
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), z(cloud, "z"), w(cloud, "w"),
      s(cloud, "w_std");
  double w_east = 0, w_west = 0, std_max = 0, std_min = 1e9;
  for (; x != x.end(); ++x, ++z, ++w, ++s) {
    EXPECT_FLOAT_EQ(*z, 1000.0f);
    if (*x > 50) w_east = std::max(w_east, double(*w));
    if (*x < -50) w_west = std::min(w_west, double(*w));
    std_max = std::max(std_max, double(*s));
    std_min = std::min(std_min, double(*s));
  }
  EXPECT_NEAR(w_east, 2.0, 0.2);
  EXPECT_NEAR(w_west, -1.0, 0.2);
  EXPECT_LT(std_min, 0.2);  // on the samples' line
  EXPECT_GT(std_max, 1.0);  // 150 m from it at the box corners, near sigma_f
  EXPECT_LE(std_max, 2.0 + 1e-6);
  // A small climb keeps the slice, a climb of slice_resample_dz redoes it.
  EXPECT_TRUE(view.on_state(state(1, 11'100'000, {0, 0, 1005}, 0.0), true).slices.empty());
  EXPECT_EQ(view.on_state(state(1, 11'200'000, {0, 0, 1010}, 0.0), true).slices,
            std::vector<int>{1});
}

TEST(CloudViewTest, MarkersShowTheBoxUavsAndWindArrows) {
  CloudViewConfig c = config();
  c.max_wind_arrows = 3;
  CloudView view(c);
  view.on_state(state(0, 0, {0, 0, 900}, 0.0), true);
  for (int k = 0; k < 5; ++k) {
    wind_sample_t s{};
    s.utime = k * 1'000'000;
    s.uav_id = 0;
    s.p_WB[2] = 900;
    s.wind_W[2] = 1.0;
    view.on_wind_sample(s);
  }
  int boxes = 0, uavs = 0, arrows = 0, spheres = 0;
  std::vector<int> arrow_ids;
  for (const auto& m : view.markers().markers) {
    EXPECT_EQ(m.header.frame_id, "world");
    if (m.ns == "box") {
      ++boxes;
      EXPECT_EQ(m.points.size(), 24u);  // 12 edges
      EXPECT_EQ(m.color.g, 0.0f);
    } else if (m.ns == "uav") {
      ++uavs;
      EXPECT_EQ(m.type, visualization_msgs::Marker::TRIANGLE_LIST);
      EXPECT_EQ(m.points.size() % 3, 0u);
    } else if (m.ns == "uav_position") {
      ++spheres;
      EXPECT_EQ(m.type, visualization_msgs::Marker::SPHERE);
    } else if (m.ns == "wind_samples") {
      ++arrows;
      arrow_ids.push_back(m.id);
      ASSERT_EQ(m.points.size(), 2u);
      EXPECT_NEAR(m.points[1].z - m.points[0].z, 10.0, kExact);  // 1 m/s x 10 s
    }
  }
  EXPECT_EQ(boxes, 1);
  EXPECT_EQ(uavs, 1);  // uav_1 has no state yet
  EXPECT_EQ(spheres, 1);
  EXPECT_EQ(arrows, 3);
  EXPECT_EQ(arrow_ids, (std::vector<int>{2, 0, 1}));  // samples 2, 3, 4 of 5, ids cycling
}

// What follows a message on the wire, DSAAM's header (a log, a simulation's LCM flows) or
// a link signature (a live station), is left out; other trailing bytes are refused.
TEST(CloudViewTest, FeedDecodesDatagramsWithTrailingBytes) {
  CloudView view(config());
  const aircraft_state_t s = state(1, 3'000'000, {1, 2, 3}, 0.5);
  dsaam::Message m;
  m.t = s.utime;
  m.next = s.utime + 1;
  m.payload = std::make_shared<aircraft_state_t>(s);
  std::vector<std::uint8_t> data;
  dsaam::encode_data(dsaam::codec_for<aircraft_state_t>(), m, 1, 2, data);
  const auto u = view.feed("flight1/truth", data.data(), data.size());
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->transforms.size(), 1u);
  skyobs::link::LinkSigner signer(skyobs::link::make_link_key({{7}}, "test"), "firmware1");
  const std::vector<std::uint8_t> signed_state =
      skyobs::link::wire_bytes(&signer, "firmware1/state", skyobs::msgs::encode(s));
  EXPECT_TRUE(view.feed("firmware1/state", signed_state.data(), signed_state.size()).has_value());
  EXPECT_FALSE(view.feed("flight1/sensors", data.data(), data.size()).has_value());
  EXPECT_THROW(view.feed("mapper/gp_model", data.data(), 8), std::invalid_argument);
  std::vector<std::uint8_t> junk = skyobs::msgs::encode(s);
  junk.resize(junk.size() + 40, 0xAB);
  try {
    view.feed("firmware1/state", junk.data(), junk.size());
    ADD_FAILURE() << "trailing junk accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("40 trailing bytes"), std::string::npos) << e.what();
  }
}

TEST(CloudViewTest, ChannelsAreExactlyTheOnesFeedShows) {
  const CloudView view(config());
  const std::vector<std::string> channels = view.channels();
  // The model, a live station's status, and four per UAV.
  EXPECT_EQ(channels.size(), 2u + 4u * static_cast<std::size_t>(config().num_uavs));
  // Feed decodes each (two bytes are no message of any of them) ...
  CloudView fed(config());
  const std::uint8_t two[2] = {1, 2};
  for (const auto& c : channels) EXPECT_THROW(fed.feed(c, two, 2), std::invalid_argument) << c;
  // ... and ignores the mission's other channels, which are not listed.
  for (const std::string c : {"flight0/sensors", "firmware1/actuators", "DSAAM_HELLO"}) {
    EXPECT_FALSE(fed.feed(c, two, 2).has_value()) << c;
    EXPECT_EQ(std::count(channels.begin(), channels.end(), c), 0) << c;
  }
  // A live station's view leaves out a simulator's truth, which it does not show.
  CloudViewConfig live = config();
  live.show_truth = false;
  const CloudView live_view(live);
  EXPECT_EQ(live_view.channels().size(), 2u + 3u * static_cast<std::size_t>(live.num_uavs));
  CloudView live_fed(live);
  EXPECT_FALSE(live_fed.feed("flight0/truth", two, 2).has_value());
}

TEST(CloudViewTest, RejectsBadInput) {
  CloudView view(config());
  EXPECT_THROW(view.on_state(state(2, 0, {0, 0, 0}, 0), true), std::invalid_argument);
  control_plan_t bad = straight_plan(0, 0, 3);
  bad.num_slices = 4;
  EXPECT_THROW(view.on_plan(bad), std::invalid_argument);
  CloudViewConfig c = config();
  c.map.voxel_size = 0.0;
  EXPECT_THROW(CloudView{c}, std::invalid_argument);
  c = config();
  c.num_uavs = 0;
  EXPECT_THROW(CloudView{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::bridge_ros
