// SPDX-License-Identifier: MIT
#include "skyobs/sim/gusts/gust_config.hpp"

#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "skyobs/config/yaml_key.hpp"

namespace skyobs::sim::gusts {

VonKarmanParams load_gust_params(const std::string& mission_path, double altitude) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(mission_path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("mission '" + mission_path + "': " + e.what());
  }
  const YAML::Node g = root["gusts"];
  const std::string where = "mission '" + mission_path + "' gusts";
  if (!g) return VonKarmanParams::low_altitude(altitude, 0.0);
  if (g["w20"]) {
    double w20 = 0.0;
    config::read_key(g, "w20", w20, where);
    return VonKarmanParams::low_altitude(altitude, w20);
  }
  std::vector<double> sigma, length;
  config::read_key(g, "sigma", sigma, where);
  config::read_key(g, "length", length, where);
  if (sigma.size() != 3 || length.size() != 3) {
    throw std::runtime_error(where + ": expected w20, or sigma and length with 3 values (u, v, w)");
  }
  VonKarmanParams p;
  for (int c = 0; c < 3; ++c) {
    p.sigma[c] = sigma[c];
    p.length[c] = length[c];
  }
  p.validate();
  return p;
}

}  // namespace skyobs::sim::gusts
