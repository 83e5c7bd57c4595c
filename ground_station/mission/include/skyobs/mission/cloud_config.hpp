// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

namespace skyobs::mission {

/// The utility weights of thesis 1.4.1.4.
enum class Scenario {
  kAll,            ///< U = 1/3 U_E + 1/3 U_I + 1/3 U_G
  kNoInformation,  ///< U = 1/2 U_E + 1/2 U_G
  kNoEnergy,       ///< U = 1/2 U_I + 1/2 U_G
};

/// "all", "no-info", "no-energy".
const char* to_string(Scenario scenario);
/// @throws std::invalid_argument naming the value and the accepted ones.
Scenario scenario_from_string(const std::string& name);

/// How the firmware makes its 1 Hz wind samples (firmware::WindEstimatorConfig::Mode).
enum class Sampling {
  kKalman,  ///< wind triangle of the simulated noisy sensors, fused by a Kalman filter
  kIdeal,   ///< the thesis' model: true wind + N(0, sample_noise^2) per component
};

/// Everything that defines a cloud mission (thesis 1.4.1), as read from
/// launch/missions/cloud.yaml. The defaults are the thesis' setup; every key of the file
/// is optional except `wind_field`.
struct CloudMissionConfig {
  std::string name = "cloud";          ///< `mission:`, for reports
  std::uint64_t seed = 1;              ///< `seed:`: headings, sensors, sample noise, optimisers
  double duration_s = 300.0;           ///< [s] `duration:`; the mission covers [0, duration]
  int num_uavs = 3;                    ///< `uavs:`, 1..16
  Scenario scenario = Scenario::kAll;  ///< `scenario:`

  // `box: {center: [x, y, z], size: [dx, dy, dz]}` [m] [ENU]: the goal box b of eq. 1.9.
  Eigen::Vector3d box_center = Eigen::Vector3d(0.0, 0.0, 1000.0);
  Eigen::Vector3d box_size = Eigen::Vector3d(400.0, 400.0, 20.0);

  // `start: {position: [x, y, z], headings: random | [psi_0, ...]}`: every UAV starts at
  // `position` [m]; headings [deg] from +x counter-clockwise, or drawn uniformly from the seed.
  Eigen::Vector3d start_position = Eigen::Vector3d(0.0, 0.0, 800.0);
  std::vector<double> headings_rad;  ///< empty: random

  // `planner: {...}` (thesis 1.4.1.3-1.4.1.4).
  double replan_period_s = 10.0;       ///< [s] `replan_period`: plans and GP models
  int horizon_slices = 20;             ///< [-] `horizon_slices`: m, Delta T = m dt
  double dt_s = 1.0;                   ///< [s] `dt`
  double airspeed = 15.0;              ///< [m/s] `airspeed`: V
  int random_samples = 200;            ///< [-] `random_samples`
  int spsa_iterations = 400;           ///< [-] `spsa_iterations`
  int max_conditioning_samples = 100;  ///< [-] `max_conditioning_samples` (GpInformationModel)

  // `mapper: {...}` (thesis 1.2.2, 1.4.1.3).
  double retention_h_tol = 0.1;  ///< [-] `retention_h_tol`
  /// [-] `max_samples`: the mapper keeps at most this many samples, the newest (0: no cap,
  /// the thesis' retention alone). A budget on the model step, which grows as n^3: a
  /// station that plans at wall time must answer within its plan lead.
  int max_samples = 0;
  double retention_min_age_s = 60.0;  ///< [s] `retention_min_age`
  int optimizer_restarts = 1;         ///< [-] `restarts`: online, after the warm start
  /// [-] `log_length_scale_bounds`: ln of l_x, l_y, l_z [m] and l_t [s] (thesis 1.4.1.3: [1, e^5])
  Eigen::Vector2d log_length_scale_bounds = Eigen::Vector2d(0.0, 5.0);
  /// [-] `log_sigma_bounds`: ln of sigma_f and sigma_n [m/s] (thesis: [e^-10, e^10])
  Eigen::Vector2d log_sigma_bounds = Eigen::Vector2d(-10.0, 10.0);

  // `sampling: {mode: kalman | ideal, noise: 0.25}`.
  Sampling sampling = Sampling::kKalman;
  double sample_noise = 0.25;  ///< [m/s] ideal mode's per-component noise

  /// The `wind_field:` section, the world's: sim::make_wind_field reads and checks it.
  YAML::Node wind_field;
  std::string base_dir;  ///< folder relative paths of `wind_field` are resolved against
  std::string source;    ///< the file (or text) it was read from, naming it in messages

  /// Checks every value. @throws std::invalid_argument "<where>: <key>: <value>, expected ...".
  void validate(const std::string& where) const;
};

/// Reads and validates a mission file. An unknown key, a malformed or out-of-range value
/// or a missing file is an error naming the file and the key.
/// @throws std::invalid_argument.
CloudMissionConfig load_cloud_mission_config(const std::string& path);
/// As load_cloud_mission_config, from YAML text; `where` names it in errors.
CloudMissionConfig cloud_mission_config_from_yaml(const std::string& text, const std::string& where,
                                                  const std::string& base_dir);

/// The config as a complete mission file (every key written), which load_cloud_mission_config
/// reads back to the same config: kept beside each mission's outputs (mission.yaml) so a
/// replay or a rerun uses exactly what made them. Relative NetCDF paths become absolute.
std::string to_yaml(const CloudMissionConfig& config);

}  // namespace skyobs::mission
