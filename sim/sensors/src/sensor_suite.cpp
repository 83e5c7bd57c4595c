// SPDX-License-Identifier: MIT
#include "skyobs/sim/sensors/sensor_suite.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include "skyobs/math/constants.hpp"

namespace skyobs::sim {
namespace {

using skyobs::math::kPi;

void check_sigma(const char* key, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(
        fmt::format("sensors.{}: {} is out of range, expected a finite number >= 0", key, value));
  }
}

void check_tau(const char* key, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(
        fmt::format("sensors.{}: {} is out of range, expected a finite number > 0", key, value));
  }
}

// Angle in (-pi, pi].
double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // in [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace

void validate(const SensorNoise& n) {
  check_sigma("gps.bias_sigma_horizontal", n.gps.bias_sigma_horizontal);
  check_sigma("gps.bias_sigma_vertical", n.gps.bias_sigma_vertical);
  check_tau("gps.bias_tau", n.gps.bias_tau);
  check_sigma("gps.position_sigma_horizontal", n.gps.position_sigma_horizontal);
  check_sigma("gps.position_sigma_vertical", n.gps.position_sigma_vertical);
  check_sigma("gps.velocity_sigma_horizontal", n.gps.velocity_sigma_horizontal);
  check_sigma("gps.velocity_sigma_vertical", n.gps.velocity_sigma_vertical);
  check_sigma("airspeed.scale_sigma", n.airspeed.scale_sigma);
  check_sigma("airspeed.sigma", n.airspeed.sigma);
  check_sigma("attitude.roll_pitch_bias_sigma", n.attitude.roll_pitch_bias_sigma);
  check_sigma("attitude.yaw_bias_sigma", n.attitude.yaw_bias_sigma);
  check_tau("attitude.bias_tau", n.attitude.bias_tau);
  check_sigma("attitude.roll_pitch_sigma", n.attitude.roll_pitch_sigma);
  check_sigma("attitude.yaw_sigma", n.attitude.yaw_sigma);
  check_sigma("battery.gain_sigma", n.battery.gain_sigma);
  check_sigma("battery.sigma", n.battery.sigma);
}

SensorSuite::SensorSuite(const SensorNoise& noise, std::uint64_t seed)
    : noise_((validate(noise), noise)),
      clock_("SensorSuite"),
      gps_rng_(derive_seed(seed, "gps")),
      airspeed_rng_(derive_seed(seed, "airspeed")),
      attitude_rng_(derive_seed(seed, "attitude")),
      battery_rng_(derive_seed(seed, "battery")),
      gps_bias_x_(noise.gps.bias_sigma_horizontal, noise.gps.bias_tau),
      gps_bias_y_(noise.gps.bias_sigma_horizontal, noise.gps.bias_tau),
      gps_bias_z_(noise.gps.bias_sigma_vertical, noise.gps.bias_tau),
      roll_bias_(noise.attitude.roll_pitch_bias_sigma, noise.attitude.bias_tau),
      pitch_bias_(noise.attitude.roll_pitch_bias_sigma, noise.attitude.bias_tau),
      yaw_bias_(noise.attitude.yaw_bias_sigma, noise.attitude.bias_tau) {
  airspeed_scale_ = noise_.airspeed.scale_sigma * airspeed_rng_.normal();
  battery_gain_ = noise_.battery.gain_sigma * battery_rng_.normal();
}

SensorReadings SensorSuite::measure(double t, const SensorTruth& truth) {
  clock_.advance(t);
  SensorReadings r;
  r.t = t;

  const GpsNoise& g = noise_.gps;
  const Eigen::Vector3d bias(gps_bias_x_.sample(t, gps_rng_), gps_bias_y_.sample(t, gps_rng_),
                             gps_bias_z_.sample(t, gps_rng_));
  const Eigen::Vector3d position_noise(g.position_sigma_horizontal * gps_rng_.normal(),
                                       g.position_sigma_horizontal * gps_rng_.normal(),
                                       g.position_sigma_vertical * gps_rng_.normal());
  const Eigen::Vector3d velocity_noise(g.velocity_sigma_horizontal * gps_rng_.normal(),
                                       g.velocity_sigma_horizontal * gps_rng_.normal(),
                                       g.velocity_sigma_vertical * gps_rng_.normal());
  r.gps_fix = true;
  r.p_WB = truth.p_WB + bias + position_noise;
  r.v_WB_W = truth.v_WB_W + velocity_noise;

  r.airspeed = std::max(0.0, truth.airspeed * (1.0 + airspeed_scale_) +
                                 noise_.airspeed.sigma * airspeed_rng_.normal());

  const AttitudeNoise& a = noise_.attitude;
  r.roll = wrap_angle(truth.roll + roll_bias_.sample(t, attitude_rng_) +
                      a.roll_pitch_sigma * attitude_rng_.normal());
  r.pitch = truth.pitch + pitch_bias_.sample(t, attitude_rng_) +
            a.roll_pitch_sigma * attitude_rng_.normal();
  r.yaw = wrap_angle(truth.yaw + yaw_bias_.sample(t, attitude_rng_) +
                     a.yaw_sigma * attitude_rng_.normal());

  if (battery_start_j_ < 0.0) battery_start_j_ = truth.energy_j;
  const double used = battery_start_j_ - truth.energy_j;
  r.energy_j = std::max(0.0, battery_start_j_ - (1.0 + battery_gain_) * used +
                                 noise_.battery.sigma * battery_rng_.normal());
  return r;
}

}  // namespace skyobs::sim
