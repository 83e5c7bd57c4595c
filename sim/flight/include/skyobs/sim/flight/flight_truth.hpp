// SPDX-License-Identifier: MIT
#pragma once

#include <memory>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/sim/sensors/sensor_suite.hpp"
#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::sim {

/// The true state of one aircraft at one time.
struct FlightTruthSample {
  double t = 0.0;                                    ///< [s] sim time
  firmware::AircraftState state;                     ///< position, heading, flight path, energy
  firmware::AircraftCommand command;                 ///< command in force (clamped)
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();  ///< [m/s] [ENU] ground velocity = air + wind
  Eigen::Vector3d wind_W = Eigen::Vector3d::Zero();  ///< [m/s] [ENU] true wind at p_WB
  firmware::Attitude attitude;                       ///< [rad] REP-103, as the model implies it
};

/// Truth dynamics of one UAV (thesis 1.4.1.3: "the wind ground truth influences the UAV
/// actual motions"): the Mako model (firmware/aircraft, appendices 1.A-1.B) flown through
/// the true wind field. Ground motion = air motion + wind, so a vertical wind lifts or sinks
/// the aircraft at unchanged power.
///
/// Between two commands the flight is integrated in substeps h <= max_substep: the air-
/// relative motion over each substep is the model's closed form (exact, and it composes),
/// and the wind over the substep is taken at the substep's midpoint,
///   p_mid = propagate(x, u, h/2, wind(p, t)).p,   x <- propagate(x, u, h, wind(p_mid, t + h/2)),
/// a second-order (midpoint) scheme for the wind's variation along the path; exact for a
/// uniform wind.
///
/// Throws whatever the wind field throws (e.g. the aircraft left a gridded field's domain).
class FlightTruth {
 public:
  /// @param wind the true wind; shared so that several aircraft fly in the same field.
  /// @param initial state at t0 [s]; command the command in force at t0.
  /// @param max_substep [s] > 0, integration substep (default 0.01 s: ten per 0.1 s command).
  /// @throws std::invalid_argument if wind is null, max_substep <= 0 or t0 not finite.
  FlightTruth(const firmware::AircraftModel& model, std::shared_ptr<const WindField> wind,
              const firmware::AircraftState& initial, const firmware::AircraftCommand& command,
              double t0, double max_substep = 0.01);

  /// Flies `command` from the current time to t_end [s] and returns the truth at t_end.
  /// @throws std::invalid_argument if t_end is not after the current time.
  const FlightTruthSample& advance_to(double t_end, const firmware::AircraftCommand& command);

  /// The truth at the current time.
  const FlightTruthSample& truth() const { return truth_; }

  /// What the sensors see of the current truth (sim/sensors).
  SensorTruth sensor_truth() const;

 private:
  void refresh(const firmware::AircraftCommand& command);

  firmware::AircraftModel model_;
  std::shared_ptr<const WindField> wind_;
  double max_substep_;
  FlightTruthSample truth_;
};

}  // namespace skyobs::sim
