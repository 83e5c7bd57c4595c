// SPDX-License-Identifier: MIT
// The firmware node in a dsaam::System: a scripted flight (truth + noisy sensors, closed
// loop on the actuator flow), a scripted planner, and a ground sink.
#include "skyobs/firmware/firmware_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "dsaam/system.hpp"

namespace skyobs::firmware {
namespace {

constexpr dsaam::Time kTenth = 100000;
constexpr dsaam::Time kSecond = 1000000;
constexpr dsaam::Time kStop = 40 * kSecond;
const Eigen::Vector3d kWind(3.0, -1.0, 0.6);

struct Record {
  std::vector<actuator_command_t> commands;  // as the flight consumed them
  std::vector<wind_sample_t> samples;
  std::vector<aircraft_state_t> states;
  std::vector<AircraftState> truth;  // truth at every whole second
  // One digest per consuming node: with the threads executor nodes run concurrently.
  std::uint64_t flight_digest = 1469598103934665603ull;
  std::uint64_t ground_digest = 1469598103934665603ull;

  // FNV-1a over the LCM encoding: canonical bytes, no struct padding.
  template <class T>
  static void mix(std::uint64_t& digest, const T& msg) {
    std::vector<unsigned char> buf(static_cast<std::size_t>(msg.getEncodedSize()));
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    for (unsigned char b : buf) digest = (digest ^ b) * 1099511628211ull;
  }
};

Record run_mission(dsaam::Executor executor) {
  Record rec;
  FirmwareConfig config;
  Firmware firmware(config);
  const AircraftModel model(config.aircraft);
  const FirmwareFlows flows = FirmwareFlows::for_uav(0);

  dsaam::System sys;
  // Scripted flight: truth flies the last command consumed; sensors carry seeded noise.
  auto& flight = sys.add_node("flight0");
  AircraftState truth;
  truth.p_WB = Eigen::Vector3d(0, 0, 800);
  truth.energy_j = config.aircraft.battery_energy;
  AircraftCommand flown{50.0, 33.0, 15.0};
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> n(0.0, 1.0);
  const WindEstimatorConfig noise;
  flight.publish<aircraft_sensors_t>(flows.sensors, [&](dsaam::Time t, aircraft_sensors_t& s) {
    if (t > 0) truth = model.propagate(truth, flown, 1e-6 * kTenth, kWind);
    if (t % kSecond == 0) rec.truth.push_back(truth);
    s.utime = t;
    s.uav_id = 0;
    s.gps_fix = 1;
    const Eigen::Vector3d v = AircraftModel::air_velocity(truth, flown.airspeed) + kWind;
    const Attitude att = model.attitude_of(truth, flown);
    for (int i = 0; i < 3; ++i) {
      s.p_WB[i] = truth.p_WB[i];
      s.v_WB_W[i] = v[i] + noise.gps_velocity_std * n(rng);
    }
    s.airspeed = flown.airspeed + noise.airspeed_std * n(rng);
    s.roll = att.roll + noise.attitude_std * n(rng);
    s.pitch = att.pitch + noise.attitude_std * n(rng);
    s.yaw = att.yaw + noise.attitude_std * n(rng);
    s.energy_j = truth.energy_j;
    return t + kTenth;
  });
  flight.subscribe<actuator_command_t>(flows.actuators,
                                       [&](const actuator_command_t& c, dsaam::Time, dsaam::Time) {
                                         flown = AircraftCommand{c.turn_radius, c.p_in, c.airspeed};
                                         rec.commands.push_back(c);
                                         Record::mix(rec.flight_digest, c);
                                       });

  // Firmware under test.
  auto& fw_node = sys.add_node("firmware0");
  wire_firmware(fw_node, firmware, flows);

  // Scripted planner: a plan every 10 s from 10 s, alternating turn directions.
  auto& planner = sys.add_node("planner");
  std::int64_t plan_id = 0;
  planner.publish<control_plan_t>(
      flows.plan,
      [&](dsaam::Time t, control_plan_t& p) {
        p.utime = t;
        p.uav_id = 0;
        p.plan_id = ++plan_id;
        p.start_utime = t;
        p.slice_duration_us = kSecond;
        p.airspeed = 15.0;
        p.num_slices = 20;
        p.turn_radius.assign(20, plan_id % 2 ? 70.0 : -90.0);
        p.p_in.assign(20, 40.0);
        return t + 10 * kSecond;
      },
      dsaam::OutputOptions{10 * kSecond, dsaam::FlowType::kObservation, {}});

  // Ground: mapper and planner inputs.
  auto& ground = sys.add_node("ground");
  ground.subscribe<wind_sample_t>(flows.wind_sample,
                                  [&](const wind_sample_t& w, dsaam::Time, dsaam::Time) {
                                    rec.samples.push_back(w);
                                    Record::mix(rec.ground_digest, w);
                                  });
  ground.subscribe<aircraft_state_t>(flows.state,
                                     [&](const aircraft_state_t& s, dsaam::Time, dsaam::Time) {
                                       rec.states.push_back(s);
                                       Record::mix(rec.ground_digest, s);
                                     });

  dsaam::RunOptions options;
  options.stop = kStop;
  options.executor = executor;
  sys.run(options);
  return rec;
}

TEST(FirmwareNodeTest, FliesPlansAndPublishesSamplesAndStates) {
  const Record rec = run_mission(dsaam::Executor::kSingle);
  ASSERT_EQ(rec.commands.size(), 400u);  // 0 to 39.9 s every 0.1 s
  ASSERT_EQ(rec.samples.size(), 39u);    // 1 to 39 s every second
  ASSERT_EQ(rec.states.size(), 39u);

  for (const actuator_command_t& c : rec.commands) {
    SCOPED_TRACE(c.utime);
    if (c.utime < 10 * kSecond) {
      EXPECT_EQ(c.plan_id, -1);  // loiter until the first plan
      EXPECT_EQ(c.turn_radius, 50.0);
    } else {
      // The plan of time T flies from T on: observation flow, consumed before the command.
      const std::int64_t id = c.utime / (10 * kSecond);
      EXPECT_EQ(c.plan_id, id);
      EXPECT_EQ(c.slice_index, (c.utime % (10 * kSecond)) / kSecond);
      EXPECT_EQ(c.turn_radius, id % 2 ? 70.0 : -90.0);
    }
  }
  // Wind samples track the truth after a few seconds; states predict the truth.
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    const wind_sample_t& w = rec.samples[i];
    const dsaam::Time t = static_cast<dsaam::Time>(i + 1) * kSecond;
    SCOPED_TRACE(t);
    EXPECT_EQ(w.utime, t - kTenth);  // prediction flow: the readings of t are not in yet
    for (int k = 0; k < 3; ++k) {
      if (t >= 3 * kSecond) {
        EXPECT_LT(std::abs(w.wind_W[k] - kWind[k]), 1.2);
      }
      EXPECT_GT(w.wind_var[k], 0.0);
    }
    const aircraft_state_t& s = rec.states[i];
    const AircraftState& truth = rec.truth[i + 1];
    EXPECT_EQ(s.utime, t);
    const Eigen::Vector3d p(s.p_WB[0], s.p_WB[1], s.p_WB[2]);
    // 0.1 s of prediction with a wind error below ~1 m/s and noisy attitude: within 1 m.
    EXPECT_LT((p - truth.p_WB).norm(), 1.0);
    EXPECT_NEAR(s.energy_j, truth.energy_j, 1e-6);  // same command, same ledger
  }
  EXPECT_EQ(rec.states.back().command.plan_id, 3);
}

TEST(FirmwareNodeTest, SameBitsWithEitherExecutor) {
  const Record single = run_mission(dsaam::Executor::kSingle);
  const Record threads = run_mission(dsaam::Executor::kThreads);
  EXPECT_EQ(single.flight_digest, threads.flight_digest);
  EXPECT_EQ(single.ground_digest, threads.ground_digest);
  EXPECT_EQ(single.commands.size(), threads.commands.size());
}

}  // namespace
}  // namespace skyobs::firmware
