// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/sim/wind/wind_field.hpp"

namespace YAML {
class Node;
}
namespace skyobs::config {
class Section;
}

namespace skyobs::sim {

/// The true wind of a mission, from the `wind_field:` section of its YAML file. The section
/// is either an analytic cumulus (keys of CumulusConfig) or a gridded field:
/// ```yaml
/// wind_field:
///   netcdf: les_cumulus.nc   # path, relative to the YAML file's folder unless absolute
/// ```
/// (`netcdf` admits no other key beside it.) The section's path must be "wind_field".
/// @param base_dir folder relative netcdf paths are resolved against.
/// @throws std::invalid_argument / std::runtime_error naming the file and key.
std::unique_ptr<WindField> make_wind_field(config::Section& wind_field,
                                           const std::string& base_dir);

/// make_wind_field on the node of a `wind_field:` section handed over by the mission file's
/// reader (config::Section::take); `where` names the file in messages.
std::unique_ptr<WindField> make_wind_field(const YAML::Node& section, const std::string& base_dir,
                                           const std::string& where);

/// Reads a wind-field file, whose only key is `wind_field:` (skyobs windfield --config,
/// sim/wind/config/cumulus_example.yaml), and builds its field (make_wind_field).
/// @throws std::invalid_argument "<path>: ..." if the file cannot be read or parsed, has no
///         `wind_field` section or another key, and whatever make_wind_field throws.
std::unique_ptr<WindField> load_wind_field(const std::string& yaml_path);

/// A point of space-time: (x, y, z) [m] ENU and t [s].
using SpaceTimePoint = Eigen::Vector4d;

/// The true wind at many points, for evaluation only (the mission report compares the GP
/// map with it; the flight software never sees it).
/// @return one (u, v, w) [m/s] ENU per point, in order.
/// @throws whatever field.wind() throws (a point outside a gridded field).
std::vector<Eigen::Vector3d> sample_wind(const WindField& field,
                                         const std::vector<SpaceTimePoint>& points);

}  // namespace skyobs::sim
