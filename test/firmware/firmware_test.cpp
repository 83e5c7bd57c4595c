// SPDX-License-Identifier: MIT
#include "skyobs/firmware/firmware.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace skyobs::firmware {
namespace {

constexpr std::int64_t kSecond = 1000000;

// Noise-free sensors of a truth state flying `command` in wind `wind`.
aircraft_sensors_t sensors_of(const AircraftModel& model, const AircraftState& x,
                              const AircraftCommand& command, const Eigen::Vector3d& wind,
                              std::int64_t utime, int uav_id = 2) {
  aircraft_sensors_t s{};
  s.utime = utime;
  s.uav_id = uav_id;
  s.gps_fix = 1;
  const Eigen::Vector3d v = AircraftModel::air_velocity(x, command.airspeed) + wind;
  for (int i = 0; i < 3; ++i) {
    s.p_WB[i] = x.p_WB[i];
    s.v_WB_W[i] = v[i];
  }
  const Attitude att = model.attitude_of(x, command);
  s.airspeed = command.airspeed;
  s.roll = att.roll;
  s.pitch = att.pitch;
  s.yaw = att.yaw;
  s.energy_j = x.energy_j;
  return s;
}

control_plan_t plan_message(int uav_id, std::int64_t id, std::int64_t start, int slices) {
  control_plan_t p;
  p.utime = start;
  p.uav_id = uav_id;
  p.plan_id = id;
  p.start_utime = start;
  p.slice_duration_us = kSecond;
  p.airspeed = 15.0;
  p.num_slices = slices;
  for (int k = 0; k < slices; ++k) {
    p.turn_radius.push_back(k % 2 ? -80.0 : 60.0);
    p.p_in.push_back(40.0 + k);
  }
  p.utility = p.utility_energy = p.utility_information = p.utility_goal = 0.0;
  return p;
}

FirmwareConfig config() {
  FirmwareConfig c;
  c.uav_id = 2;
  return c;
}

TEST(FirmwareTest, LoitersAndPublishesNoEstimateBeforeAnyInput) {
  Firmware fw(config());
  actuator_command_t cmd{};
  fw.fill_actuator_command(0, cmd);
  EXPECT_EQ(cmd.uav_id, 2);
  EXPECT_EQ(cmd.plan_id, -1);
  EXPECT_EQ(cmd.slice_index, -1);
  EXPECT_EQ(cmd.turn_radius, 50.0);
  wind_sample_t w{};
  fw.fill_wind_sample(kSecond, w);
  EXPECT_EQ(w.utime, kSecond);
  EXPECT_TRUE(std::isnan(w.wind_W[0]));
  EXPECT_TRUE(std::isinf(w.wind_var[2]));
  aircraft_state_t s{};
  fw.fill_state(kSecond, s);
  EXPECT_TRUE(std::isnan(s.p_WB[0]));
  EXPECT_EQ(s.command.turn_radius, 50.0);
}

// With noise-free sensors the wind estimate is exact, so the predicted state is the truth.
TEST(FirmwareTest, StateIsTheLatestReadingPropagatedByTheModel) {
  Firmware fw(config());
  const AircraftModel& model = fw.model();
  const Eigen::Vector3d wind(2.0, -1.0, 0.5);
  AircraftState truth;
  truth.p_WB = Eigen::Vector3d(100, 50, 800);
  truth.energy_j = 70000;
  actuator_command_t sent{};
  Eigen::Vector3d last_reading_p;
  for (int k = 0; k <= 10; ++k) {
    const std::int64_t t = k * kSecond / 10;
    fw.fill_actuator_command(t, sent);
    const AircraftCommand cmd{sent.turn_radius, sent.p_in, sent.airspeed};
    fw.on_sensors(sensors_of(model, truth, cmd, wind, t));
    last_reading_p = truth.p_WB;
    truth = model.propagate(truth, cmd, 0.1, wind);
  }
  // Last reading at 1.0 s; ask for the state at 1.7 s.
  const AircraftCommand cmd{sent.turn_radius, sent.p_in, sent.airspeed};
  const AircraftState expected = model.propagate(truth, cmd, 0.6, wind);
  aircraft_state_t s{};
  fw.fill_state(17 * kSecond / 10, s);
  EXPECT_EQ(s.utime, 17 * kSecond / 10);
  EXPECT_NEAR(s.p_WB[0], expected.p_WB.x(), 1e-9);
  EXPECT_NEAR(s.p_WB[1], expected.p_WB.y(), 1e-9);
  EXPECT_NEAR(s.p_WB[2], expected.p_WB.z(), 1e-9);
  EXPECT_NEAR(s.psi, expected.psi, 1e-12);
  EXPECT_NEAR(s.energy_j, expected.energy_j, 1e-6);
  const Eigen::Vector3d v = AircraftModel::air_velocity(expected, 15.0) + wind;
  EXPECT_NEAR(s.v_WB_W[0], v.x(), 1e-9);
  EXPECT_EQ(s.command.utime, kSecond);  // the command in force since it was sent at 1 s

  wind_sample_t w{};
  fw.fill_wind_sample(2 * kSecond, w);
  EXPECT_EQ(w.utime, kSecond);  // the time of the reading it comes from
  EXPECT_NEAR(w.wind_W[0], 2.0, 1e-9);
  EXPECT_NEAR(w.wind_W[2], 0.5, 1e-9);
  EXPECT_EQ(w.p_WB[0], last_reading_p.x());  // where it was measured
  EXPECT_EQ(w.p_WB[2], last_reading_p.z());
  EXPECT_EQ(fw.counters().sensors_accepted, 11u);
}

TEST(FirmwareTest, RejectedReadingsAreCountedAndIgnored) {
  Firmware fw(config());
  AircraftState x;
  const AircraftCommand cmd{50.0, 33.0, 15.0};
  fw.on_sensors(sensors_of(fw.model(), x, cmd, Eigen::Vector3d::Zero(), 0));
  aircraft_sensors_t bad = sensors_of(fw.model(), x, cmd, Eigen::Vector3d::Zero(), 100000);
  bad.gps_fix = 0;
  fw.on_sensors(bad);
  bad.gps_fix = 1;
  bad.airspeed = std::nan("");
  fw.on_sensors(bad);
  EXPECT_EQ(fw.counters().sensors_accepted, 1u);
  EXPECT_EQ(fw.counters().sensors_rejected, 2u);
  EXPECT_EQ(fw.wind_estimator().last_rejection().status, WindInputStatus::kNotFinite);
}

TEST(FirmwareTest, ExecutesPlansForItsUavOnly) {
  Firmware fw(config());
  EXPECT_EQ(fw.on_plan(plan_message(1, 1, 0, 20), 0), PlanStatus::kMalformed);
  EXPECT_EQ(fw.counters().plans_wrong_uav, 1u);
  EXPECT_EQ(fw.on_plan(plan_message(2, 1, 0, 20), 0), PlanStatus::kAccepted);
  actuator_command_t cmd{};
  fw.fill_actuator_command(3 * kSecond + 5, cmd);
  EXPECT_EQ(cmd.plan_id, 1);
  EXPECT_EQ(cmd.slice_index, 3);
  EXPECT_EQ(cmd.turn_radius, -80.0);
  EXPECT_EQ(cmd.p_in, 43.0);
  EXPECT_EQ(cmd.gamma_target,
            fw.model().performance(AircraftCommand{-80.0, 43.0, 15.0}).gamma_target);

  // Arrays that disagree with num_slices, or too many slices: refused, plan 1 continues.
  control_plan_t broken = plan_message(2, 2, 4 * kSecond, 20);
  broken.p_in.pop_back();
  EXPECT_EQ(fw.on_plan(broken, 4 * kSecond), PlanStatus::kMalformed);
  const control_plan_t huge = plan_message(2, 3, 4 * kSecond, kMaxPlanSlices + 1);
  EXPECT_EQ(fw.on_plan(huge, 4 * kSecond), PlanStatus::kMalformed);
  EXPECT_THAT(fw.executor().last_report().message.data(), ::testing::HasSubstr("65 slices"));
  EXPECT_EQ(fw.counters().plans_refused, 2u);
  fw.fill_actuator_command(4 * kSecond, cmd);
  EXPECT_EQ(cmd.plan_id, 1);
}

TEST(FirmwareTest, BadConfigurationThrows) {
  FirmwareConfig c = config();
  c.executor.loiter_radius = 5.0;
  EXPECT_THROW(Firmware{c}, std::invalid_argument);
  c = config();
  c.aircraft.mass = 0.0;
  EXPECT_THROW(Firmware{c}, std::invalid_argument);
  c = config();
  c.wind.wind_random_walk = -1.0;
  EXPECT_THROW(Firmware{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::firmware
