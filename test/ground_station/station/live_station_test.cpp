// SPDX-License-Identifier: MIT
// The live station over real LCM (a multicast port of this test's own, ttl=0) against vehicles
// this test plays: they come and go and the station plans on, bad and forged messages are
// counted per reason, every plan arrives before its first slice, a stop request ends the run
// cleanly, and its log replays bit for bit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "../../dsaam/test_ports.hpp"
#include "skyobs/link/link_signing.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/msgs/decode.hpp"
#include "skyobs/station/live_station.hpp"
#include "skyobs/station/replay.hpp"

namespace {

namespace fs = std::filesystem;
using namespace skyobs;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

std::int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string url(int k) {
  return "udpm://239.255.76.71:" + std::to_string(21000 + (dsaam::test::hashed_pid() + k) % 20000) +
         "?ttl=0";
}

mission::CloudMissionConfig small_config() {
  return mission::cloud_mission_config_from_yaml(
      "mission: live_test\nseed: 7\nduration: 60\nuavs: 2\n"
      "planner: {replan_period: 1, random_samples: 20, spsa_iterations: 30}\n"
      "wind_field: {seed: 1}\n",
      "live test", ".");
}

// Vehicles flying straight and level around the box, as plain LCM messages.
class Vehicles {
 public:
  Vehicles(const std::string& u, std::optional<link::LinkKey> key) : lcm_(u) {
    if (key)
      for (int i = 0; i < 2; ++i)
        signers_.push_back(
            std::make_unique<link::LinkSigner>(*key, "firmware" + std::to_string(i)));
  }
  std::vector<std::uint8_t> bytes(int uav, const std::string& channel,
                                  const std::vector<std::uint8_t>& plain) {
    return link::wire_bytes(
        signers_.empty() ? nullptr : signers_[static_cast<std::size_t>(uav)].get(), channel, plain);
  }
  void raw(const std::string& channel, const std::vector<std::uint8_t>& b) {
    lcm_.publish(channel, b.data(), static_cast<unsigned>(b.size()));
  }
  template <class T>
  void send(int uav, const std::string& channel, const T& m) {
    raw(channel, bytes(uav, channel, msgs::encode(m)));
  }
  void speak(int uav, std::int64_t utime, double k) {
    aircraft_state_t s{};
    s.utime = utime;
    s.uav_id = uav;
    s.p_WB[0] = 50.0 * uav + 15 * k;
    s.p_WB[2] = 1000;
    s.v_WB_W[0] = 15;
    s.airspeed = 15;
    s.energy_j = 1e5 - k;
    s.command.utime = utime;
    s.command.uav_id = uav;
    s.command.plan_id = -1;
    s.command.slice_index = -1;
    s.command.turn_radius = std::numeric_limits<double>::infinity();
    s.command.p_in = 20;
    s.command.airspeed = 15;
    wind_sample_t w{};
    w.utime = utime;
    w.uav_id = uav;
    for (int i = 0; i < 3; ++i) w.p_WB[i] = s.p_WB[i];
    w.wind_W[0] = 1.0 + 0.1 * uav;
    w.wind_W[2] = 0.5 * std::sin(0.1 * k);
    for (double& v : w.wind_var) v = 0.0625;
    const std::string v = "firmware" + std::to_string(uav);
    send(uav, v + "/state", s);
    send(uav, v + "/wind_sample", w);
    last_state_ = s;
  }
  aircraft_state_t last_state_{};

 private:
  lcm::LCM lcm_;
  std::vector<std::unique_ptr<link::LinkSigner>> signers_;
};

// What the vehicles hear: every plan, and how far ahead of its arrival its first slice starts.
class PlanListener {
 public:
  PlanListener(const std::string& u, std::optional<link::LinkKey> key) : lcm_(u) {
    if (key) verifier_ = std::make_unique<link::LinkVerifier>(*key);
    lcm_.subscribeFunction(
        "planner/plan[0-9]+",
        +[](const lcm::ReceiveBuffer* rb, const std::string& ch, PlanListener* self) {
          self->on(ch, static_cast<const std::uint8_t*>(rb->data), rb->data_size);
        },
        this);
    thread_ = std::thread([this] {
      while (!stop_) lcm_.handleTimeout(20);
    });
  }
  ~PlanListener() {
    stop_ = true;
    thread_.join();
  }
  void on(const std::string& ch, const std::uint8_t* d, std::size_t n) {
    const std::int64_t now = wall_us();
    std::lock_guard<std::mutex> lock(mu_);
    std::size_t size = n;
    if (verifier_ && verifier_->verify(ch, d, n, &size) != link::Verdict::kAccepted) {
      ++unverified;
      return;
    }
    const auto p = msgs::decode<control_plan_t>(d, size);
    ASSERT_TRUE(p) << p.error();
    ++plans[ch];
    min_ahead_us = std::min(min_ahead_us, p.value().start_utime - now);
  }
  std::mutex mu_;
  std::map<std::string, int> plans;
  int unverified = 0;
  std::int64_t min_ahead_us = std::numeric_limits<std::int64_t>::max();

