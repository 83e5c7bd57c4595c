// SPDX-License-Identifier: MIT
// `skyobs bridge_ros`: the cloud mission in rviz. A passive tap: it listens to
// the mission's LCM traffic (or reads a recorded log.lcm itself) and publishes what
// bridge_ros::CloudView makes of it on ROS 1 topics. It takes no part in DSAAM's time
// management (it never publishes on LCM), so it cannot slow or change a simulation.
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_msgs/TFMessage.h>
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "dsaam/envelope.hpp"
#include "dsaam/lcm/udpm_receiver.hpp"

#include "skyobs/bridge_ros/cloud_view.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"

namespace {

namespace fs = std::filesystem;
using skyobs::bridge_ros::CloudView;
using skyobs::bridge_ros::CloudViewConfig;
using skyobs::bridge_ros::ViewUpdate;

// Deep enough that a burst (a log played at full speed) is never dropped by roscpp's
// per-subscriber outbox.
constexpr std::uint32_t kQueue = 100000;
// LCM's default per-subscription queue is 30 messages: a mission running faster than real
// time overflows it while the bridge computes a GP slice. 10^6 covers a whole mission.
constexpr int kLcmQueueCapacity = 1000000;

struct Options {
  std::string lcm_url, log, config, out, ns = "/skyobs";
  double speed = 1.0;
  int uavs = 0;
  double threshold = 0.5;
  double wait_subscribers = 0.0;
  bool exit_at_end = false;
  bool live_station = false;  // a live station's run: the vehicles' own states only
};

class Bridge {
 public:
  Bridge(ros::NodeHandle& nh, const CloudViewConfig& config, const Options& o)
      : view_(config), out_(o.out) {
    // tf2's wire protocol (what tf2_ros::TransformBroadcaster sends) on a publisher of our
    // own, for its deep queue: the broadcaster's (100) drops transforms of a fast replay.
    tf_ = advertise<tf2_msgs::TFMessage>(nh, "/tf", false);
    clock_ = advertise<rosgraph_msgs::Clock>(nh, "/clock", false);
    markers_ = advertise<visualization_msgs::MarkerArray>(nh, o.ns + "/markers", true);
    octomap_ = advertise<visualization_msgs::MarkerArray>(nh, o.ns + "/gp_octomap", true);
    for (int i = 0; i < config.num_uavs; ++i) {
      const std::string uav = o.ns + "/" + view_.uav_frame(i);
      path_.push_back(advertise<nav_msgs::Path>(nh, uav + "/path", true));
      plan_.push_back(advertise<nav_msgs::Path>(nh, uav + "/plan", true));
      slice_.push_back(advertise<sensor_msgs::PointCloud2>(nh, uav + "/gp_slice", true));
    }
  }

  // Feeds one datagram; a datagram that does not decode is reported once per channel.
  // Over LCM, DSAAM's transport may send a message again (until its sink acknowledges
  // it): a datagram whose (channel, seq), from its DSAAM header, was seen is skipped.
  void feed(const std::string& channel, const std::uint8_t* data, std::size_t size) {
    if (const auto h = dsaam::read_header(data, size)) {
      if (!seen_[channel].insert(h->seq).second) {
        ++duplicates_;
        return;
      }
    }
    std::optional<ViewUpdate> update;
    try {
      update = view_.feed(channel, data, size);
    } catch (const std::exception& e) {
      if (bad_channels_.insert(channel).second) ROS_WARN("skyobs bridge_ros: %s", e.what());
      ++dropped_;
      return;
    }
    if (update) {
      publish(*update);
      stale_markers_ = !update->markers;
    }
  }

  // Publishes the marker array if inputs arrived since it was last sent (it is sent every
  // marker_period_s of sim time otherwise): at the end of a log, or when the traffic pauses.
  void flush_markers() {
    if (!stale_markers_) return;
    send(markers_, view_.markers());
    stale_markers_ = false;
  }

