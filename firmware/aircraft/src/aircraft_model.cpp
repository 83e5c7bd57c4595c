// SPDX-License-Identifier: MIT
#include "skyobs/firmware/aircraft_model.hpp"

#include <algorithm>
#include <cmath>
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using skyobs::math::kPi;

// sin(x) / x, accurate near 0 where the quotient would lose digits.
double sinc(double x) noexcept {
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;  // next term x^4/120 < 1e-18
  return std::sin(x) / x;
}

// The pull phase of eqs. 1.28-1.32 from flight-path angle gamma0 towards gamma_target.
struct Pull {
  double u = 0.0;           // [-] +1 pull-up, -1 pull-down, 0 none (eq. 1.29)
  double gamma_rate = 0.0;  // [rad/s] gamma_dot = u V / R_pull (eqs. 1.30-1.31)
  double duration = 0.0;    // [s] Delta_gamma / gamma_dot (eq. 1.32)
};

Pull pull_towards(double gamma0, double gamma_target, double airspeed, double max_load_factor,
                  double gravity) noexcept {
  Pull pull;
  const double delta = gamma_target - gamma0;  // eq. 1.28
  if (delta == 0.0) return pull;
  pull.u = delta > 0.0 ? 1.0 : -1.0;
  // R_pull = V^2 / (g (n_max - u)) and gamma_dot = u V / R_pull = u g (n_max - u) / V.
  // n_max > 1 (AircraftParams::validate), so the pull-up rate is positive.
  pull.gamma_rate = pull.u * gravity * (max_load_factor - pull.u) / airspeed;
  pull.duration = delta / pull.gamma_rate;
  return pull;
}

}  // namespace

