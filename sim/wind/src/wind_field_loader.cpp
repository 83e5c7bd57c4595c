// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/wind_field_loader.hpp"

#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "skyobs/sim/wind/cumulus_config.hpp"
#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"

namespace skyobs::sim {

std::unique_ptr<WindField> make_wind_field(const YAML::Node& section, const std::string& base_dir,
                                           const std::string& where) {
  if (section.IsMap() && section["netcdf"]) {
    for (const auto& kv : section) {
      const std::string key = kv.first.as<std::string>();
      if (key != "netcdf") {
        throw std::invalid_argument(fmt::format(
            "{}: wind_field.{}: unknown key beside wind_field.netcdf (a gridded field takes "
            "no other parameter)",
            where, key));
      }
    }
    const YAML::Node file = section["netcdf"];
    if (!file.IsScalar() || file.Scalar().empty()) {
      throw std::invalid_argument(
          fmt::format("{}: wind_field.netcdf: expected the path of a NetCDF file", where));
    }
    std::string path = file.Scalar();
    if (path[0] != '/' && !base_dir.empty()) path = base_dir + "/" + path;
    return std::make_unique<GriddedWindField>(load_netcdf_wind_field(path));
  }
  return std::make_unique<CumulusWindField>(cumulus_config_from_yaml(section, where));
}

std::unique_ptr<WindField> load_wind_field(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument(fmt::format("{}: cannot read the file", yaml_path));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(fmt::format("{}: not valid YAML: {}", yaml_path, e.what()));
  }
  if (!root.IsMap() || !root["wind_field"]) {
    throw std::invalid_argument(fmt::format("{}: missing key 'wind_field'", yaml_path));
  }
  const std::size_t slash = yaml_path.rfind('/');
  const std::string base_dir = slash == std::string::npos ? "." : yaml_path.substr(0, slash);
  return make_wind_field(root["wind_field"], base_dir, yaml_path);
}

std::vector<Eigen::Vector3d> sample_wind(const WindField& field,
                                         const std::vector<SpaceTimePoint>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const SpaceTimePoint& p : points) out.push_back(field.wind(p.head<3>(), p[3]));
  return out;
}

}  // namespace skyobs::sim
