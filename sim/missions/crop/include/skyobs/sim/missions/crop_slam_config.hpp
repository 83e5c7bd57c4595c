// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "skyobs/config/yaml_section.hpp"
#include "skyobs/slam/monocular_slam.hpp"

namespace skyobs::mission {

/// The SLAM's settings for a crop mission: gs/slam's defaults, with `camera`, changed by
/// what the mission file's optional `slam:` section sets, so that an experiment (a loop
/// bound, the duplicate fusion, FAST's threshold) needs a YAML file rather than a build:
///
///     slam:
///       loop_closer: {max_correction_per_path: 0.003}
///       local_mapper: {fusion_neighbours: 20}
///
/// The keys are the fields of slam::SlamConfig and of its parts (orb, local_mapper,
/// loop_closer), with the same names; crop_slam_settings_json lists them. Their ranges are
/// those of the parts' validate().
/// @throws std::invalid_argument "<file>: slam.<section>.<key>: ..." on a malformed value,
///         "<file>: slam.<section>: ..." on one a validate() refuses.
slam::SlamConfig read_crop_slam_config(config::Section& slam_section,
                                       const slam::PinholeCamera& camera);

/// The settings the `slam:` section can change, with their values in `config`, nested as in
/// the section (report.json's `slam_settings`).
nlohmann::json crop_slam_settings_json(const slam::SlamConfig& config);

}  // namespace skyobs::mission
