// SPDX-License-Identifier: MIT
#include "skyobs/sim/flight/flight_truth.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/uniform_wind_field.hpp"

namespace skyobs::sim {
namespace {

using firmware::AircraftCommand;
using firmware::AircraftModel;
using firmware::AircraftParams;
using firmware::AircraftState;

constexpr double kPositionTolerance = 1e-8;  // [m] rounding over 100 composed substeps
constexpr double kCommandPeriod = 0.1;       // [s] actuator flow period (docs/architecture.md)

AircraftState start() {
  AircraftState x;
  x.p_WB = Eigen::Vector3d(0, 0, 800);
  x.psi = 0.3;
  x.gamma = 0.0;
  x.energy_j = AircraftParams::mako().battery_energy;
  return x;
}

// A climbing left turn: the pull-up phase, then steady climb, both in the window.
const AircraftCommand kClimbingTurn{/*turn_radius=*/60.0, /*p_in=*/70.0, /*airspeed=*/15.0};

// Flies `command` for `seconds` in 0.1 s command periods.
FlightTruthSample fly(FlightTruth& truth, const AircraftCommand& command, double seconds) {
  const double t0 = truth.truth().t;
  const int n = static_cast<int>(std::lround(seconds / kCommandPeriod));
  for (int i = 1; i <= n; ++i) truth.advance_to(t0 + i * kCommandPeriod, command);
  return truth.truth();
}

TEST(FlightTruthTest, StillAirMatchesTheClosedForm) {
  const AircraftModel model(AircraftParams::mako());
  FlightTruth truth(model, std::make_shared<UniformWindField>(), start(), kClimbingTurn, 0.0);
  const FlightTruthSample end = fly(truth, kClimbingTurn, 10.0);
  const AircraftState closed = model.propagate(start(), kClimbingTurn, 10.0);
  EXPECT_NEAR((end.state.p_WB - closed.p_WB).norm(), 0.0, kPositionTolerance);
  EXPECT_NEAR(end.state.psi, closed.psi, 1e-10);
  EXPECT_NEAR(end.state.gamma, closed.gamma, 1e-12);
  EXPECT_NEAR(end.state.energy_j, closed.energy_j, 1e-8);
  EXPECT_NEAR(end.t, 10.0, 1e-12);
  EXPECT_GT(end.state.p_WB.z(), 801.0);  // it did climb: the test is not trivially still
}

TEST(FlightTruthTest, UniformWindAddsWindTimesTime) {
  const AircraftModel model(AircraftParams::mako());
  const Eigen::Vector3d wind(3.0, -2.0, 0.5);
  FlightTruth truth(model, std::make_shared<UniformWindField>(wind), start(), kClimbingTurn, 0.0);
  const FlightTruthSample end = fly(truth, kClimbingTurn, 10.0);
  const AircraftState still = model.propagate(start(), kClimbingTurn, 10.0);
  EXPECT_NEAR((end.state.p_WB - (still.p_WB + wind * 10.0)).norm(), 0.0, kPositionTolerance);
  EXPECT_NEAR(end.state.energy_j, still.energy_j, 1e-8);  // wind costs no battery energy
  // Ground velocity = air velocity + wind.
  EXPECT_NEAR((end.v_WB_W - (AircraftModel::air_velocity(end.state, 15.0) + wind)).norm(), 0.0,
              1e-12);
  EXPECT_EQ(end.wind_W, wind);
}

TEST(FlightTruthTest, UpdraftClimbsFasterAtTheSamePower) {
  const AircraftModel model(AircraftParams::mako());
  const AircraftCommand level{60.0, model.level_flight_power(15.0, 60.0), 15.0};
  FlightTruth still(model, std::make_shared<UniformWindField>(), start(), level, 0.0);
  FlightTruth lifted(model, std::make_shared<UniformWindField>(Eigen::Vector3d(0, 0, 2.0)), start(),
                     level, 0.0);
  const double z_still = fly(still, level, 20.0).state.p_WB.z();
  const double z_lifted = fly(lifted, level, 20.0).state.p_WB.z();
  EXPECT_NEAR(z_still, 800.0, 1e-6);  // level-flight power holds altitude
  EXPECT_NEAR(z_lifted - z_still, 2.0 * 20.0, 1e-6);
  EXPECT_EQ(still.truth().state.energy_j, lifted.truth().state.energy_j);
}

TEST(FlightTruthTest, CirclingInACumulusThermalGainsWhatTheUpdraftGives) {
  CumulusConfig c;
  c.seed = 1;
  ThermalParams th;
  th.x = 0;
  th.y = 0;
  th.t_birth = -1000;
  th.mature_time = 5000;
  th.rise_speed = 0;
  c.use_explicit_thermals = true;
  c.thermals = {th};
  c.turbulence.sigma = 0.0;
  auto cloud = std::make_shared<CumulusWindField>(c);
  const AircraftModel model(AircraftParams::mako());
  const AircraftCommand circle{50.0, model.level_flight_power(15.0, 50.0), 15.0};
  // Start on the circle of radius 50 m around the thermal axis, flying tangentially.
  AircraftState x = start();
  x.p_WB = Eigen::Vector3d(50.0, 0.0, 900.0);
  x.psi = M_PI / 2;
  FlightTruth truth(model, cloud, x, circle, 0.0);
  double w_sum = 0.0;
  int n = 0;
  for (int i = 1; i <= 300; ++i) {
    w_sum += truth.truth().wind_W.z();
    ++n;
    truth.advance_to(i * kCommandPeriod, circle);
  }
  const double climb = truth.truth().state.p_WB.z() - 900.0;
  EXPECT_GT(climb, 30.0 * 3.0);                // a strong thermal: > 3 m/s on average
  EXPECT_NEAR(climb / 30.0, w_sum / n, 0.05);  // the climb is the updraft it flew in
}

TEST(FlightTruthTest, MidpointSubstepsConvergeInSecondOrder) {
  CumulusConfig c;
  c.seed = 2;
  c.mean_wind = Eigen::Vector2d(3.0, 1.0);
  auto cloud = std::make_shared<CumulusWindField>(c);
  const AircraftModel model(AircraftParams::mako());
  auto end_point = [&](double substep) {
    FlightTruth truth(model, cloud, start(), kClimbingTurn, 0.0, substep);
    return fly(truth, kClimbingTurn, 20.0).state.p_WB;
  };
  const Eigen::Vector3d reference = end_point(0.001);
  const double e_coarse = (end_point(0.1) - reference).norm();
  const double e_fine = (end_point(0.05) - reference).norm();
  EXPECT_LT(e_coarse, 0.05);          // [m] after 20 s even at one substep per command
  EXPECT_GT(e_coarse / e_fine, 3.0);  // halving h divides the error by ~4
}

TEST(FlightTruthTest, SensorTruthAndErrors) {
  const AircraftModel model(AircraftParams::mako());
  FlightTruth truth(model, std::make_shared<UniformWindField>(Eigen::Vector3d(1, 0, 0)), start(),
                    kClimbingTurn, 5.0);
  truth.advance_to(5.1, kClimbingTurn);
  const SensorTruth s = truth.sensor_truth();
  EXPECT_EQ(s.p_WB, truth.truth().state.p_WB);
  EXPECT_EQ(s.v_WB_W, truth.truth().v_WB_W);
  EXPECT_EQ(s.airspeed, 15.0);
  EXPECT_EQ(s.yaw, truth.truth().state.psi);
  EXPECT_LT(s.roll, 0.0);  // a left turn banks left: roll < 0 in REP-103
  EXPECT_EQ(s.energy_j, truth.truth().state.energy_j);
  EXPECT_THROW(truth.advance_to(5.1, kClimbingTurn), std::invalid_argument);
  EXPECT_THROW(FlightTruth(model, nullptr, start(), kClimbingTurn, 0.0), std::invalid_argument);
  EXPECT_THROW(
      FlightTruth(model, std::make_shared<UniformWindField>(), start(), kClimbingTurn, 0.0, 0.0),
      std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::sim
