// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include <skyobs/actuator_command_t.hpp>
#include <skyobs/aircraft_sensors_t.hpp>
#include <skyobs/aircraft_state_t.hpp>

#include "skyobs/firmware/aircraft_params.hpp"
#include "skyobs/sim/flight/flight_truth.hpp"
#include "skyobs/sim/sensors/sensor_suite.hpp"
#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::sim {

/// Configuration of the simulated flight of one UAV.
struct FlightSimConfig {
  int uav_id = 0;                     ///< [-] index of the UAV in the fleet, 0-based
  std::uint64_t mission_seed = 0;     ///< sensors draw from derive_seed(seed, "flight<i>/sensors")
  firmware::AircraftParams aircraft;  ///< the Mako by default
  SensorNoise sensors;                ///< documented defaults (sensor_suite.hpp)
  Eigen::Vector3d p_WB0 = Eigen::Vector3d(0.0, 0.0, 800.0);  ///< [m] [ENU] start position
  double psi0 = 0.0;                                         ///< [rad] start heading
  double max_substep = 0.01;  ///< [s] truth integration substep (FlightTruth)
};

/// The simulated flight of one UAV, free of any transport: truth dynamics (FlightTruth) in
/// the true wind, and seeded sensors (SensorSuite). Each method is one event of the data
/// flow of docs/architecture.md; flight_sim_node.hpp wires them to DSAAM flows.
///
///   actuators (0.1 s)  -> on_actuators()   fly the old command up to its time, then switch
///   sensors (0.1 s)    <- fill_sensors()   truth flown up to the time asked, then measured
///   truth              <- fill_truth()     the true state, for the recorder and the report
///
/// Commands are piecewise constant, each from its own utime: the truth between two events
/// is always flown with the command in force, whatever the periods of the flows.
/// The aircraft starts at p_WB0, heading psi0, level, with a full battery, flying straight at
/// cruise airspeed and level-flight power until the first command.
class FlightSim {
 public:
  /// @throws std::invalid_argument if the config is invalid or wind is null.
  FlightSim(const FlightSimConfig& config, std::shared_ptr<const WindField> wind);

  /// A command from the firmware, applying from `msg.utime` [us].
  /// @throws std::invalid_argument if msg.uav_id is not this UAV's or msg.utime is before
  ///         the current truth time (the flows are wired wrongly).
  void on_actuators(const actuator_command_t& msg);

  /// The sensor readings at `utime` [us] (noise included).
  /// @throws std::invalid_argument if utime is before the current truth time.
  void fill_sensors(std::int64_t utime, aircraft_sensors_t& out);

  /// The true state at `utime` [us], in the shape of the firmware's state estimate.
  void fill_truth(std::int64_t utime, aircraft_state_t& out);

  const FlightTruth& truth() const { return truth_; }
  /// Commands the aircraft model had to clamp or replace (R = 0, NaN, out of limits).
  std::uint64_t commands_clamped() const { return commands_clamped_; }
  int uav_id() const { return config_.uav_id; }

 private:
  void advance(std::int64_t utime);

  FlightSimConfig config_;
  firmware::AircraftModel model_;
  FlightTruth truth_;
  SensorSuite sensors_;
  firmware::AircraftCommand command_;  // in force
  actuator_command_t command_msg_{};   // as received, echoed in the truth
  std::int64_t utime_ = 0;             // [us] time of the truth
  std::uint64_t commands_clamped_ = 0;
};

}  // namespace skyobs::sim
