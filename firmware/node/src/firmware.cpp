// SPDX-License-Identifier: MIT
#include "skyobs/firmware/firmware.hpp"

#include <cmath>
#include <cstddef>
#include <limits>

namespace skyobs::firmware {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

AirDataSample to_air_data(const aircraft_sensors_t& s) {
  AirDataSample a;
  a.utime = s.utime;
  a.gps_fix = s.gps_fix != 0;
  a.p_WB = Eigen::Vector3d(s.p_WB[0], s.p_WB[1], s.p_WB[2]);
  a.v_WB_W = Eigen::Vector3d(s.v_WB_W[0], s.v_WB_W[1], s.v_WB_W[2]);
  a.airspeed = s.airspeed;
  a.roll = s.roll;
  a.pitch = s.pitch;
  a.yaw = s.yaw;
  return a;
}

}  // namespace

Firmware::Firmware(const FirmwareConfig& config)
    : uav_id_(config.uav_id),
      model_(config.aircraft),
      estimator_(config.wind),
      executor_(model_, config.executor) {
  command_ = executor_.loiter();
}

void Firmware::on_sensors(const aircraft_sensors_t& sensors) noexcept {
  const AirDataSample sample = to_air_data(sensors);
  if (!estimator_.update(sample).accepted()) {
    ++counters_.sensors_rejected;
    return;
  }
  ++counters_.sensors_accepted;
  reading_ = sample;
  // The battery gauge is not an input of the wind triangle: a NaN keeps the last value.
  if (std::isfinite(sensors.energy_j) || !has_reading_) energy_j_ = sensors.energy_j;
  has_reading_ = true;
}

PlanStatus Firmware::on_plan(const control_plan_t& msg, std::int64_t now_utime) noexcept {
  if (msg.uav_id != uav_id_) {
    ++counters_.plans_wrong_uav;
    return PlanStatus::kMalformed;
  }
  Plan& plan = plan_buffer_;
  plan.plan_id = msg.plan_id;
  plan.publish_utime = msg.utime;
  plan.start_utime = msg.start_utime;
  plan.slice_duration_us = msg.slice_duration_us;
  plan.airspeed = msg.airspeed;
  plan.num_slices = msg.num_slices;
  const bool sizes_agree = msg.num_slices >= 0 &&
                           msg.turn_radius.size() == static_cast<std::size_t>(msg.num_slices) &&
                           msg.p_in.size() == static_cast<std::size_t>(msg.num_slices);
  if (!sizes_agree) {
    plan.num_slices = 0;  // refused as malformed by the executor, with its message
  } else if (msg.num_slices <= kMaxPlanSlices) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(msg.num_slices); ++k) {
      plan.turn_radius[k] = msg.turn_radius[k];
      plan.p_in[k] = msg.p_in[k];
    }
  }  // else: too many slices, refused by the executor without copying
  const PlanStatus status = executor_.submit(plan, now_utime);
  if (status == PlanStatus::kAccepted) {
    ++counters_.plans_accepted;
  } else {
    ++counters_.plans_refused;
  }
  return status;
}

void Firmware::write_command(actuator_command_t& out) const noexcept {
  out.utime = command_utime_;
  out.uav_id = uav_id_;
  out.plan_id = command_.plan_id;
  out.slice_index = command_.slice_index;
  out.turn_radius = command_.command.turn_radius;
  out.p_in = command_.command.p_in;
  out.airspeed = command_.command.airspeed;
  out.gamma_target = command_.gamma_target;
}

void Firmware::fill_actuator_command(std::int64_t utime, actuator_command_t& out) noexcept {
  command_ = executor_.command_at(utime);
  command_utime_ = utime;
  write_command(out);
}

void Firmware::fill_wind_sample(std::int64_t utime, wind_sample_t& out) noexcept {
  out.uav_id = uav_id_;
  const WindEstimate e = estimator_.sample();
  if (!e.valid) {
    out.utime = utime;
    for (int i = 0; i < 3; ++i) {
      out.p_WB[i] = kNaN;
      out.wind_W[i] = kNaN;
      out.wind_var[i] = kInf;
    }
    return;
  }
  out.utime = e.utime;
  for (int i = 0; i < 3; ++i) {
    out.p_WB[i] = e.p_WB[i];
    out.wind_W[i] = e.wind_W[i];
    out.wind_var[i] = e.wind_var[i];
  }
}

void Firmware::fill_state(std::int64_t utime, aircraft_state_t& out) noexcept {
  out.utime = utime;
  out.uav_id = uav_id_;
  write_command(out.command);  // the last command sent, stamped with when it was sent
  if (!has_reading_) {
    for (int i = 0; i < 3; ++i) {
      out.p_WB[i] = kNaN;
      out.v_WB_W[i] = kNaN;
    }
    out.psi = out.gamma = out.airspeed = out.energy_j = kNaN;
    return;
  }
  AircraftState x;
  x.p_WB = reading_.p_WB;
  x.psi = wrap_heading(reading_.yaw);
  x.gamma = -reading_.pitch;  // REP-103 pitch > 0 is nose down
  x.energy_j = energy_j_;
  const WindEstimate& wind = estimator_.current();
  const Eigen::Vector3d v_wind_W = wind.valid ? wind.wind_W : Eigen::Vector3d::Zero();
  const double dt = 1e-6 * static_cast<double>(utime - reading_.utime);
  // A state asked for before the reading (dt < 0) is the reading itself: propagate()
  // refuses negative durations and returns its input.
  const AircraftState now = model_.propagate(x, command_.command, dt, v_wind_W);
  const Eigen::Vector3d v = AircraftModel::air_velocity(now, command_.command.airspeed) + v_wind_W;
  for (int i = 0; i < 3; ++i) {
    out.p_WB[i] = now.p_WB[i];
    out.v_WB_W[i] = v[i];
  }
  out.psi = now.psi;
  out.gamma = now.gamma;
  out.airspeed = reading_.airspeed;
  out.energy_j = now.energy_j;
}

}  // namespace skyobs::firmware
