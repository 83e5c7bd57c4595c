// SPDX-License-Identifier: MIT
#pragma once

#include <limits>
#include <string>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_params.hpp"

namespace skyobs::firmware {

/// Turn radius of straight flight: the R -> infinity limit (msgs/actuator_command_t.lcm).
inline constexpr double kStraight = std::numeric_limits<double>::infinity();

/// The controls of the Mako model (thesis 1.4.1.2, appendix 1.B), constant over a slice.
struct AircraftCommand {
  /// [m] signed turn radius R: > 0 turns left (counter-clockwise seen from above, psi
  /// increasing), < 0 turns right, +-inf flies straight. 0 and NaN are invalid.
  double turn_radius = kStraight;
  double p_in = 0.0;       ///< [W] battery input power P_in
  double airspeed = 15.0;  ///< [m/s] true airspeed V, held constant
};

/// State of the aircraft model (thesis appendix 1.B). Heading and flight-path angle are
/// those of the air-relative velocity v_air_W = V (cos g cos psi, cos g sin psi, sin g).
struct AircraftState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  ///< [m] [ENU] position
  double psi = 0.0;       ///< [rad] heading from +x (east) counter-clockwise, in (-pi, pi]
  double gamma = 0.0;     ///< [rad] flight-path angle, > 0 climbing
  double energy_j = 0.0;  ///< [J] battery energy J; a ledger, it is not floored at 0
};

/// Which limits a command broke and how it was changed (see AircraftModel::clamp).
struct CommandReport {
  bool invalid = false;              ///< a NaN field or R = 0, replaced (see clamp)
  bool airspeed_clamped = false;     ///< V outside [V_min, V_max]
  bool turn_radius_clamped = false;  ///< |R| < R_min(V): set to R_min with R's sign
  bool p_in_clamped = false;         ///< P_in outside [P_min, P_max]
  bool climb_clamped = false;        ///< |V_climb| > V: sin(gamma_target) held at +-1
  bool duration_invalid = false;     ///< propagate() got a negative or non-finite duration

  /// True if anything was changed or refused.
  bool any() const {
    return invalid || airspeed_clamped || turn_radius_clamped || p_in_clamped || climb_clamped ||
           duration_invalid;
  }
  /// The flags that are set, e.g. "turn_radius_clamped p_in_clamped", or "" (allocates:
  /// for logs and command-line tools, not for the control loop).
  std::string to_string() const;
};

/// Steady-flight figures of a command (thesis eqs. 1.16-1.23, 1.26-1.28).
struct FlightPerformance {
  double bank_angle = 0.0;        ///< [rad] |phi| = atan(V^2 / (g |R|)), >= 0
  double load_factor = 1.0;       ///< [-] n = 1 / cos(phi) (eq. 1.17)
  double lift_coefficient = 0.0;  ///< [-] C_L of level flight, 2 W / (rho V^2 S) (eq. 1.26)
  double max_load_factor = 0.0;   ///< [-] n_max = C_Lmax / C_L (eq. 1.27)
  double drag_coefficient = 0.0;  ///< [-] C_D = C_D0 + k (n C_L)^2, k = 1/(pi AR e) (eq. 1.19)
  double drag = 0.0;              ///< [N] D = 1/2 rho V^2 S C_D (eq. 1.20 with rho restored)
  double aero_power = 0.0;        ///< [W] P_aero = D V (eq. 1.21)
  double climb_rate = 0.0;        ///< [m/s] V_climb = (eta_p P_in - P_aero) / W (eq. 1.23)
  double gamma_target = 0.0;      ///< [rad] asin(V_climb / V) (eq. 1.28), in [-pi/2, pi/2]
};

/// Attitude the model implies, in the convention of msgs/aircraft_sensors_t.lcm:
/// R_WB = Rz(yaw) Ry(pitch) Rx(roll), B = FLU, W = ENU (REP-103). The model has no angle of
/// attack or sideslip, so body x is along the air-relative velocity.
struct Attitude {
  double roll = 0.0;   ///< [rad] > 0 right wing down: -sign(R) |phi| (a left turn banks left)
  double pitch = 0.0;  ///< [rad] > 0 nose down: -gamma
  double yaw = 0.0;    ///< [rad] psi
};

