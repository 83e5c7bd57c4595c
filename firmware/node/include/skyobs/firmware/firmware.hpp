// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include <skyobs/actuator_command_t.hpp>
#include <skyobs/aircraft_sensors_t.hpp>
#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/firmware/trajectory_executor.hpp"
#include "skyobs/firmware/wind_estimator.hpp"

namespace skyobs::firmware {

/// Configuration of one UAV's firmware.
struct FirmwareConfig {
  int uav_id = 0;            ///< [-] index of the UAV in the fleet, 0-based
  AircraftParams aircraft;   ///< the Mako by default
  WindEstimatorConfig wind;  ///< Kalman mode by default
  ExecutorConfig executor;   ///< loiter on 50 m by default
};

/// Counters of what the firmware refused, for the mission report and tests.
struct FirmwareCounters {
  std::uint64_t sensors_accepted = 0;
  std::uint64_t sensors_rejected = 0;  ///< see WindEstimator::last_rejection()
  std::uint64_t plans_accepted = 0;
  std::uint64_t plans_refused = 0;    ///< see TrajectoryExecutor::last_report()
  std::uint64_t plans_wrong_uav = 0;  ///< plans addressed to another uav_id, ignored
};

/// The firmware of one UAV in the cloud mission (thesis 1.4.1.2-1.4.1.3), free of any
/// transport: each method is one event of its data flow (below, and docs/architecture.md),
/// and takes its time and inputs as arguments. firmware_node.hpp wires it to DSAAM flows.
///
///   sensors (0.1 s)  -> on_sensors()         wind estimator update, latest reading kept
///   plan (10 s)      -> on_plan()            executor: accept or refuse
///   actuators (0.1 s) <- fill_actuator_command()  executor's command in force
///   wind_sample (1 s) <- fill_wind_sample()   the estimate (ideal mode: plus noise)
///   state (1 s)       <- fill_state()        the latest reading propagated to the time asked
///
/// After construction nothing allocates and nothing throws: every event is noexcept, uses
/// fixed-size storage, and bad inputs are refused and counted.
class Firmware {
 public:
  /// @throws std::invalid_argument if any part of `config` is invalid.
  explicit Firmware(const FirmwareConfig& config);

  /// A sensor reading. Rejected readings (no fix, NaN, out of range, time not increasing)
  /// change nothing but the counters.
  void on_sensors(const aircraft_sensors_t& sensors) noexcept;

  /// A plan received at `now_utime` [us]. Plans for another uav_id are ignored and
  /// counted; others go to TrajectoryExecutor::submit(). Returns its verdict (kMalformed
  /// for a wrong uav_id too).
  PlanStatus on_plan(const control_plan_t& plan, std::int64_t now_utime) noexcept;

  /// The command in force at `utime` [us] (also remembered for fill_state()).
  void fill_actuator_command(std::int64_t utime, actuator_command_t& out) noexcept;

  /// The wind estimate at the time of the latest accepted reading. Before any reading:
  /// wind_W = NaN, wind_var = +inf, p_WB = NaN.
  void fill_wind_sample(std::int64_t utime, wind_sample_t& out) noexcept;

  /// The state at `utime` [us]: the latest accepted reading (GPS position, yaw as psi, -pitch
  /// as gamma, battery energy) propagated by the aircraft model under the last command, in
  /// the estimated wind. A prediction: DSAAM emits it before the readings of `utime` are
  /// consumed. Before any reading: NaN everywhere but utime, uav_id and command.
  void fill_state(std::int64_t utime, aircraft_state_t& out) noexcept;

  const FirmwareCounters& counters() const { return counters_; }
  const WindEstimator& wind_estimator() const { return estimator_; }
  const TrajectoryExecutor& executor() const { return executor_; }
  const AircraftModel& model() const { return model_; }
  int uav_id() const { return uav_id_; }

 private:
  void write_command(actuator_command_t& out) const noexcept;

  int uav_id_;
  AircraftModel model_;
  WindEstimator estimator_;
  TrajectoryExecutor executor_;
  Plan plan_buffer_;  // conversion of control_plan_t, kept here to spare the stack 1 kB
  bool has_reading_ = false;
  AirDataSample reading_;           // latest accepted reading
  double energy_j_ = 0.0;           // [J] its battery energy
  ExecutorCommand command_;         // last command sent (loiter before the first)
  std::int64_t command_utime_ = 0;  // [us] when it was sent
  FirmwareCounters counters_;
};

}  // namespace skyobs::firmware