double wrap_heading(double angle) noexcept {
  double a = std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

std::string CommandReport::to_string() const {
  std::string s;
  auto add = [&s](bool flag, const char* name) {
    if (!flag) return;
    if (!s.empty()) s += ' ';
    s += name;
  };
  add(invalid, "invalid");
  add(airspeed_clamped, "airspeed_clamped");
  add(turn_radius_clamped, "turn_radius_clamped");
  add(p_in_clamped, "p_in_clamped");
  add(climb_clamped, "climb_clamped");
  add(duration_invalid, "duration_invalid");
  return s;
}

AircraftModel::AircraftModel(const AircraftParams& params) : params_(params) {
  params_.validate();
  weight_ = params_.mass * params_.gravity;
  induced_factor_ = 1.0 / (kPi * params_.aspect_ratio * params_.oswald_efficiency);
}

double AircraftModel::lift_coefficient(double airspeed) const noexcept {
  return 2.0 * weight_ / (params_.air_density * airspeed * airspeed * params_.wing_area);
}

double AircraftModel::max_load_factor(double airspeed) const noexcept {
  return params_.max_lift_coefficient / lift_coefficient(airspeed);
}

double AircraftModel::min_turn_radius(double airspeed) const noexcept {
  // n = 1/cos(phi) and tan(phi) = V^2 / (g R), so tan(phi) = sqrt(n^2 - 1).
  const double n_max = max_load_factor(airspeed);
  return airspeed * airspeed / (params_.gravity * std::sqrt(n_max * n_max - 1.0));
}

double AircraftModel::level_flight_power(double airspeed, double turn_radius) const noexcept {
  AircraftCommand level;
  level.airspeed = airspeed;
  level.turn_radius = turn_radius;
  level.p_in = 0.0;
  return performance(level).aero_power / params_.propulsion_efficiency;
}

AircraftCommand AircraftModel::clamp(const AircraftCommand& command,
                                     CommandReport* report) const noexcept {
  CommandReport r;
  AircraftCommand c = command;
  if (std::isnan(c.airspeed)) {
    c.airspeed = params_.cruise_airspeed;
    r.invalid = true;
  } else if (c.airspeed < params_.min_airspeed || c.airspeed > params_.max_airspeed) {
    c.airspeed = std::clamp(c.airspeed, params_.min_airspeed, params_.max_airspeed);
    r.airspeed_clamped = true;
  }
  if (std::isnan(c.turn_radius) || c.turn_radius == 0.0) {
    c.turn_radius = kStraight;
    r.invalid = true;
  } else {
    const double r_min = min_turn_radius(c.airspeed);
    if (std::abs(c.turn_radius) < r_min) {
      c.turn_radius = std::copysign(r_min, c.turn_radius);
      r.turn_radius_clamped = true;
    }
  }
  if (std::isnan(c.p_in)) {
    c.p_in = std::clamp(level_flight_power(c.airspeed, c.turn_radius), params_.min_input_power,
                        params_.max_input_power);
    r.invalid = true;
  } else if (c.p_in < params_.min_input_power || c.p_in > params_.max_input_power) {
    c.p_in = std::clamp(c.p_in, params_.min_input_power, params_.max_input_power);
    r.p_in_clamped = true;
  }
  if (report) {
    report->invalid |= r.invalid;
    report->airspeed_clamped |= r.airspeed_clamped;
    report->turn_radius_clamped |= r.turn_radius_clamped;
    report->p_in_clamped |= r.p_in_clamped;
  }
  return c;
}

bool AircraftModel::within_limits(const AircraftCommand& command) const noexcept {
  CommandReport r;
  clamp(command, &r);
  return !r.any();
}

FlightPerformance AircraftModel::performance(const AircraftCommand& command,
                                             CommandReport* report) const noexcept {
  const AircraftCommand c = clamp(command, report);
  const double v = c.airspeed;
  const double g = params_.gravity;
  FlightPerformance f;
  // Bank and load factor of the steady turn (eqs. 1.16-1.17): tan(phi) = V^2 / (g |R|),
  // n = 1 / cos(phi) = sqrt(1 + tan^2(phi)); R = +-inf gives phi = 0, n = 1.
  const double tan_phi = v * v / (g * std::abs(c.turn_radius));
  f.bank_angle = std::atan(tan_phi);
  f.load_factor = std::sqrt(1.0 + tan_phi * tan_phi);
  f.lift_coefficient = lift_coefficient(v);
  f.max_load_factor = params_.max_lift_coefficient / f.lift_coefficient;
  const double n_cl = f.load_factor * f.lift_coefficient;
  f.drag_coefficient = params_.profile_drag_coefficient + induced_factor_ * n_cl * n_cl;
  // Thesis eq. 1.20 prints D = 1/2 V^2 S C_D: the dynamic pressure needs rho (the lift of
  // eq. 1.18 has it), or D is off by a factor rho and is not a force.
  f.drag = 0.5 * params_.air_density * v * v * params_.wing_area * f.drag_coefficient;
  f.aero_power = f.drag * v;
  f.climb_rate = (params_.propulsion_efficiency * c.p_in - f.aero_power) / weight_;
  double sin_gamma = f.climb_rate / v;
  if (std::abs(sin_gamma) > 1.0) {
    sin_gamma = std::copysign(1.0, sin_gamma);
    if (report) report->climb_clamped = true;
  }
  f.gamma_target = std::asin(sin_gamma);
  return f;
}

double AircraftModel::pull_duration(double gamma0, const AircraftCommand& command) const noexcept {
  const AircraftCommand c = clamp(command);
  const FlightPerformance f = performance(c);
  return pull_towards(gamma0, f.gamma_target, c.airspeed, f.max_load_factor, params_.gravity)
      .duration;
}

AircraftState AircraftModel::propagate(const AircraftState& state, const AircraftCommand& command,
                                       double duration, const Eigen::Vector3d& v_wind_W,
                                       CommandReport* report) const noexcept {
  if (!std::isfinite(duration) || duration < 0.0) {
    if (report) report->duration_invalid = true;
    return state;
  }
  const AircraftCommand c = clamp(command, report);
  const FlightPerformance f = performance(c, report);
  const double v = c.airspeed;
  const Pull pull =
      pull_towards(state.gamma, f.gamma_target, v, f.max_load_factor, params_.gravity);

  // Pull phase (eqs. 1.32-1.34), tau = Delta_t_pull(t). Over it gamma is linear in time, so
  //   dz = int V sin(gamma) = (V / gamma_dot) (cos g0 - cos g1) = V tau sin(g_mid) sinc(dg/2)
  //   ds = int V cos(gamma) = (V / gamma_dot) (sin g1 - sin g0) = V tau cos(g_mid) sinc(dg/2)
  // with dg = g1 - g0 and g_mid = (g0 + g1) / 2. V / gamma_dot = u R_pull, so dz is eq. 1.34;
  // the sinc form stays accurate when dg is small. ds is the horizontal path length.
  const double tau = std::min(duration, pull.duration);
  const double gamma1 = tau == pull.duration ? f.gamma_target : state.gamma + pull.gamma_rate * tau;
  const double dgamma = gamma1 - state.gamma;
  const double gamma_mid = 0.5 * (state.gamma + gamma1);
  const double pull_factor = v * tau * sinc(0.5 * dgamma);
  double dz = pull_factor * std::sin(gamma_mid);
  double ds = pull_factor * std::cos(gamma_mid);

  // Steady phase at gamma_target (eq. 1.35).
  const double steady = duration - tau;
  dz += v * std::sin(gamma1) * steady;
  ds += v * std::cos(gamma1) * steady;

  // Heading: psi_dot = V cos(gamma) / R (eq. 1.37) integrates to Delta_psi = ds / R over
  // both phases. Thesis eq. 1.39 as printed, (V/R)(sin g(t_p) - sin g0) + gamma (t - t_p),
  // adds 1/s to rad; the first term needs V / gamma_dot = u R_pull in place of V, the second
  // V cos(gamma_t) / R in place of gamma. R = +-inf gives Delta_psi = 0.
  const double dpsi = ds / c.turn_radius;
  // Eq. 1.41, x = x0 + R (sin psi1 - sin psi0), y = y0 + R (cos psi0 - cos psi1), written as
  // the chord 2 R sin(dpsi/2) = ds sinc(dpsi/2) along psi0 + dpsi/2: exact, and it tends to
  // the straight line ds (cos psi0, sin psi0) as R -> infinity instead of cancelling.
  const double chord = ds * sinc(0.5 * dpsi);
  const double chord_heading = state.psi + 0.5 * dpsi;

  AircraftState next;
  next.p_WB = state.p_WB + v_wind_W * duration;
  next.p_WB.x() += chord * std::cos(chord_heading);
  next.p_WB.y() += chord * std::sin(chord_heading);
  next.p_WB.z() += dz;
  next.psi = wrap_heading(state.psi + dpsi);
  next.gamma = gamma1;
  next.energy_j = state.energy_j - c.p_in * duration;  // eq. 1.42
  return next;
}

Eigen::Vector3d AircraftModel::air_velocity(const AircraftState& state, double airspeed) noexcept {
  const double horizontal = airspeed * std::cos(state.gamma);
  return Eigen::Vector3d(horizontal * std::cos(state.psi), horizontal * std::sin(state.psi),
                         airspeed * std::sin(state.gamma));
}

Attitude AircraftModel::attitude_of(const AircraftState& state,
                                    const AircraftCommand& command) const noexcept {
  const FlightPerformance f = performance(command);
  const AircraftCommand c = clamp(command);
  Attitude a;
  // A left turn (R > 0) lowers the left wing: roll < 0 in REP-103 (roll > 0 right wing down).
  a.roll = c.turn_radius > 0.0 ? -f.bank_angle : f.bank_angle;
  a.pitch = -state.gamma;
  a.yaw = state.psi;
  return a;
}

}  // namespace skyobs::firmware