  // Waits (wall time) until every publisher has a subscriber, or `timeout` [s].
  bool wait_for_subscribers(double timeout) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (ros::ok() && std::chrono::steady_clock::now() < end) {
      bool all = true;
      for (const auto& [name, pub] : publishers_) all = all && pub->getNumSubscribers() > 0;
      if (all) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  std::vector<std::string> channels() const { return view_.channels(); }

  void print_counts() const {
    for (const auto& [name, pub] : publishers_) {
      std::printf("published %s %ld\n", name.c_str(), counts_.count(name) ? counts_.at(name) : 0L);
    }
    std::printf("undecodable %ld\n", dropped_);
    std::printf("duplicates %ld\n", duplicates_);
    // DSAAM numbers each flow's messages 0, 1, 2...: a number below a channel's last that
    // never arrived is a message this bridge did not show.
    long missing = 0;
    for (const auto& [channel, seqs] : seen_)
      if (!seqs.empty()) missing += *seqs.rbegin() + 1 - static_cast<long>(seqs.size());
    std::printf("missing %ld\n", missing);
    std::fflush(stdout);
  }

 private:
  template <class T>
  ros::Publisher* advertise(ros::NodeHandle& nh, const std::string& topic, bool latch) {
    auto pub = std::make_unique<ros::Publisher>(nh.advertise<T>(topic, kQueue, latch));
    ros::Publisher* raw = pub.get();
    publishers_[topic] = std::move(pub);
    return raw;
  }
  template <class T>
  void send(ros::Publisher* pub, const T& msg) {
    pub->publish(msg);
    ++counts_[pub->getTopic()];
  }

  void publish(const ViewUpdate& u) {
    if (u.clock) {
      rosgraph_msgs::Clock c;
      c.clock = *u.clock;
      send(clock_, c);
    }
    if (!u.transforms.empty()) {
      tf2_msgs::TFMessage m;
      m.transforms = u.transforms;
      send(tf_, m);
    }
    for (int i : u.executed_paths) send(path_[i], view_.executed_path(i));
    for (int i : u.planned_paths) send(plan_[i], view_.planned_path(i));
    for (int i : u.slices) send(slice_[i], view_.slice(i));
    if (u.octree) {
      send(octomap_, view_.octree_markers());
      if (!out_.empty()) {
        fs::create_directories(out_);
        const std::string path = (fs::path(out_) / "gp_map.ot").string();
        // ColorOcTree::write keeps the colours (octovis reads .ot).
        if (!view_.octree()->write(path))
          ROS_WARN("skyobs bridge_ros: cannot write %s", path.c_str());
      }
    }
    if (u.markers) send(markers_, view_.markers());
  }

  CloudView view_;
  std::string out_;
  std::map<std::string, std::unique_ptr<ros::Publisher>> publishers_;
  std::map<std::string, long> counts_;
  ros::Publisher *tf_, *clock_, *markers_, *octomap_;
  std::vector<ros::Publisher*> path_, plan_, slice_;
  std::set<std::string> bad_channels_;
  long dropped_ = 0;
  std::map<std::string, std::set<std::int64_t>> seen_;  // DSAAM seq numbers per channel
  long duplicates_ = 0;
  bool stale_markers_ = false;
};

// One message of a live tap.
struct Datagram {
  std::string channel;
  std::vector<std::uint8_t> data;
};

// The live tap on a udpm URL. A thread of its own reads the socket (DSAAM's UdpmReceiver:
// the kernel keeps the datagrams of the view's channels only, in a receive buffer of
// dsaam::lcm::kDefaultRecvBuf unless the URL says recv_buf_size) into an unbounded queue,
// so that while the bridge computes an octree from a GP model the mission's datagrams
// wait in memory rather than overflow the socket. (LCM's own receive path takes every
// channel of the mission into the system's default buffer, about 200 KiB: on a loaded
// machine it overflows and the bridge loses transforms.) stop() reads what the socket
// still holds before the thread ends: the datagrams that arrived before it are all shown.
class UdpmTap {
 public:
  UdpmTap(dsaam::lcm::UdpmAddress address, const std::vector<std::string>& channels)
      : receiver_(with_receive_buffer(std::move(address)), channels), thread_([this] { read(); }) {}
  ~UdpmTap() { stop(); }
  UdpmTap(const UdpmTap&) = delete;
  UdpmTap& operator=(const UdpmTap&) = delete;

