// SPDX-License-Identifier: MIT
#include "skyobs/sim/flight/flight_truth.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace skyobs::sim {

FlightTruth::FlightTruth(const firmware::AircraftModel& model,
                         std::shared_ptr<const WindField> wind,
                         const firmware::AircraftState& initial,
                         const firmware::AircraftCommand& command, double t0, double max_substep)
    : model_(model), wind_(std::move(wind)), max_substep_(max_substep) {
  if (!wind_) throw std::invalid_argument("FlightTruth: wind field is null");
  if (!std::isfinite(max_substep) || max_substep <= 0.0) {
    throw std::invalid_argument(
        fmt::format("FlightTruth: max_substep {} s, expected a finite number > 0", max_substep));
  }
  if (!std::isfinite(t0)) throw std::invalid_argument("FlightTruth: t0 is not finite");
  truth_.t = t0;
  truth_.state = initial;
  refresh(command);
}

const FlightTruthSample& FlightTruth::advance_to(double t_end,
                                                 const firmware::AircraftCommand& command) {
  if (!std::isfinite(t_end) || !(t_end > truth_.t)) {
    throw std::invalid_argument(fmt::format(
        "FlightTruth: advance_to({} s) is not after the current time {} s", t_end, truth_.t));
  }
  const double span = t_end - truth_.t;
  const auto steps = static_cast<long>(std::ceil(span / max_substep_ - 1e-9));
  const long n = steps < 1 ? 1 : steps;
  const double t_start = truth_.t;
  firmware::AircraftState x = truth_.state;
  for (long i = 0; i < n; ++i) {
    // Substep boundaries from the start time, so rounding does not accumulate.
    const double ta = t_start + span * static_cast<double>(i) / static_cast<double>(n);
    const double tb = i + 1 == n ? t_end : t_start + span * static_cast<double>(i + 1) / n;
    const double h = tb - ta;
    const Eigen::Vector3d w0 = wind_->wind(x.p_WB, ta);
    const Eigen::Vector3d p_mid = model_.propagate(x, command, 0.5 * h, w0).p_WB;
    x = model_.propagate(x, command, h, wind_->wind(p_mid, ta + 0.5 * h));
  }
  truth_.t = t_end;
  truth_.state = x;
  refresh(command);
  return truth_;
}

void FlightTruth::refresh(const firmware::AircraftCommand& command) {
  truth_.command = model_.clamp(command);
  truth_.wind_W = wind_->wind(truth_.state.p_WB, truth_.t);
  truth_.v_WB_W =
      firmware::AircraftModel::air_velocity(truth_.state, truth_.command.airspeed) + truth_.wind_W;
  truth_.attitude = model_.attitude_of(truth_.state, truth_.command);
}

SensorTruth FlightTruth::sensor_truth() const {
  SensorTruth s;
  s.p_WB = truth_.state.p_WB;
  s.v_WB_W = truth_.v_WB_W;
  s.airspeed = truth_.command.airspeed;
  s.roll = truth_.attitude.roll;
  s.pitch = truth_.attitude.pitch;
  s.yaw = truth_.attitude.yaw;
  s.energy_j = truth_.state.energy_j;
  return s;
}

}  // namespace skyobs::sim