 private:
  lcm::LCM lcm_;
  std::unique_ptr<link::LinkVerifier> verifier_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(LiveStationTest, VehiclesComeAndGoBadMessagesAreCountedAndTheRunReplays) {
  const std::string u = url(0);
  const fs::path out = fs::temp_directory_path() / ("skyobs_live_" + std::to_string(getpid()));
  station::LiveStationOptions o;
  o.config = small_config();
  o.lcm_url = u;
  o.out_dir = out.string();
  o.tolerance_s = 0.2;
  o.plan_lead_s = 0.8;
  o.stale_after_s = 0.6;
  station::LiveStation st(o);
  Vehicles vehicles(u, std::nullopt);
  PlanListener listener(u, std::nullopt);
  std::atomic<int> stop{0};
  std::atomic<std::uintmax_t> log_size_midway{0};
  std::thread fleet([&] {
    const auto t0 = Clock::now();
    for (int k = 0;; ++k) {
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      if (s > 4.6) break;
      if (k == 14) {  // 3.5 s: the log is written as the run goes
        std::error_code ec;
        log_size_midway = fs::file_size(out / "log.lcm", ec);
      }
      const std::int64_t now = wall_us();
      vehicles.speak(0, now, k);
      if (s < 1.5 || s > 3.0) vehicles.speak(1, now, k);  // firmware1 falls silent, comes back
      if (k == 4) {
        vehicles.raw("firmware0/state", {1, 2, 3, 4, 5, 6, 7, 8, 9});  // does not decode
        aircraft_state_t s1 = vehicles.last_state_;
        s1.uav_id = 0;
        s1.utime = now + 1;
        vehicles.send(1, "firmware1/state", s1);  // vehicle 0 on vehicle 1's channel
        s1.uav_id = 1;
        s1.utime = now + 2;
        s1.p_WB[1] = std::nan("");
        vehicles.send(1, "firmware1/state", s1);  // not finite
        s1.p_WB[1] = 0;
        s1.utime = now - 300'000;
        vehicles.send(1, "firmware1/state", s1);  // time going backwards
        s1.utime = now + 3;
        vehicles.send(1, "firmware7/state", s1);  // no vehicle of this fleet
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    stop = SIGINT;  // as the command's SIGINT handler does
  });
  std::ostringstream status;
  const station::LiveStationResult r = st.run(stop, status);
  fleet.join();
  const std::string text = status.str();
  EXPECT_THAT(text, HasSubstr("firmware0 is heard"));
  EXPECT_THAT(text, HasSubstr("firmware1 is stale"));
  EXPECT_THAT(text, HasSubstr("firmware1 is back"));
  EXPECT_THAT(text, HasSubstr("station: stopping at"));
  EXPECT_THAT(text, HasSubstr("dropped (undecodable)"));
  // Plans every second from t = 1 s, while firmware1 was stale too (t = 2 s).
  EXPECT_GE(r.plans_sent, 4) << text;
  EXPECT_EQ(r.stop_us % 100000, 0);
  {
    std::lock_guard<std::mutex> lock(listener.mu_);
    EXPECT_GE(listener.plans["planner/plan0"], 4);
    EXPECT_GE(listener.plans["planner/plan1"], 4);
    EXPECT_GT(listener.min_ahead_us, 0) << "a plan arrived after its first slice began";
  }
  const nlohmann::json t = read_json(r.timing_path);
  const nlohmann::json& refused = t.at("refused");
  for (const char* why :
       {"undecodable", "wrong_vehicle", "not_finite", "time_backwards", "unknown_channel"})
    EXPECT_EQ(refused.value(why, 0), 1) << why << " in " << refused.dump();
  EXPECT_GE(t.at("plan_latency_s").at("n").get<int>(), 4);
  EXPECT_LT(t.at("plan_latency_s").at("max").get<double>(), 2.0);
  EXPECT_GT(t.at("first_slice_ahead_s").get<double>(), 0.0);

  // The log was on disk before the end, and is what writing it at once would have written.
  EXPECT_GT(log_size_midway.load(), 0u);
  const auto log = mission::read_lcm_log(r.log_path);
  for (std::size_t k = 1; k < log.size(); ++k) ASSERT_LE(log[k - 1].utime, log[k].utime) << k;
  const std::string again = (out / "again.lcm").string();
  mission::write_lcm_log(again, log);
  std::ifstream a(r.log_path, std::ios::binary), b(again, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}),
            std::string(std::istreambuf_iterator<char>(b), {}));
  // The log has what the station took and what it sent; the replay gives every plan again.
  const station::ReplayResult rep = station::replay_ground_station(
      mission::load_cloud_mission_config((out / "mission.yaml").string()), log);
  EXPECT_TRUE(rep.identical) << rep.first_difference;
  // Every plan message, the empty ones of before the planner was ready included.
  EXPECT_EQ(rep.plans_compared, 2 * r.plans_sent + t.at("plans_not_ready").get<int>());
  fs::remove_all(out);
}

TEST(LiveStationTest, SignedLinkRefusesUnsignedForgedTamperedAndReplayedMessages) {
  const std::string u = url(7);
  const fs::path out =
      fs::temp_directory_path() / ("skyobs_live_signed_" + std::to_string(getpid()));
  std::array<std::uint8_t, 32> kb{}, other{};
  for (std::size_t i = 0; i < kb.size(); ++i) {
    kb[i] = static_cast<std::uint8_t>(i + 1);
    other[i] = static_cast<std::uint8_t>(100 + i);
  }
  const link::LinkKey key = link::make_link_key(kb, "test key");
  station::LiveStationOptions o;
  o.config = small_config();
  o.lcm_url = u;
  o.key = key;
  o.out_dir = out.string();
  o.tolerance_s = 0.2;
  o.plan_lead_s = 0.8;
  o.duration_s = 1.5;
  station::LiveStation st(o);
  Vehicles vehicles(u, key);
  Vehicles plain(u, std::nullopt);
  Vehicles forger(u, link::make_link_key(other, "another key"));
  PlanListener listener(u, key);
  std::atomic<bool> done{false};
  std::thread fleet([&] {
    for (int k = 0; !done; ++k) {
      const std::int64_t now = wall_us();
      vehicles.speak(0, now, k);
      vehicles.speak(1, now, k);
      if (k == 2) {
        aircraft_state_t s = vehicles.last_state_;
        s.utime = now + 10;
        plain.send(1, "firmware1/state", s);  // unsigned
        s.utime = now + 20;
        forger.send(1, "firmware1/state", s);  // another key
        s.utime = now + 30;
        std::vector<std::uint8_t> b = vehicles.bytes(1, "firmware1/state", msgs::encode(s));
        std::vector<std::uint8_t> altered = b;
        altered[20] ^= 1;
        vehicles.raw("firmware1/state", altered);  // tampered
        vehicles.raw("firmware1/state", b);        // the original: accepted
        vehicles.raw("firmware1/state", b);        // again: replayed
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(150));
    }
  });
  std::atomic<int> never{0};
  std::ostringstream status;
  const station::LiveStationResult r = st.run(never, status);
  done = true;
  fleet.join();
  const nlohmann::json t = read_json(r.timing_path);
  const nlohmann::json& refused = t.at("refused");
  for (const char* why : {"unsigned", "wrong_key", "tampered", "replayed"})
    EXPECT_EQ(refused.value(why, 0), 1) << why << " in " << refused.dump();
  EXPECT_TRUE(t.at("signed").get<bool>());
  EXPECT_EQ(r.stop_us, 1500000);
  EXPECT_EQ(r.plans_sent, 1);  // t = 1 s
  std::lock_guard<std::mutex> lock(listener.mu_);
  EXPECT_EQ(listener.unverified, 0);
  EXPECT_EQ(listener.plans["planner/plan0"], 1);
  EXPECT_EQ(listener.plans["planner/plan1"], 1);
  fs::remove_all(out);
}

TEST(LiveStationTest, BadOptionsAreNamedBeforeAnythingStarts) {
  station::LiveStationOptions o;
  o.config = small_config();
  o.plan_lead_s = 0.8;
  o.lcm_url = "udpm://300.1.2.3:7667";
  EXPECT_THROW(
      {
        try {
          station::LiveStation st(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("cannot be opened"));
          throw;
        }
      },
      std::invalid_argument);
  o.lcm_url = url(3);
  o.plan_lead_s = 0.1;  // not after the tolerance
  EXPECT_THROW(station::LiveStation{o}, std::invalid_argument);
  o.plan_lead_s = 1.0;  // not before the replan period
  EXPECT_THROW(station::LiveStation{o}, std::invalid_argument);
  o.plan_lead_s = 0.8;
  o.tick_s = 0.3;  // 1 s is not a multiple
  EXPECT_THROW(station::LiveStation{o}, std::invalid_argument);
}

}  // namespace
