// SPDX-License-Identifier: MIT
#include "skyobs/sim/node/flight_sim.hpp"

#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "skyobs/sim/random/rng.hpp"

namespace skyobs::sim {
namespace {

constexpr double kSecondsPerMicro = 1e-6;

firmware::AircraftState initial_state(const FlightSimConfig& c) {
  firmware::AircraftState x;
  x.p_WB = c.p_WB0;
  x.psi = c.psi0;
  x.gamma = 0.0;
  x.energy_j = c.aircraft.battery_energy;
  return x;
}

firmware::AircraftCommand cruise(const firmware::AircraftModel& model) {
  const double v = model.params().cruise_airspeed;
  return firmware::AircraftCommand{firmware::kStraight,
                                   model.level_flight_power(v, firmware::kStraight), v};
}

}  // namespace

FlightSim::FlightSim(const FlightSimConfig& config, std::shared_ptr<const WindField> wind)
    : config_(config),
      model_(config.aircraft),
      truth_(model_, std::move(wind), initial_state(config), cruise(model_), 0.0,
             config.max_substep),
      sensors_(config.sensors,
               derive_seed(config.mission_seed, fmt::format("flight{}/sensors", config.uav_id))),
      command_(cruise(model_)) {
  command_msg_.utime = 0;
  command_msg_.uav_id = config.uav_id;
  command_msg_.plan_id = -1;
  command_msg_.slice_index = -1;
  command_msg_.turn_radius = command_.turn_radius;
  command_msg_.p_in = command_.p_in;
  command_msg_.airspeed = command_.airspeed;
  command_msg_.gamma_target = 0.0;
}

void FlightSim::advance(std::int64_t utime) {
  if (utime < utime_) {
    throw std::invalid_argument(
        fmt::format("flight{}: event at t={} us is before the truth time t={} us", config_.uav_id,
                    utime, utime_));
  }
  if (utime == utime_) return;
  truth_.advance_to(kSecondsPerMicro * static_cast<double>(utime), command_);
  utime_ = utime;
}

void FlightSim::on_actuators(const actuator_command_t& msg) {
  if (msg.uav_id != config_.uav_id) {
    throw std::invalid_argument(
        fmt::format("flight{}: actuator command for uav_id {}", config_.uav_id, msg.uav_id));
  }
  advance(msg.utime);
  command_ = firmware::AircraftCommand{msg.turn_radius, msg.p_in, msg.airspeed};
  firmware::CommandReport report;
  model_.clamp(command_, &report);
  if (report.any()) ++commands_clamped_;
  command_msg_ = msg;
}

void FlightSim::fill_sensors(std::int64_t utime, aircraft_sensors_t& out) {
  advance(utime);
  const double t = kSecondsPerMicro * static_cast<double>(utime);
  const SensorReadings r = sensors_.measure(t, truth_.sensor_truth());
  out.utime = utime;
  out.uav_id = config_.uav_id;
  out.gps_fix = r.gps_fix;
  for (int i = 0; i < 3; ++i) {
    out.p_WB[i] = r.p_WB[i];
    out.v_WB_W[i] = r.v_WB_W[i];
  }
  out.airspeed = r.airspeed;
  out.roll = r.roll;
  out.pitch = r.pitch;
  out.yaw = r.yaw;
  out.energy_j = r.energy_j;
}

void FlightSim::fill_truth(std::int64_t utime, aircraft_state_t& out) {
  advance(utime);
  const FlightTruthSample& s = truth_.truth();
  out.utime = utime;
  out.uav_id = config_.uav_id;
  for (int i = 0; i < 3; ++i) {
    out.p_WB[i] = s.state.p_WB[i];
    out.v_WB_W[i] = s.v_WB_W[i];
  }
  out.psi = s.state.psi;
  out.gamma = s.state.gamma;
  out.airspeed = s.command.airspeed;
  out.energy_j = s.state.energy_j;
  out.command = command_msg_;
}

}  // namespace skyobs::sim