  // Moves the queued datagrams to `out`, waiting up to `timeout` for the first one.
  // @return false if none came.
  bool take(std::deque<Datagram>& out, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, timeout, [this] { return !queue_.empty(); });
    if (queue_.empty()) return false;
    out.swap(queue_);
    queue_.clear();
    return true;
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  static dsaam::lcm::UdpmAddress with_receive_buffer(dsaam::lcm::UdpmAddress a) {
    if (a.recv_buf == 0) a.recv_buf = dsaam::lcm::kDefaultRecvBuf;
    return a;
  }
  void read() {
    const auto push = [this](const std::string& channel, const std::uint8_t* d, std::size_t n) {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.push_back({channel, std::vector<std::uint8_t>(d, d + n)});
      cv_.notify_one();
    };
    while (!stop_) receiver_.receive(100, push);
    while (receiver_.receive(0, push) > 0) {
    }
  }

  dsaam::lcm::UdpmReceiver receiver_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Datagram> queue_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: it starts reading once the rest is built
};

CloudViewConfig view_config(const Options& o) {
  skyobs::mission::CloudMissionConfig mission;  // the defaults: the thesis' box, 3 UAVs
  std::string config = o.config;
  if (config.empty() && !o.log.empty()) {
    const fs::path beside = fs::path(o.log).parent_path() / "mission.yaml";
    if (fs::exists(beside)) config = beside.string();
  }
  if (!config.empty()) mission = skyobs::mission::load_cloud_mission_config(config);
  CloudViewConfig view;
  view.num_uavs = o.uavs > 0 ? o.uavs : mission.num_uavs;
  view.map.box_center = mission.box_center;
  view.map.box_size = mission.box_size;
  view.map.octree_bottom =
      std::min(mission.start_position.z(), mission.box_center.z() - 0.5 * mission.box_size.z());
  view.show_truth = !o.live_station;
  view.map.updraft_threshold = o.threshold;
  view.map.color_w_max = std::max(3.0, o.threshold + 1.0);
  return view;
}

int run(const Options& o) {
  const CloudViewConfig config = view_config(o);
  ros::NodeHandle nh;
  Bridge bridge(nh, config, o);

  if (const auto udpm = o.lcm_url.empty() ? std::nullopt : dsaam::lcm::parse_udpm_url(o.lcm_url)) {
    UdpmTap tap(*udpm, bridge.channels());
    std::printf("skyobs bridge_ros: listening on %s\n", o.lcm_url.c_str());
    std::fflush(stdout);
    std::deque<Datagram> batch;
    auto feed = [&] {
      for (const auto& d : batch) bridge.feed(d.channel, d.data.data(), d.data.size());
      batch.clear();
    };
    while (ros::ok()) {
      if (tap.take(batch, std::chrono::milliseconds(100)))
        feed();
      else
        bridge.flush_markers();  // 100 ms without traffic
    }
    // Stopped (SIGINT): what has already arrived is still shown and counted. A bridge behind
    // a mission that just ended (a loaded machine: each model becomes an octree) would
    // otherwise leave the end of the mission unshown.
    tap.stop();
    while (tap.take(batch, std::chrono::milliseconds(0))) feed();
    bridge.flush_markers();
    bridge.print_counts();
    return 0;
  }
  if (!o.lcm_url.empty()) {
    // Another LCM provider (mpudpm, file, ...): LCM's own receive path, every channel.
    lcm::LCM lcm(o.lcm_url);
    if (!lcm.good()) {
      std::cerr << "skyobs bridge_ros: cannot open LCM URL '" << o.lcm_url << "'\n";
      return 1;
    }
    lcm::Subscription* sub = lcm.subscribeFunction(
        ".*",
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, Bridge* b) {
          b->feed(channel, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size);
        },
        &bridge);
    sub->setQueueCapacity(kLcmQueueCapacity);
    std::printf("skyobs bridge_ros: listening on %s\n", o.lcm_url.c_str());
    std::fflush(stdout);
    while (ros::ok()) {
      if (lcm.handleTimeout(100) == 0) bridge.flush_markers();  // 100 ms without traffic
    }
    // Stopped (SIGINT): what has already arrived is still shown and counted. A bridge behind
    // a mission that just ended (a loaded machine: each model becomes an octree) would
    // otherwise leave the end of the mission in its socket.
    while (lcm.handleTimeout(0) > 0) {
    }
    bridge.flush_markers();
    bridge.print_counts();
    return 0;
  }

