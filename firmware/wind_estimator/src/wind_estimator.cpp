// SPDX-License-Identifier: MIT
#include "skyobs/firmware/wind_estimator.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/LU>
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using skyobs::math::kPi;

void require(bool ok, const char* field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream os;
  os.precision(17);
  os << "WindEstimatorConfig." << field << " = " << value << ": expected " << expected;
  throw std::invalid_argument(os.str());
}

WindInputResult reject(WindInputStatus status, const char* field) {
  WindInputResult r;
  r.status = status;
  r.field = field;
  return r;
}

// Body x axis in ENU: R_WB e_x with R_WB = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d body_x(double pitch, double yaw) {
  return Eigen::Vector3d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                         -std::sin(pitch));
}

}  // namespace

const char* to_string(WindInputStatus status) noexcept {
  switch (status) {
    case WindInputStatus::kAccepted:
      return "accepted";
    case WindInputStatus::kNoGpsFix:
      return "no GPS fix";
    case WindInputStatus::kNotFinite:
      return "not finite";
    case WindInputStatus::kOutOfRange:
      return "out of range";
    case WindInputStatus::kTimeNotIncreasing:
      return "time not increasing";
  }
  return "unknown";
}

void WindEstimatorConfig::validate() const {
  require(std::isfinite(gps_velocity_std) && gps_velocity_std >= 0, "gps_velocity_std",
          gps_velocity_std, "a finite number >= 0");
  require(std::isfinite(airspeed_std) && airspeed_std >= 0, "airspeed_std", airspeed_std,
          "a finite number >= 0");
  require(std::isfinite(attitude_std) && attitude_std >= 0, "attitude_std", attitude_std,
          "a finite number >= 0");
  require(std::isfinite(wind_random_walk) && wind_random_walk > 0, "wind_random_walk",
          wind_random_walk, "a finite number > 0 (the filter would stop listening)");
  require(std::isfinite(ideal_noise_std) && ideal_noise_std >= 0, "ideal_noise_std",
          ideal_noise_std, "a finite number >= 0");
  require(
      mode == Mode::kIdeal || gps_velocity_std > 0 || airspeed_std > 0 || attitude_std > 0,
      "gps_velocity_std", gps_velocity_std,
      "some sensor noise > 0 in Kalman mode (a noise-free triangle needs no filter: use kIdeal)");
  require(std::isfinite(max_ground_speed) && max_ground_speed > 0, "max_ground_speed",
          max_ground_speed, "a finite number > 0");
  require(std::isfinite(min_airspeed) && min_airspeed >= 0, "min_airspeed", min_airspeed,
          "a finite number >= 0");
  require(std::isfinite(max_airspeed) && max_airspeed > min_airspeed, "max_airspeed", max_airspeed,
          "finite and > min_airspeed");
  require(max_abs_roll > 0 && max_abs_roll <= kPi, "max_abs_roll", max_abs_roll, "in (0, pi]");
  require(max_abs_pitch > 0 && max_abs_pitch < kPi / 2, "max_abs_pitch", max_abs_pitch,
          "in (0, pi/2)");
  require(std::isfinite(max_position) && max_position > 0, "max_position", max_position,
          "a finite number > 0");
}

WindEstimator::WindEstimator(const WindEstimatorConfig& config)
    : config_(config), rng_(config.seed) {
  config_.validate();
}

Eigen::Vector3d WindEstimator::wind_triangle(const AirDataSample& s) noexcept {
  return s.v_WB_W - s.airspeed * body_x(s.pitch, s.yaw);
}

Eigen::Matrix3d WindEstimator::triangle_covariance(const AirDataSample& s) const noexcept {
  const Eigen::Vector3d x = body_x(s.pitch, s.yaw);
  const double v = s.airspeed;
  const Eigen::Vector3d j_yaw = v * Eigen::Vector3d(-std::cos(s.pitch) * std::sin(s.yaw),
                                                    std::cos(s.pitch) * std::cos(s.yaw), 0.0);
  const Eigen::Vector3d j_pitch =
      v * Eigen::Vector3d(-std::sin(s.pitch) * std::cos(s.yaw),
                          -std::sin(s.pitch) * std::sin(s.yaw), -std::cos(s.pitch));
  const double sv2 = config_.gps_velocity_std * config_.gps_velocity_std;
  const double sa2 = config_.airspeed_std * config_.airspeed_std;
  const double st2 = config_.attitude_std * config_.attitude_std;
  return sv2 * Eigen::Matrix3d::Identity() + sa2 * x * x.transpose() +
         st2 * (j_yaw * j_yaw.transpose() + j_pitch * j_pitch.transpose());
}

