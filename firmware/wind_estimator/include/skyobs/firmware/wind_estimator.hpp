// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace skyobs::firmware {

/// One reading of the sensors the wind triangle needs (msgs/aircraft_sensors_t.lcm).
/// Attitude follows REP-103, R_WB = Rz(yaw) Ry(pitch) Rx(roll), B = FLU, W = ENU.
struct AirDataSample {
  std::int64_t utime = 0;                            ///< [us] sim time of the readings
  bool gps_fix = false;                              ///< p_WB, v_WB_W come from a 3D fix
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    ///< [m] [ENU] GPS position
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();  ///< [m/s] [ENU] GPS ground velocity
  double airspeed = 0.0;                             ///< [m/s] true airspeed (pitot)
  double roll = 0.0;                                 ///< [rad] > 0 right wing down
  double pitch = 0.0;                                ///< [rad] > 0 nose down
  double yaw = 0.0;                                  ///< [rad] from +x counter-clockwise
};

/// Configuration of WindEstimator. Defaults: the filter of the cloud mission.
struct WindEstimatorConfig {
  enum class Mode {
    /// Wind triangle per reading, fused by a Kalman filter on a random-walk wind.
    kKalman,
    /// The thesis' sampling model (1.4.1.3): each sample is the wind triangle of the last
    /// reading plus N(0, ideal_noise_std^2) per component. With noise-free simulated
    /// sensors the triangle is the true wind, so samples are truth + N(0, 0.25^2).
    kIdeal,
  };
  Mode mode = Mode::kKalman;

  // Sensor noise the filter assumes (1-sigma, white). sim/sensors should default to the same.
  double gps_velocity_std = 0.3;  ///< [m/s] per ENU axis
  double airspeed_std = 0.5;      ///< [m/s]
  double attitude_std = 0.03;     ///< [rad] per angle (pitch, yaw; roll does not enter)
  /// [m/s/sqrt(s)] random-walk intensity q of the wind state: P grows by q^2 dt per step.
  /// 0.7 makes the 1 Hz samples' error std about 0.25 m/s with the default sensor noise at
  /// 10 Hz, the thesis' sampling noise (1.4.1.3), while tracking a wind step within ~1 s.
  double wind_random_walk = 0.7;
  double ideal_noise_std = 0.25;  ///< [m/s] kIdeal: per-component sample noise (thesis 1.4.1.3)
  std::uint64_t seed = 0;         ///< kIdeal: seed of the sample noise

  // Plausibility limits: a reading outside them is rejected (and reported).
  double max_ground_speed = 60.0;  ///< [m/s] |v_WB_W|
  double min_airspeed = 3.0;       ///< [m/s] below: pitot unusable (stall, ground)
  double max_airspeed = 40.0;      ///< [m/s]
  double max_abs_roll = 1.2;       ///< [rad] about 69 deg
  double max_abs_pitch = 1.2;      ///< [rad]
  double max_position = 1e6;       ///< [m] |p_WB| per axis, far beyond any mission area

  /// @throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
};

/// Why a reading was rejected (or kAccepted).
enum class WindInputStatus {
  kAccepted,
  kNoGpsFix,           ///< gps_fix is false
  kNotFinite,          ///< a NaN or infinite field
  kOutOfRange,         ///< a field outside the plausibility limits
  kTimeNotIncreasing,  ///< utime <= the last accepted reading's
};

/// Outcome of WindEstimator::update(): the status and, if rejected, the field at fault.
struct WindInputResult {
  WindInputStatus status = WindInputStatus::kAccepted;
  const char* field = "";  ///< e.g. "airspeed"; static storage, empty when accepted
  bool accepted() const { return status == WindInputStatus::kAccepted; }
};

/// "accepted", "no GPS fix", "not finite", "out of range", "time not increasing".
const char* to_string(WindInputStatus status) noexcept;

/// A wind estimate, the content of msgs/wind_sample_t.lcm.
struct WindEstimate {
  bool valid = false;                                  ///< false before the first reading
  std::int64_t utime = 0;                              ///< [us] time of the reading it uses
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();      ///< [m] [ENU] where it applies
  Eigen::Vector3d wind_W = Eigen::Vector3d::Zero();    ///< [m/s] [ENU] wind (u, v, w)
  Eigen::Vector3d wind_var = Eigen::Vector3d::Zero();  ///< [m^2/s^2] variance per component
};

/// On-board wind estimation from GPS, pitot and attitude (thesis 1.4.1.3 samples the wind
/// on board; [Condomines 2015] estimates it this way on the Paparazzi autopilot).
///
/// Wind triangle: with no angle of attack or sideslip in the Mako model (firmware/aircraft),
/// the air-relative velocity is along body x, so the wind is
///   w = v_WB_W - V x_B,   x_B = R_WB e_x = (cos p cos y, cos p sin y, -sin p)
/// (REP-103 pitch p > 0 nose down). Its noise, linearised,
///   R_w = s_v^2 I + s_V^2 x_B x_B^T + s_a^2 (J_y J_y^T + J_p J_p^T),  J_* = V dx_B/d*.
/// Kalman filter on the random walk w' = q n(t): predict P += q^2 dt I, update with
/// H = I, Joseph form. Fixed-size Eigen, no allocation, nothing throws after construction.
class WindEstimator {
 public:
  /// @throws std::invalid_argument if `config` fails validate().
  explicit WindEstimator(const WindEstimatorConfig& config);

  /// Fuses one reading. A rejected reading leaves the estimator untouched.
  WindInputResult update(const AirDataSample& sample) noexcept;

  /// The estimate to publish now (1 Hz). kKalman: the filter state and diag(P). kIdeal: the
  /// last triangle plus a fresh noise draw, variance ideal_noise_std^2. invalid (valid =
  /// false) before the first accepted reading.
  WindEstimate sample() noexcept;

  /// The filter's current estimate (kKalman) or the last triangle (kIdeal), no noise drawn.
  const WindEstimate& current() const { return current_; }
  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t rejected() const { return rejected_; }
  /// The last rejection (status kAccepted if none yet).
  const WindInputResult& last_rejection() const { return last_rejection_; }

  /// [m/s] [ENU] the wind triangle w = v_WB_W - V x_B of one reading.
  static Eigen::Vector3d wind_triangle(const AirDataSample& sample) noexcept;
  /// [m^2/s^2] covariance R_w of wind_triangle() under the configured sensor noise.
  Eigen::Matrix3d triangle_covariance(const AirDataSample& sample) const noexcept;

 private:
  WindInputResult check(const AirDataSample& sample) const noexcept;
  double gaussian() noexcept;  // N(0, 1) by Box-Muller on rng_: the same on every platform

  WindEstimatorConfig config_;
  WindEstimate current_;
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();  // P
  std::mt19937_64 rng_;
  double spare_gaussian_ = 0.0;
  bool has_spare_ = false;
  std::uint64_t accepted_ = 0;
  std::uint64_t rejected_ = 0;
  WindInputResult last_rejection_;
};

}  // namespace skyobs::firmware