  const auto events = skyobs::mission::read_lcm_log(o.log);
  if (o.wait_subscribers > 0 && !bridge.wait_for_subscribers(o.wait_subscribers)) {
    std::cerr << "skyobs bridge_ros: not every topic had a subscriber after " << o.wait_subscribers
              << " s; playing anyway\n";
  }
  const auto wall0 = std::chrono::steady_clock::now();
  const std::int64_t t0 = events.empty() ? 0 : events.front().utime;
  for (const auto& e : events) {
    if (!ros::ok()) break;
    if (o.speed > 0) {
      std::this_thread::sleep_until(
          wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(1e-6 * (e.utime - t0) / o.speed)));
    }
    bridge.feed(e.channel, e.data.data(), e.data.size());
  }
  bridge.flush_markers();
  std::printf("skyobs bridge_ros: played %zu events of %s\n", events.size(), o.log.c_str());
  bridge.print_counts();
  if (o.exit_at_end) {
    // Let the publishers' threads hand the last messages to their subscribers.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return 0;
  }
  ros::waitForShutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Strips the ROS remapping arguments (__name:=, __ns:=, topic:=...) before CLI11 sees them.
  ros::init(argc, argv, "skyobs_bridge_ros");
  CLI::App app{"skyobs bridge_ros: the cloud mission's flows as ROS 1 topics for rviz"};
  Options o;
  auto* url = app.add_option("--lcm-url", o.lcm_url, "live: listen to the mission on this LCM URL");
  auto* log = app.add_option("--log", o.log, "replay: read this log.lcm (deterministic)")
                  ->check(CLI::ExistingFile);
  url->excludes(log);
  log->excludes(url);
  app.add_option("--speed", o.speed, "--log: sim seconds per wall second, 0 = as fast as possible")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--config", o.config,
                 "mission.yaml (box, fleet); default: the one beside --log, else the thesis' box");
  app.add_option("--uavs", o.uavs, "fleet size (default: the mission's)")->check(CLI::Range(1, 64));
  app.add_option("--out", o.out, "folder for gp_map.ot (default: the folder of --log)");
  app.add_option("--updraft-threshold", o.threshold, "[m/s] octree voxels are occupied above it")
      ->capture_default_str();
  app.add_option("--ns", o.ns, "topic prefix")->capture_default_str();
  app.add_flag("--live-station", o.live_station,
               "--lcm-url is a live station's (skyobs station --live): show the vehicles' own "
               "states, never a simulator's truth that may be on the same URL");
  app.add_option("--wait-subscribers", o.wait_subscribers,
                 "--log: wait up to this many wall seconds for a subscriber on every topic");
  app.add_flag("--exit-at-end", o.exit_at_end,
               "--log: exit when the log is played (default: stay up)");
  CLI11_PARSE(app, argc, argv);
  if (o.lcm_url.empty() && o.log.empty()) {
    std::cerr << "skyobs bridge_ros: give --lcm-url URL (live) or --log FILE (replay)\n";
    return 2;
  }
  if (o.out.empty() && !o.log.empty()) o.out = fs::path(o.log).parent_path().string();
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "skyobs bridge_ros: " << e.what() << "\n";
    return 1;
  }
}
