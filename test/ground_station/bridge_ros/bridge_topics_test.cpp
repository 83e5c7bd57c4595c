// SPDX-License-Identifier: MIT
// `skyobs bridge_ros` end to end: a roscore of the test's own, a short cloud mission
// recorded by `skyobs cloud`, the bridge replaying it (--log, and live over LCM from
// lcm-logplayer), and a roscpp subscriber that checks topics, types, frames and counts.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nav_msgs/Path.h>
#include <octomap/ColorOcTree.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <lcm/lcm-cpp.hpp>
#include <skyobs/aircraft_state_t.hpp>

#include "ros_master.hpp"
#include "skyobs/mission/flow_log.hpp"

namespace skyobs::bridge_ros::test {
namespace {

namespace fs = std::filesystem;

constexpr int kUavs = 2;  // test/sim/missions/cloud/cloud_small.yaml

std::string shell(const std::string& command) {
  const int rc = std::system(command.c_str());
  if (rc != 0) throw std::runtime_error("command failed (" + std::to_string(rc) + "): " + command);
  return command;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// "published TOPIC N" lines of the bridge's output.
std::map<std::string, long> published_counts(const std::string& output) {
  std::map<std::string, long> counts;
  std::istringstream in(output);
  std::string word, topic;
  long n = 0;
  while (in >> word) {
    if (word == "published" && in >> topic >> n) counts[topic] = n;
  }
  return counts;
}

// Everything the checker received, per topic.
struct Received {
  std::mutex mu;
  std::map<std::string, long> counts;
  std::map<std::string, std::string> types;  // from the connection header
  std::vector<tf2_msgs::TFMessage> tf;
  rosgraph_msgs::Clock last_clock;
  std::map<std::string, nav_msgs::Path> last_path;
  std::map<std::string, sensor_msgs::PointCloud2> last_cloud;
  std::map<std::string, visualization_msgs::MarkerArray> last_markers;
};

class Checker {
 public:
  explicit Checker(ros::NodeHandle& nh) {
    add<tf2_msgs::TFMessage>(nh, "/tf",
                             [this](const tf2_msgs::TFMessage& m) { r.tf.push_back(m); });
    add<rosgraph_msgs::Clock>(nh, "/clock",
                              [this](const rosgraph_msgs::Clock& m) { r.last_clock = m; });
    for (const char* t : {"/skyobs/markers", "/skyobs/gp_octomap"}) {
      const std::string topic = t;
      add<visualization_msgs::MarkerArray>(
          nh, topic,
          [this, topic](const visualization_msgs::MarkerArray& m) { r.last_markers[topic] = m; });
    }
    for (int i = 0; i < kUavs; ++i) {
      const std::string uav = "/skyobs/uav_" + std::to_string(i);
      for (const std::string& topic : {uav + "/path", uav + "/plan"}) {
        add<nav_msgs::Path>(nh, topic,
                            [this, topic](const nav_msgs::Path& m) { r.last_path[topic] = m; });
      }
      const std::string topic = uav + "/gp_slice";
      add<sensor_msgs::PointCloud2>(
          nh, topic, [this, topic](const sensor_msgs::PointCloud2& m) { r.last_cloud[topic] = m; });
    }
  }

  // Waits until nothing has arrived for `quiet` [s].
  void wait_quiet(double quiet) {
    long last = -1;
    for (;;) {
      std::this_thread::sleep_for(std::chrono::duration<double>(quiet));
      std::lock_guard<std::mutex> lock(r.mu);
      long total = 0;
      for (const auto& [t, n] : r.counts) total += n;
      if (total == last) return;
      last = total;
    }
  }

  Received r;

 private:
  template <class T, class F>
  void add(ros::NodeHandle& nh, const std::string& topic, F on_message) {
    boost::function<void(const ros::MessageEvent<T const>&)> cb =
        [this, topic, on_message](const ros::MessageEvent<T const>& e) {
          std::lock_guard<std::mutex> lock(r.mu);
          ++r.counts[topic];
          r.types[topic] = e.getConnectionHeader().at("type");
          on_message(*e.getMessage());
        };
    subs_.push_back(nh.subscribe<T>(topic, 100000, cb));
  }
  std::vector<ros::Subscriber> subs_;
};

class BridgeTopicsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::path(::testing::TempDir()) /
                        ("bridge_ros_topics_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    master_ = new skyobs::test::RosMaster((*dir_ / "ros").string());
    shell(std::string(SKYOBS_TOOLS_DIR) + "/skyobs cloud --config " + SKYOBS_SMALL_CONFIG +
          " --out " + (*dir_ / "run").string() + " --no-figures > " +
          (*dir_ / "cloud.txt").string() + " 2>&1");
    int argc = 1;
    char name[] = "bridge_ros_topics_test";
    char* argv[] = {name, nullptr};
    ros::init(argc, argv, "bridge_ros_checker", ros::init_options::NoSigintHandler);
  }
  static void TearDownTestSuite() {
    ros::shutdown();
    delete master_;  // stops roscore
    master_ = nullptr;
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string log_path() { return (*dir_ / "run" / "log.lcm").string(); }

  static fs::path* dir_;
  static skyobs::test::RosMaster* master_;
};
fs::path* BridgeTopicsTest::dir_ = nullptr;
skyobs::test::RosMaster* BridgeTopicsTest::master_ = nullptr;

std::map<std::string, long> channel_counts(const std::vector<mission::LogEvent>& events) {
  std::map<std::string, long> n;
  for (const auto& e : events) ++n[e.channel];
  return n;
}

TEST_F(BridgeTopicsTest, ReplayPublishesEveryTopicWithItsTypesFramesAndCounts) {
  const auto events = mission::read_lcm_log(log_path());
  const auto channels = channel_counts(events);
  ros::NodeHandle nh;
  Checker checker(nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  const fs::path out = *dir_ / "out";
  const fs::path output = *dir_ / "bridge.txt";
  shell(std::string(SKYOBS_TOOLS_DIR) + "/skyobs bridge_ros --log " + log_path() +
        " --speed 0 --wait-subscribers 30 --exit-at-end --updraft-threshold -0.1 --out " +
        out.string() + " > " + output.string() + " 2>&1");
  checker.wait_quiet(1.0);
  spinner.stop();
  const auto published = published_counts(read(output.string()));
  Received& r = checker.r;

  // Types, from the connection headers.
  EXPECT_EQ(r.types["/tf"], "tf2_msgs/TFMessage");
  EXPECT_EQ(r.types["/clock"], "rosgraph_msgs/Clock");
  EXPECT_EQ(r.types["/skyobs/markers"], "visualization_msgs/MarkerArray");
  EXPECT_EQ(r.types["/skyobs/gp_octomap"], "visualization_msgs/MarkerArray");
  for (int i = 0; i < kUavs; ++i) {
    const std::string uav = "/skyobs/uav_" + std::to_string(i);
    EXPECT_EQ(r.types[uav + "/path"], "nav_msgs/Path");
    EXPECT_EQ(r.types[uav + "/plan"], "nav_msgs/Path");
    EXPECT_EQ(r.types[uav + "/gp_slice"], "sensor_msgs/PointCloud2");
  }

  // Counts: everything published arrived, and matches the log.
  ASSERT_EQ(published.size(), 4u + 3u * kUavs) << read(output.string());
  for (const auto& [topic, n] : published) {
    EXPECT_EQ(r.counts[topic], n) << topic;
    EXPECT_GT(n, 0) << topic;
  }
  const long models = channels.at("mapper/gp_model");
  long truths = 0;
  for (int i = 0; i < kUavs; ++i) {
    const std::string id = std::to_string(i);
    truths += channels.at("flight" + id + "/truth");
    EXPECT_EQ(r.counts["/skyobs/uav_" + id + "/plan"], channels.at("planner/plan" + id));
    EXPECT_GE(r.counts["/skyobs/uav_" + id + "/gp_slice"], models);
    // One executed pose a second over the 40 s mission.
    const nav_msgs::Path& path = r.last_path["/skyobs/uav_" + id + "/path"];
    EXPECT_EQ(static_cast<long>(path.poses.size()), r.counts["/skyobs/uav_" + id + "/path"]);
    EXPECT_NEAR(static_cast<double>(path.poses.size()), 41.0, 1.0);
  }
  EXPECT_EQ(r.counts["/tf"], truths);
  EXPECT_EQ(r.counts["/skyobs/gp_octomap"], models);
  EXPECT_EQ(r.last_clock.clock.toNSec(), static_cast<std::uint64_t>(events.back().utime) * 1000u);

  // Frames and stamps: tf world -> uav_i in time order per UAV, at the truth positions.
  std::map<std::string, ros::Time> last_stamp;
  for (const auto& m : r.tf) {
    ASSERT_EQ(m.transforms.size(), 1u);
    const auto& t = m.transforms[0];
    EXPECT_EQ(t.header.frame_id, "world");
    ASSERT_TRUE(t.child_frame_id == "uav_0" || t.child_frame_id == "uav_1") << t.child_frame_id;
    if (last_stamp.count(t.child_frame_id)) {
      EXPECT_GT(t.header.stamp, last_stamp[t.child_frame_id]);
    }
    last_stamp[t.child_frame_id] = t.header.stamp;
  }
  for (const auto& e : events) {  // the last truth of uav_0 is the last transform of uav_0
    if (e.channel != "flight0/truth") continue;
    aircraft_state_t s;
    ASSERT_GT(s.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
    if (ros::Time(0, 0).fromNSec(static_cast<std::uint64_t>(s.utime) * 1000u) ==
        last_stamp["uav_0"]) {
      for (auto it = r.tf.rbegin(); it != r.tf.rend(); ++it) {
        if (it->transforms[0].child_frame_id != "uav_0") continue;
        EXPECT_DOUBLE_EQ(it->transforms[0].transform.translation.x, s.p_WB[0]);
        EXPECT_DOUBLE_EQ(it->transforms[0].transform.translation.z, s.p_WB[2]);
        break;
      }
    }
  }
  for (const auto& [topic, path] : r.last_path) {
    EXPECT_EQ(path.header.frame_id, "world") << topic;
    ASSERT_FALSE(path.poses.empty()) << topic;
    for (const auto& p : path.poses) EXPECT_EQ(p.header.frame_id, "world") << topic;
  }
  for (const auto& [topic, cloud] : r.last_cloud) {
    EXPECT_EQ(cloud.header.frame_id, "world") << topic;
    ASSERT_EQ(cloud.fields.size(), 5u) << topic;
    EXPECT_EQ(cloud.fields[3].name, "w");
    EXPECT_EQ(cloud.fields[4].name, "w_std");
    EXPECT_GT(cloud.width * cloud.height, 100u);
  }

  // Markers: the box, one glider per UAV, the wind samples.
  std::map<std::string, int> per_ns;
  for (const auto& m : r.last_markers["/skyobs/markers"].markers) {
    EXPECT_EQ(m.header.frame_id, "world");
    ++per_ns[m.ns];
  }
  long samples = 0;
  for (int i = 0; i < kUavs; ++i)
    samples += channels.at("firmware" + std::to_string(i) + "/wind_sample");
  EXPECT_EQ(per_ns["box"], 1);
  EXPECT_EQ(per_ns["uav"], kUavs);
  EXPECT_EQ(per_ns["uav_label"], kUavs);
  EXPECT_EQ(per_ns["uav_position"], kUavs);
  EXPECT_EQ(per_ns["plans"], kUavs);
  EXPECT_EQ(per_ns["wind_samples"], std::min<long>(samples, 600));

  // The octree: saved as .ot in --out, the same occupied voxels as the last marker.
  std::unique_ptr<octomap::AbstractOcTree> tree(
      octomap::AbstractOcTree::read((out / "gp_map.ot").string()));
  auto* color_tree = dynamic_cast<octomap::ColorOcTree*>(tree.get());
  ASSERT_NE(color_tree, nullptr);
  EXPECT_DOUBLE_EQ(color_tree->getResolution(), 10.0);
  std::size_t occupied = 0, leaves = 0;
  for (auto it = color_tree->begin_leafs(); it != color_tree->end_leafs(); ++it) {
    ++leaves;
    if (color_tree->isNodeOccupied(*it)) ++occupied;
  }
  // Every voxel of the box, down to the start altitude (800 m): 40 x 40 x 21; the
  // threshold is low (the small mission's winds are weak) so that some are occupied.
  EXPECT_EQ(leaves, 40u * 40u * 21u);
  EXPECT_GT(occupied, 0u);
  const auto& octo = r.last_markers["/skyobs/gp_octomap"].markers;
  ASSERT_EQ(octo.size(), 1u);
  EXPECT_EQ(octo[0].points.size(), occupied);
}

// A subprocess whose stdout is read line by line; killed (SIGINT, then SIGKILL) by the
// destructor if it still runs.
class Child {
 public:
  explicit Child(const std::string& command) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    out_ = fdopen(fds[0], "r");
  }
  ~Child() {
    stop();
    if (out_) fclose(out_);
  }
  bool wait_for_line(const std::string& text) {
    char line[4096];
    while (fgets(line, sizeof line, out_)) {
      output_ += line;
      if (std::string(line).find(text) != std::string::npos) return true;
    }
    return false;
  }
  void signal(int signal) { kill(pid_, signal); }
  // SIGINT, then everything it printed.
  std::string stop() {
    if (pid_ > 0) {
      kill(pid_, SIGINT);
      char line[4096];
      while (out_ && fgets(line, sizeof line, out_)) output_ += line;
      int status = 0;
      for (int i = 0; i < 50 && waitpid(pid_, &status, WNOHANG) == 0; ++i) usleep(100'000);
      kill(-pid_, SIGKILL);
      waitpid(pid_, &status, WNOHANG);
      pid_ = -1;
    }
    return output_;
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  std::string output_;
};

TEST_F(BridgeTopicsTest, LiveOverLcmFromLogPlayerDropsNothing) {
  const auto events = mission::read_lcm_log(log_path());
  const auto channels = channel_counts(events);
  // A port of this test's own, ttl=0: the datagrams stay on this host.
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(skyobs::test::free_port()) + "?ttl=0";
  Child bridge(std::string(SKYOBS_TOOLS_DIR) + "/skyobs bridge_ros --lcm-url '" + url +
               "' --config " + (*dir_ / "run" / "mission.yaml").string() + " --ns /live --out " +
               (*dir_ / "live").string());
  ASSERT_TRUE(bridge.wait_for_line("listening on"));
  // 40 s of mission at 16x: 2.5 s.
  shell("lcm-logplayer -s 16 -l '" + url + "' " + log_path() + " > /dev/null 2>&1");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::string output = bridge.stop();
  const auto published = published_counts(output);
  long truths = 0;
  for (int i = 0; i < kUavs; ++i) truths += channels.at("flight" + std::to_string(i) + "/truth");
  // Every truth became a transform, every plan a path, every model an octree.
  EXPECT_EQ(published.at("/tf"), truths);
  EXPECT_EQ(published.at("/live/gp_octomap"), channels.at("mapper/gp_model"));
  for (int i = 0; i < kUavs; ++i) {
    const std::string id = std::to_string(i);
    EXPECT_EQ(published.at("/live/uav_" + id + "/plan"), channels.at("planner/plan" + id));
  }
  EXPECT_TRUE(fs::exists(*dir_ / "live" / "gp_map.ot"));
  // No DSAAM sequence number of a shown channel is missing.
  EXPECT_NE(output.find("\nmissing 0\n"), std::string::npos) << output;
}

// The mission as one process per node over LCM, the bridge listening on its URL; with
// `stall_bridge`, the bridge is frozen (SIGSTOP) from before the mission starts until it
// has ended, so that the whole mission waits in its socket. Checks that the bridge never
// changed the mission and showed all of it, once.
void expect_live_mission_fully_shown(const fs::path& dir, const std::string& log,
                                     bool stall_bridge) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(skyobs::test::free_port()) + "?ttl=0";
  Child bridge(std::string(SKYOBS_TOOLS_DIR) + "/skyobs bridge_ros --lcm-url '" + url +
               "' --config " + SKYOBS_SMALL_CONFIG + " --ns /mission --out " +
               (dir / "mission_view").string());
  ASSERT_TRUE(bridge.wait_for_line("listening on"));
  if (stall_bridge) bridge.signal(SIGSTOP);
  const fs::path run = dir / "run_lcm";
  shell(std::string(SKYOBS_TOOLS_DIR) + "/skyobs cloud --transport lcm --lcm-url '" + url +
        "' --config " + SKYOBS_SMALL_CONFIG + " --out " + run.string() + " --no-figures > " +
        (dir / "cloud_lcm.txt").string() + " 2>&1");
  if (stall_bridge) bridge.signal(SIGCONT);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::string output = bridge.stop();
  const auto published = published_counts(output);
  // The bridge never changed the mission: its log is the in-process run's, byte for byte.
  EXPECT_EQ(read((run / "log.lcm").string()), read(log));
  // And it showed all of it, once: every message of the log, no repeat (DSAAM's
  // retransmissions are skipped by seq).
  const auto channels = channel_counts(mission::read_lcm_log(log));
  long truths = 0;
  for (int i = 0; i < kUavs; ++i) truths += channels.at("flight" + std::to_string(i) + "/truth");
  EXPECT_EQ(published.at("/tf"), truths) << output;
  EXPECT_EQ(published.at("/mission/gp_octomap"), channels.at("mapper/gp_model")) << output;
  for (int i = 0; i < kUavs; ++i) {
    const std::string id = std::to_string(i);
    EXPECT_EQ(published.at("/mission/uav_" + id + "/plan"), channels.at("planner/plan" + id))
        << output;
    EXPECT_EQ(published.at("/mission/uav_" + id + "/path"), 41) << output;
  }
  EXPECT_NE(output.find("\nmissing 0\n"), std::string::npos) << output;
}

TEST_F(BridgeTopicsTest, LiveMissionOverLcmIsUnchangedAndFullyShown) {
  expect_live_mission_fully_shown(*dir_, log_path(), /*stall_bridge=*/false);
}

// A bridge that cannot keep up (a loaded machine, an octree being computed) loses nothing:
// the kernel keeps the view's channels only, in a receive buffer that holds a whole small
// mission. (With LCM's own receive path, every channel into the system's default buffer,
// most transforms are lost: docs/results/slam_tuning.md.)
TEST_F(BridgeTopicsTest, LiveMissionWaitsInTheSocketOfAFrozenBridge) {
  expect_live_mission_fully_shown(*dir_, log_path(), /*stall_bridge=*/true);
}

// A live station's run in the operator's view (roslaunch ... live:=1): the bridge listening
// to `skyobs station --live` shows the vehicles' own states at wall time, and greys the one
// the station holds stale.
TEST_F(BridgeTopicsTest, LiveStationRunShowsTheVehiclesAndGreysTheStaleOne) {
  ros::NodeHandle nh;
  Checker checker(nh);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(skyobs::test::free_port()) + "?ttl=0";
  Child bridge(std::string(SKYOBS_TOOLS_DIR) + "/skyobs bridge_ros --lcm-url '" + url +
               "' --live-station --config " + SKYOBS_SMALL_CONFIG + " --out " +
               (*dir_ / "live_station_view").string());
  ASSERT_TRUE(bridge.wait_for_line("listening on"));
  Child station(std::string(SKYOBS_TOOLS_DIR) + "/skyobs station --live --mission " +
                SKYOBS_SMALL_CONFIG + " --lcm-url '" + url +
                "' --duration 4 --stale-after 1 --out " + (*dir_ / "live_station").string() +
                " 2>&1");
  ASSERT_TRUE(station.wait_for_line("station: live on"));
  // Two vehicles straight and level; firmware1 falls silent after 1 s.
  lcm::LCM lcm(url);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0;; ++k) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > 3.7) break;
    for (int i = 0; i < kUavs; ++i) {
      if (i == 1 && s > 1.0) continue;
      aircraft_state_t st{};
      st.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count();
      st.uav_id = i;
      st.p_WB[0] = 100.0 * i + 3.0 * k;
      st.p_WB[2] = 900;
      st.airspeed = 15;
      st.energy_j = 1e5;
      st.command.plan_id = -1;
      st.command.slice_index = -1;
      st.command.turn_radius = std::numeric_limits<double>::infinity();
      st.command.airspeed = 15;
      lcm.publish("firmware" + std::to_string(i) + "/state", &st);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_TRUE(station.wait_for_line("fleet plans in"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string output = bridge.stop();
  checker.wait_quiet(0.3);
  spinner.stop();
  const auto published = published_counts(output);
  EXPECT_GE(published.at("/tf"), 15) << output;  // the vehicles' own states, 5 Hz
  EXPECT_NE(output.find("\nundecodable 0\n"), std::string::npos) << output;
  std::lock_guard<std::mutex> lock(checker.r.mu);
  // Stamped in Unix time, as the vehicles and the station speak.
  EXPECT_GT(checker.r.last_clock.clock.sec, 1'600'000'000u);
  std::map<std::string, std::string> labels;
  for (const auto& m : checker.r.last_markers["/skyobs/markers"].markers)
    if (m.ns == "uav_label") labels[std::to_string(m.id)] = m.text;
  EXPECT_EQ(labels["0"], "uav_0");
  EXPECT_EQ(labels["1"], "uav_1 (stale)");
}

}  // namespace
}  // namespace skyobs::bridge_ros::test
