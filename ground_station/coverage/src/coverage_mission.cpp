// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_mission.hpp"

#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "skyobs/config/yaml_key.hpp"

namespace skyobs::coverage {
using config::kDeg;
using config::read_key;

CoverageMission load_coverage_mission(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("mission '" + path + "': " + e.what());
  }
  const std::string where = "mission '" + path + "'";
  CoverageMission m;
  read_key(root, "mission", m.name, where);
  if (!root["area"] || !root["area"].IsSequence()) {
    throw std::runtime_error(where + ": 'area' must be a list of [x, y] vertices in metres");
  }
  for (std::size_t i = 0; i < root["area"].size(); ++i) {
    std::vector<double> xy;
    try {
      xy = root["area"][i].as<std::vector<double>>();
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(where + ": area[" + std::to_string(i) + "]: " + e.what());
    }
    if (xy.size() != 2) {
      throw std::runtime_error(where + ": area[" + std::to_string(i) + "] has " +
                               std::to_string(xy.size()) + " numbers, expected [x, y]");
    }
    m.area.emplace_back(xy[0], xy[1]);
  }
  if (const YAML::Node c = root["coverage"]) {
    read_key(c, "altitude", m.coverage.altitude, where + " coverage");
    read_key(c, "airspeed", m.airspeed, where + " coverage");
    read_key(c, "overlap", m.coverage.overlap, where + " coverage");
    read_key(c, "turn_radius", m.coverage.turn_radius, where + " coverage");
    if (c["sweep_angle_deg"]) {
      double deg = 0.0;
      read_key(c, "sweep_angle_deg", deg, where + " coverage");
      m.coverage.sweep_angle = deg * kDeg;
    }
  }
  if (const YAML::Node cam = root["camera"]) {
    read_key(cam, "width", m.coverage.width_px, where + " camera");
    read_key(cam, "height", m.coverage.height_px, where + " camera");
    double hfov_deg = m.coverage.hfov / kDeg;
    read_key(cam, "hfov_deg", hfov_deg, where + " camera");
    m.coverage.hfov = hfov_deg * kDeg;
  }
  try {
    m.coverage.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  if (!(m.airspeed > 0.0)) throw std::runtime_error(where + ": coverage airspeed must be > 0 m/s");
  return m;
}

}  // namespace skyobs::coverage