WindInputResult WindEstimator::check(const AirDataSample& s) const noexcept {
  if (!s.gps_fix) return reject(WindInputStatus::kNoGpsFix, "gps_fix");
  if (!s.p_WB.allFinite()) return reject(WindInputStatus::kNotFinite, "p_WB");
  if (!s.v_WB_W.allFinite()) return reject(WindInputStatus::kNotFinite, "v_WB_W");
  if (!std::isfinite(s.airspeed)) return reject(WindInputStatus::kNotFinite, "airspeed");
  if (!std::isfinite(s.roll)) return reject(WindInputStatus::kNotFinite, "roll");
  if (!std::isfinite(s.pitch)) return reject(WindInputStatus::kNotFinite, "pitch");
  if (!std::isfinite(s.yaw)) return reject(WindInputStatus::kNotFinite, "yaw");
  if (s.p_WB.cwiseAbs().maxCoeff() > config_.max_position)
    return reject(WindInputStatus::kOutOfRange, "p_WB");
  if (s.v_WB_W.norm() > config_.max_ground_speed)
    return reject(WindInputStatus::kOutOfRange, "v_WB_W");
  if (s.airspeed < config_.min_airspeed || s.airspeed > config_.max_airspeed)
    return reject(WindInputStatus::kOutOfRange, "airspeed");
  if (std::abs(s.roll) > config_.max_abs_roll) return reject(WindInputStatus::kOutOfRange, "roll");
  if (std::abs(s.pitch) > config_.max_abs_pitch)
    return reject(WindInputStatus::kOutOfRange, "pitch");
  if (current_.valid && s.utime <= current_.utime)
    return reject(WindInputStatus::kTimeNotIncreasing, "utime");
  return WindInputResult{};
}

WindInputResult WindEstimator::update(const AirDataSample& s) noexcept {
  const WindInputResult verdict = check(s);
  if (!verdict.accepted()) {
    ++rejected_;
    last_rejection_ = verdict;
    return verdict;
  }
  ++accepted_;
  const Eigen::Vector3d z = wind_triangle(s);
  if (config_.mode == WindEstimatorConfig::Mode::kIdeal || !current_.valid) {
    // First reading (or ideal mode): the triangle itself, with its own covariance.
    current_.wind_W = z;
    covariance_ = triangle_covariance(s);
  } else {
    const double dt = 1e-6 * static_cast<double>(s.utime - current_.utime);
    const double q = config_.wind_random_walk;
    const Eigen::Matrix3d p_prior = covariance_ + q * q * dt * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d r = triangle_covariance(s);
    const Eigen::Matrix3d k = p_prior * (p_prior + r).inverse();
    const Eigen::Matrix3d i_k = Eigen::Matrix3d::Identity() - k;
    current_.wind_W += k * (z - current_.wind_W);
    covariance_ = i_k * p_prior * i_k.transpose() + k * r * k.transpose();  // Joseph form
    covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  }
  current_.valid = true;
  current_.utime = s.utime;
  current_.p_WB = s.p_WB;
  current_.wind_var = covariance_.diagonal();
  return verdict;
}

double WindEstimator::gaussian() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_gaussian_;
  }
  // Two uniforms in (0, 1] and [0, 1) from the top 53 bits of mt19937_64, whose output is
  // fixed by the standard (std::normal_distribution's algorithm is not).
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  spare_gaussian_ = radius * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return radius * std::cos(2.0 * kPi * u2);
}

WindEstimate WindEstimator::sample() noexcept {
  WindEstimate out = current_;
  if (!out.valid || config_.mode == WindEstimatorConfig::Mode::kKalman) return out;
  const double s = config_.ideal_noise_std;
  for (int i = 0; i < 3; ++i) out.wind_W[i] += s * gaussian();
  out.wind_var.setConstant(s * s);
  return out;
}

}  // namespace skyobs::firmware
