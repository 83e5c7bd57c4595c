// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/wind_field_loader.hpp"

#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "skyobs/config/yaml_section.hpp"
#include "skyobs/sim/wind/cumulus_config.hpp"
#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"

namespace skyobs::sim {

std::unique_ptr<WindField> make_wind_field(config::Section& wind_field,
                                           const std::string& base_dir) {
  if (wind_field.has("netcdf")) {
    std::string path;
    wind_field.read("netcdf", path);
    // A gridded field takes no other parameter: a stray key is refused before the file is read.
    wind_field.finish();
    if (path.empty()) {
      throw wind_field.error("netcdf", "expected the path of a NetCDF file, got ''");
    }
    if (path[0] != '/' && !base_dir.empty()) path = base_dir + "/" + path;
    try {
      return std::make_unique<GriddedWindField>(load_netcdf_wind_field(path));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(wind_field.where("netcdf") + ": " + e.what());
    }
  }
  const CumulusConfig config = read_cumulus_config(wind_field);
  try {
    return std::make_unique<CumulusWindField>(config);
  } catch (const std::invalid_argument& e) {  // keys that agree one by one but not together
    throw std::invalid_argument(wind_field.file() + ": " + e.what());
  }
}

std::unique_ptr<WindField> make_wind_field(const YAML::Node& section, const std::string& base_dir,
                                           const std::string& where) {
  return config::read_node(section, where, "wind_field", [&](config::Section& wind_field) {
    return make_wind_field(wind_field, base_dir);
  });
}

std::unique_ptr<WindField> load_wind_field(const std::string& yaml_path) {
  const std::size_t slash = yaml_path.rfind('/');
  const std::string base_dir = slash == std::string::npos ? "." : yaml_path.substr(0, slash);
  return config::read_file(yaml_path, [&](config::Section& top) {
    if (!top.has("wind_field")) {
      throw top.missing("wind_field", "the analytic cumulus's keys, or netcdf: FILE");
    }
    config::Section wind_field = top.section("wind_field");
    return make_wind_field(wind_field, base_dir);
  });
}

std::vector<Eigen::Vector3d> sample_wind(const WindField& field,
                                         const std::vector<SpaceTimePoint>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const SpaceTimePoint& p : points) out.push_back(field.wind(p.head<3>(), p[3]));
  return out;
}

}  // namespace skyobs::sim
