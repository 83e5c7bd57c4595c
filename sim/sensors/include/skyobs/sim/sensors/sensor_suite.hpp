// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "skyobs/sim/random/rng.hpp"
#include "skyobs/sim/sensors/gauss_markov.hpp"

namespace skyobs::sim {

/// What the sensors observe: the true state of one aircraft (from sim/flight).
/// Attitude as in msgs/aircraft_sensors_t.lcm: R_WB = Rz(yaw) Ry(pitch) Rx(roll), FLU->ENU.
struct SensorTruth {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    ///< [m] [ENU] position
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();  ///< [m/s] [ENU] ground velocity
  double airspeed = 0.0;                             ///< [m/s] true airspeed
  double roll = 0.0;                                 ///< [rad]
  double pitch = 0.0;                                ///< [rad] > 0 nose down (REP-103)
  double yaw = 0.0;                                  ///< [rad] from +x counter-clockwise
  double energy_j = 0.0;                             ///< [J] battery energy remaining
};

/// What the sensors report, noise included (the fields of msgs/aircraft_sensors_t.lcm).
struct SensorReadings {
  double t = 0.0;                                    ///< [s] sim time of the readings
  bool gps_fix = true;                               ///< [-] a 3D fix (always, for now)
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    ///< [m] [ENU] GPS position
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();  ///< [m/s] [ENU] GPS ground velocity
  double airspeed = 0.0;                             ///< [m/s] pitot airspeed, >= 0
  double roll = 0.0;                                 ///< [rad]
  double pitch = 0.0;                                ///< [rad]
  double yaw = 0.0;                                  ///< [rad] in (-pi, pi]
  double energy_j = 0.0;                             ///< [J] battery energy estimate, >= 0
};

/// GPS position and velocity: position = truth + Gauss-Markov bias (the slow wander of a
/// single-frequency receiver, multipath and ionosphere) + white noise; velocity = truth +
/// white noise (Doppler velocity has no significant bias). Defaults: a u-blox M8-class
/// receiver, 2.5 m CEP horizontally.
struct GpsNoise {
  double bias_sigma_horizontal = 1.5;       ///< [m] per horizontal axis, stationary std of the bias
  double bias_sigma_vertical = 3.0;         ///< [m]
  double bias_tau = 300.0;                  ///< [s] bias correlation time
  double position_sigma_horizontal = 0.3;   ///< [m] white noise per horizontal axis
  double position_sigma_vertical = 0.5;     ///< [m]
  double velocity_sigma_horizontal = 0.05;  ///< [m/s] white noise per horizontal axis
  double velocity_sigma_vertical = 0.1;     ///< [m/s]
};

/// Pitot airspeed: truth * (1 + scale error) + white noise, clamped at 0. The scale error
/// (calibration, installation) is drawn once per aircraft.
struct AirspeedNoise {
  double scale_sigma = 0.02;  ///< [-] std of the constant scale-factor error
  double sigma = 0.3;         ///< [m/s] white noise
};

/// Attitude from the autopilot's AHRS: each angle = truth + Gauss-Markov bias + white noise.
struct AttitudeNoise {
  double roll_pitch_bias_sigma = 0.0087;  ///< [rad] (0.5 deg) stationary std of the bias
  double yaw_bias_sigma = 0.035;          ///< [rad] (2 deg) magnetometer heading error
  double bias_tau = 60.0;                 ///< [s] bias correlation time
  double roll_pitch_sigma = 0.0035;       ///< [rad] (0.2 deg) white noise
  double yaw_sigma = 0.0087;              ///< [rad] (0.5 deg) white noise
};

/// Battery energy from a coulomb counter: the energy used since the first reading carries
/// a constant gain error (current-sensor calibration), plus white noise; clamped at 0.
///   reading = E0 - (1 + gain) (E0 - E) + n,  E0 = truth at the first reading.
struct BatteryNoise {
  double gain_sigma = 0.01;  ///< [-] std of the constant gain error of the energy used
  double sigma = 20.0;       ///< [J] white noise
};

/// All noise parameters (defaults as documented on each struct).
struct SensorNoise {
  GpsNoise gps;
  AirspeedNoise airspeed;
  AttitudeNoise attitude;
  BatteryNoise battery;
};

/// Checks every parameter: all >= 0, the correlation times > 0, everything finite.
/// @throws std::invalid_argument naming the parameter (e.g. "sensors.gps.bias_tau").
void validate(const SensorNoise& noise);

/// The seeded sensors of one aircraft: GPS, airspeed, attitude and battery, sampled
/// together (every 0.1 s on the sensors flow). Each sensor draws from its own stream,
/// derived from the seed and its name, so disabling one does not change the others.
class SensorSuite {
 public:
  /// @param seed e.g. derive_seed(mission_seed, "sim/flight[0]/sensors").
  /// @throws std::invalid_argument if the noise parameters are invalid (validate()).
  SensorSuite(const SensorNoise& noise, std::uint64_t seed);

  /// Readings at time t [s] of the given truth.
  /// @throws std::invalid_argument if t is not after the previous call's t.
  SensorReadings measure(double t, const SensorTruth& truth);

  /// The constant errors drawn at construction (for tests and logs).
  double airspeed_scale_error() const { return airspeed_scale_; }
  double battery_gain_error() const { return battery_gain_; }

 private:
  SensorNoise noise_;
  SampleClock clock_;
  Rng gps_rng_, airspeed_rng_, attitude_rng_, battery_rng_;
  GaussMarkov gps_bias_x_, gps_bias_y_, gps_bias_z_;
  GaussMarkov roll_bias_, pitch_bias_, yaw_bias_;
  double airspeed_scale_ = 0.0;
  double battery_gain_ = 0.0;
  double battery_start_j_ = -1.0;  // E0, set at the first reading
};

}  // namespace skyobs::sim
