// SPDX-License-Identifier: MIT
#include "skyobs/firmware/aircraft_params.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace skyobs::firmware {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void Require(bool ok, const char* field, double value, const std::string& expected) {
  if (!ok) {
    throw std::invalid_argument("AircraftParams." + std::string(field) + " = " + Num(value) +
                                ": expected " + expected);
  }
}

// Every field with its YAML key, so that reading, validation and errors share one list.
std::vector<std::pair<const char*, double AircraftParams::*>> Fields() {
  return {
      {"wing_span", &AircraftParams::wing_span},
      {"wing_area", &AircraftParams::wing_area},
      {"aspect_ratio", &AircraftParams::aspect_ratio},
      {"cruise_airspeed", &AircraftParams::cruise_airspeed},
      {"min_airspeed", &AircraftParams::min_airspeed},
      {"max_airspeed", &AircraftParams::max_airspeed},
      {"propulsion_efficiency", &AircraftParams::propulsion_efficiency},
      {"max_lift_coefficient", &AircraftParams::max_lift_coefficient},
      {"profile_drag_coefficient", &AircraftParams::profile_drag_coefficient},
      {"oswald_efficiency", &AircraftParams::oswald_efficiency},
      {"mass", &AircraftParams::mass},
      {"gravity", &AircraftParams::gravity},
      {"air_density", &AircraftParams::air_density},
      {"min_input_power", &AircraftParams::min_input_power},
      {"max_input_power", &AircraftParams::max_input_power},
      {"battery_energy", &AircraftParams::battery_energy},
  };
}

}  // namespace

void AircraftParams::Validate() const {
  for (const auto& [name, member] : Fields()) {
    Require(std::isfinite(this->*member), name, this->*member, "a finite number");
  }
  Require(wing_span > 0.0, "wing_span", wing_span, "> 0");
  Require(wing_area > 0.0, "wing_area", wing_area, "> 0");
  Require(aspect_ratio > 0.0, "aspect_ratio", aspect_ratio, "> 0");
  Require(max_lift_coefficient > 0.0, "max_lift_coefficient", max_lift_coefficient, "> 0");
  Require(mass > 0.0, "mass", mass, "> 0");
  Require(gravity > 0.0, "gravity", gravity, "> 0");
  Require(air_density > 0.0, "air_density", air_density, "> 0");
  Require(battery_energy > 0.0, "battery_energy", battery_energy, "> 0");
  Require(min_airspeed > 0.0, "min_airspeed", min_airspeed, "> 0");
  Require(profile_drag_coefficient >= 0.0, "profile_drag_coefficient", profile_drag_coefficient,
          ">= 0");
  Require(propulsion_efficiency > 0.0 && propulsion_efficiency <= 1.0, "propulsion_efficiency",
          propulsion_efficiency, "in (0, 1]");
  Require(oswald_efficiency > 0.0 && oswald_efficiency <= 1.0, "oswald_efficiency",
          oswald_efficiency, "in (0, 1]");
  Require(cruise_airspeed >= min_airspeed, "cruise_airspeed", cruise_airspeed,
          ">= min_airspeed = " + Num(min_airspeed));
  Require(max_airspeed >= cruise_airspeed, "max_airspeed", max_airspeed,
          ">= cruise_airspeed = " + Num(cruise_airspeed));
  Require(min_input_power >= 0.0, "min_input_power", min_input_power, ">= 0");
  Require(max_input_power >= min_input_power, "max_input_power", max_input_power,
          ">= min_input_power = " + Num(min_input_power));
  // n_max(V) = C_Lmax / C_L(V) grows with V; the pull-up of eq. 1.30 and the minimum turn
  // radius need n_max > 1, i.e. V above the stall speed, from V_min on.
  const double stall =
      std::sqrt(2.0 * mass * gravity / (air_density * wing_area * max_lift_coefficient));
  Require(min_airspeed > stall, "min_airspeed", min_airspeed,
          "> the stall speed sqrt(2 m g / (rho S C_Lmax)) = " + Num(stall) + " m/s");
}

AircraftParams AircraftParamsFromYaml(const YAML::Node& map, const std::string& where) {
  AircraftParams p;
  if (!map || map.IsNull()) return p;
  if (!map.IsMap()) throw std::invalid_argument(where + ": expected a map of aircraft constants");
  const auto fields = Fields();
  for (const auto& entry : map) {
    const std::string key = entry.first.as<std::string>();
    bool known = false;
    for (const auto& [name, member] : fields) {
      if (key != name) continue;
      known = true;
      try {
        p.*member = entry.second.as<double>();
      } catch (const YAML::Exception&) {
        throw std::invalid_argument(where + "." + key + ": expected a number, got '" +
                                    YAML::Dump(entry.second) + "'");
      }
    }
    if (!known) {
      std::string names;
      for (const auto& f : fields) names += std::string(names.empty() ? "" : ", ") + f.first;
      throw std::invalid_argument(where + ": unknown key '" + key + "' (known: " + names + ")");
    }
  }
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return p;
}

AircraftParams LoadAircraftParams(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("cannot load aircraft parameters from '" + path + "': " + e.what());
  }
  return AircraftParamsFromYaml(root["aircraft"], path + ": aircraft");
}

}  // namespace skyobs::firmware
