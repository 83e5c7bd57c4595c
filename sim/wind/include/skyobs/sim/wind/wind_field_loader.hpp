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

namespace skyobs::sim {

/// The true wind of a mission, from the `wind_field:` section of its YAML file. The section
/// is either an analytic cumulus (keys of CumulusConfig) or a gridded field:
/// ```yaml
/// wind_field:
///   netcdf: les_cumulus.nc   # path, relative to the YAML file's folder unless absolute
/// ```
/// (`netcdf` admits no other key beside it.)
/// @param base_dir folder relative netcdf paths are resolved against.
/// @param where prefix of error messages (the YAML file name).
/// @throws std::invalid_argument / std::runtime_error naming the file and key.
std::unique_ptr<WindField> make_wind_field(const YAML::Node& section, const std::string& base_dir,
                                           const std::string& where);

/// Reads a YAML file and builds its `wind_field:` section (make_wind_field).
/// @throws std::invalid_argument "<path>: ..." if the file cannot be read or parsed or has no
///         `wind_field` section, and whatever make_wind_field throws.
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
