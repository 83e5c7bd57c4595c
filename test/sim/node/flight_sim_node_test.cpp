// SPDX-License-Identifier: MIT
// The simulated flight in a dsaam::System, closed-loop with a scripted firmware node.
#include "skyobs/sim/node/flight_sim_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsaam/system.hpp"
#include "skyobs/sim/wind/cumulus_wind_field.hpp"

namespace skyobs::sim {
namespace {

constexpr dsaam::Time kTenth = 100000;    // [us]
constexpr dsaam::Time kSecond = 1000000;  // [us]
constexpr dsaam::Time kStop = 20 * kSecond;

// The scripted firmware's command at `utime`: a left circle, then a right climbing circle.
actuator_command_t scripted_command(dsaam::Time utime) {
  actuator_command_t c{};
  c.utime = utime;
  c.uav_id = 0;
  c.plan_id = -1;
  c.slice_index = -1;
  c.airspeed = 15.0;
  c.turn_radius = utime < 8 * kSecond ? 60.0 : -80.0;
  c.p_in = utime < 8 * kSecond ? 30.0 : 80.0;
  c.gamma_target = 0.0;
  return c;
}

std::shared_ptr<const WindField> cloud() {
  CumulusConfig c;
  c.seed = 3;
  c.mean_wind = Eigen::Vector2d(2.0, 1.0);
  return std::make_shared<CumulusWindField>(c);
}

struct Record {
  std::vector<aircraft_sensors_t> sensors;
  std::vector<aircraft_state_t> truth;
};

Record run_mission(dsaam::Executor executor, int firmware_uav_id = 0) {
  Record rec;
  FlightSimConfig config;
  config.mission_seed = 99;
  FlightSim sim(config, cloud());
  dsaam::System sys;
  auto& flight = sys.add_node("flight0");
  wire_flight_sim(flight, sim, FlightSimFlows::for_uav(0));

  auto& firmware = sys.add_node("firmware0");
  firmware.subscribe<aircraft_sensors_t>(
      "flight0/sensors",
      [&](const aircraft_sensors_t& s, dsaam::Time, dsaam::Time) { rec.sensors.push_back(s); });
  firmware.publish<actuator_command_t>(
      "firmware0/actuators",
      [firmware_uav_id](dsaam::Time t, actuator_command_t& c) {
        c = scripted_command(t);
        c.uav_id = firmware_uav_id;
        return t + kTenth;
      },
      dsaam::OutputOptions{0, dsaam::FlowType::kObservation, {}});

  auto& report = sys.add_node("report");
  report.subscribe<aircraft_state_t>("flight0/truth", [&](const aircraft_state_t& s, dsaam::Time,
                                                          dsaam::Time) { rec.truth.push_back(s); });

  dsaam::RunOptions options;
  options.stop = kStop;
  options.executor = executor;
  sys.run(options);
  return rec;
}

TEST(FlightSimNodeTest, TruthIsTheAircraftFlownThroughTheWindWithTheCommandsReceived) {
  const Record rec = run_mission(dsaam::Executor::kSingle);
  ASSERT_EQ(rec.sensors.size(), 200u);  // 0 to 19.9 s every 0.1 s
  ASSERT_EQ(rec.truth.size(), 200u);

  // The same flight without DSAAM: command k applies over [k, k + 1) tenths.
  const firmware::AircraftModel model(firmware::AircraftParams::mako());
  firmware::AircraftState x0;
  x0.p_WB = Eigen::Vector3d(0, 0, 800);
  x0.energy_j = model.params().battery_energy;
  const firmware::AircraftCommand cruise{firmware::kStraight,
                                         model.level_flight_power(15.0, firmware::kStraight), 15.0};
  FlightTruth expected(model, cloud(), x0, cruise, 0.0);
  for (std::size_t k = 0; k < rec.truth.size(); ++k) {
    const aircraft_state_t& s = rec.truth[k];
    SCOPED_TRACE(s.utime);
    const dsaam::Time utime = static_cast<dsaam::Time>(k) * kTenth;
    ASSERT_EQ(s.utime, utime);
    if (k > 0) {
      const actuator_command_t c = scripted_command(utime - kTenth);
      expected.advance_to(1e-6 * static_cast<double>(utime),
                          firmware::AircraftCommand{c.turn_radius, c.p_in, c.airspeed});
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(s.p_WB[i], expected.truth().state.p_WB[i]);  // bit for bit
      EXPECT_EQ(s.v_WB_W[i], expected.truth().v_WB_W[i]);
    }
    EXPECT_EQ(s.energy_j, expected.truth().state.energy_j);
    if (k > 0) {
      EXPECT_EQ(s.command.utime, utime - kTenth);  // the command in force
    }
  }
  // The climbing right turn after 8 s did climb, and turned right.
  EXPECT_GT(rec.truth.back().p_WB[2], rec.truth[80].p_WB[2] + 20.0);

  // Sensors are the truth plus noise of the documented size.
  double max_position_error = 0.0;
  for (std::size_t k = 0; k < rec.sensors.size(); ++k) {
    const aircraft_sensors_t& s = rec.sensors[k];
    ASSERT_EQ(s.utime, rec.truth[k].utime);
    EXPECT_TRUE(s.gps_fix);
    for (int i = 0; i < 3; ++i) {
      max_position_error = std::max(max_position_error, std::abs(s.p_WB[i] - rec.truth[k].p_WB[i]));
    }
    EXPECT_NEAR(s.airspeed, 15.0, 2.0);
  }
  EXPECT_GT(max_position_error, 0.0);
  EXPECT_LT(max_position_error, 15.0);  // 5 sigma of a 3 m vertical bias
}

TEST(FlightSimNodeTest, SameBitsWithThreadsOrSingleExecutor) {
  const Record a = run_mission(dsaam::Executor::kSingle);
  const Record b = run_mission(dsaam::Executor::kThreads);
  ASSERT_EQ(a.sensors.size(), b.sensors.size());
  for (std::size_t k = 0; k < a.sensors.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(a.sensors[k].p_WB[i], b.sensors[k].p_WB[i]);
      EXPECT_EQ(a.truth[k].p_WB[i], b.truth[k].p_WB[i]);
    }
    EXPECT_EQ(a.sensors[k].yaw, b.sensors[k].yaw);
    EXPECT_EQ(a.sensors[k].energy_j, b.sensors[k].energy_j);
  }
}

TEST(FlightSimNodeTest, ACommandForAnotherUavStopsTheRunWithAClearError) {
  try {
    run_mission(dsaam::Executor::kSingle, /*firmware_uav_id=*/1);
    FAIL() << "a command for uav 1 was flown by uav 0";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("actuator command for uav_id 1"));
  }
}

TEST(FlightSimTest, CommandsApplyFromTheirOwnTime) {
  FlightSimConfig config;
  FlightSim sim(config, cloud());
  aircraft_state_t s{};
  sim.fill_truth(0, s);
  actuator_command_t c = scripted_command(50000);  // at 0.05 s
  sim.on_actuators(c);
  sim.fill_truth(kTenth, s);
  EXPECT_EQ(s.command.utime, 50000);
  EXPECT_THROW(sim.fill_truth(kTenth / 2, s), std::invalid_argument);  // back in time
  c.turn_radius = 0.0;  // invalid: the model flies straight and counts it
  c.utime = 2 * kTenth;
  sim.on_actuators(c);
  EXPECT_EQ(sim.commands_clamped(), 1u);
}

}  // namespace
}  // namespace skyobs::sim