/// The Mako motor-glider model of thesis appendix 1.A, propagated in closed form
/// (appendix 1.B): at constant airspeed V, turn radius R and input power P_in, the aircraft
/// pulls up or down at the maximum load factor to the flight-path angle whose climb rate
/// balances the power (eqs. 1.23, 1.28-1.33), then climbs steadily, turning at
/// psi_dot = V cos(gamma) / R (eq. 1.37) along the circle of eq. 1.41. Two corrections to
/// the thesis, both tested against a numerical integration of the same ODE:
///  - eq. 1.20 drops the air density: D = 1/2 rho V^2 S C_D;
///  - eq. 1.39 is dimensionally wrong; integrating eq. 1.37 over the pull phase gives
///    Delta_psi = (u R_pull / R) (sin gamma(t_p) - sin gamma(0)) + (V / R) cos(gamma_t) (t - t_p).
///
/// Ground motion is air motion plus a constant wind. Every propagation method is noexcept
/// and allocation-free (firmware step path); a command is first clamped to the limits
/// (clamp), and what was changed is reported.
///
/// Propagation composes: propagate(propagate(x, u, a), u, b) equals
/// propagate(x, u, a + b) to rounding, so the simulator may step at any rate.
///
/// @code
///   AircraftModel model(AircraftParams::mako());
///   AircraftState x;  x.energy_j = model.params().battery_energy;
///   AircraftCommand u{/*turn_radius=*/50.0, /*p_in=*/40.0, /*airspeed=*/15.0};
///   CommandReport report;
///   x = model.propagate(x, u, /*duration=*/1.0, Eigen::Vector3d(2, 0, 0), &report);
/// @endcode
class AircraftModel {
 public:
  /// @throws std::invalid_argument if `params` fails AircraftParams::validate().
  explicit AircraftModel(const AircraftParams& params);

  const AircraftParams& params() const { return params_; }
  /// [N] W = m g.
  double weight() const { return weight_; }

  /// [-] C_L = 2 W / (rho V^2 S) at airspeed V (eq. 1.26).
  double lift_coefficient(double airspeed) const noexcept;
  /// [-] n_max = C_Lmax / C_L (eq. 1.27).
  double max_load_factor(double airspeed) const noexcept;
  /// [m] smallest |R| at airspeed V: the turn whose load factor is n_max,
  /// V^2 / (g sqrt(n_max^2 - 1)).
  double min_turn_radius(double airspeed) const noexcept;
  /// [W] the P_in of level flight (V_climb = 0) for this airspeed and turn radius,
  /// P_aero / eta_p; may lie outside [P_min, P_max].
  double level_flight_power(double airspeed, double turn_radius) const noexcept;

  /// The command brought within the limits, in this order: a NaN airspeed becomes
  /// V_cruise, then V is clamped to [V_min, V_max]; a NaN or zero R becomes straight, then
  /// |R| is raised to min_turn_radius(V) keeping R's sign; a NaN P_in becomes the level-flight
  /// power, then P_in is clamped to [P_min, P_max]. NaN and R = 0 set `invalid`.
  AircraftCommand clamp(const AircraftCommand& command,
                        CommandReport* report = nullptr) const noexcept;
  /// True if clamp() would leave the command unchanged.
  bool within_limits(const AircraftCommand& command) const noexcept;

  /// Steady-flight figures of `command` (clamped first; `report` says how).
  FlightPerformance performance(const AircraftCommand& command,
                                CommandReport* report = nullptr) const noexcept;

  /// [s] duration of the pull-up or pull-down from flight-path angle `gamma0` to the
  /// target of `command` (eq. 1.32's Delta_gamma / gamma_dot); 0 if already there.
  double pull_duration(double gamma0, const AircraftCommand& command) const noexcept;

  /// The state after flying `command` (clamped first) for `duration` seconds from
  /// `state`, in wind `v_wind_W` [m/s] [ENU] (constant over the duration). Closed form,
  /// exact for the model. psi is wrapped to (-pi, pi]. A negative or non-finite duration
  /// returns `state` unchanged and sets report->duration_invalid.
  AircraftState propagate(const AircraftState& state, const AircraftCommand& command,
                          double duration,
                          const Eigen::Vector3d& v_wind_W = Eigen::Vector3d::Zero(),
                          CommandReport* report = nullptr) const noexcept;

  /// [m/s] [ENU] air-relative velocity V (cos g cos psi, cos g sin psi, sin g) of `state`
  /// at `airspeed`. Add the wind for the ground velocity v_WB_W.
  static Eigen::Vector3d air_velocity(const AircraftState& state, double airspeed) noexcept;

  /// The attitude of `state` flying `command` (clamped first): see Attitude.
  Attitude attitude_of(const AircraftState& state, const AircraftCommand& command) const noexcept;

 private:
  AircraftParams params_;
  double weight_;          // [N] W = m g
  double induced_factor_;  // [-] k = 1 / (pi AR e), eq. 1.19
};

/// `angle` wrapped to (-pi, pi] by std::remainder (dubins.hpp's wrap_angle takes std::fmod;
/// the two may differ in the last bit).
double wrap_heading(double angle) noexcept;

}  // namespace skyobs::firmware
