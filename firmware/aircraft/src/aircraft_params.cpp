// SPDX-License-Identifier: MIT
#include "skyobs/firmware/aircraft_params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "skyobs/config/yaml_section.hpp"

namespace skyobs::firmware {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void require(bool ok, const char* field, double value, const std::string& expected) {
  if (!ok) {
    throw std::invalid_argument("AircraftParams." + std::string(field) + " = " + num(value) +
                                ": expected " + expected);
  }
}

// Every field with its YAML key and the range it must lie in on its own, so that reading,
// validation and errors share one list. The ranges between fields are validate()'s.
struct Field {
  const char* name;
  double AircraftParams::*member;
  config::Limits limits;
};

std::vector<Field> fields() {
  using config::at_least;
  using config::finite;
  using config::in_open_closed;
  using config::positive;
  return {
      {"wing_span", &AircraftParams::wing_span, positive()},
      {"wing_area", &AircraftParams::wing_area, positive()},
      {"aspect_ratio", &AircraftParams::aspect_ratio, positive()},
      {"cruise_airspeed", &AircraftParams::cruise_airspeed, finite()},
      {"min_airspeed", &AircraftParams::min_airspeed, positive()},
      {"max_airspeed", &AircraftParams::max_airspeed, finite()},
      {"propulsion_efficiency", &AircraftParams::propulsion_efficiency, in_open_closed(0.0, 1.0)},
      {"max_lift_coefficient", &AircraftParams::max_lift_coefficient, positive()},
      {"profile_drag_coefficient", &AircraftParams::profile_drag_coefficient, at_least(0.0)},
      {"oswald_efficiency", &AircraftParams::oswald_efficiency, in_open_closed(0.0, 1.0)},
      {"mass", &AircraftParams::mass, positive()},
      {"gravity", &AircraftParams::gravity, positive()},
      {"air_density", &AircraftParams::air_density, positive()},
      {"min_input_power", &AircraftParams::min_input_power, at_least(0.0)},
      {"max_input_power", &AircraftParams::max_input_power, finite()},
      {"battery_energy", &AircraftParams::battery_energy, positive()},
  };
}

}  // namespace

void AircraftParams::validate() const {
  const std::vector<Field> all = fields();
  for (const Field& f : all) {
    require(std::isfinite(this->*f.member), f.name, this->*f.member, "a finite number");
  }
  for (const Field& f : all) {
    require(f.limits.contains(this->*f.member), f.name, this->*f.member, f.limits.text());
  }
  require(cruise_airspeed >= min_airspeed, "cruise_airspeed", cruise_airspeed,
          ">= min_airspeed = " + num(min_airspeed));
  require(max_airspeed >= cruise_airspeed, "max_airspeed", max_airspeed,
          ">= cruise_airspeed = " + num(cruise_airspeed));
  require(max_input_power >= min_input_power, "max_input_power", max_input_power,
          ">= min_input_power = " + num(min_input_power));
  // n_max(V) = C_Lmax / C_L(V) grows with V; the pull-up of eq. 1.30 and the minimum turn
  // radius need n_max > 1, i.e. V above the stall speed, from V_min on.
  const double stall =
      std::sqrt(2.0 * mass * gravity / (air_density * wing_area * max_lift_coefficient));
  require(min_airspeed > stall, "min_airspeed", min_airspeed,
          "> the stall speed sqrt(2 m g / (rho S C_Lmax)) = " + num(stall) + " m/s");
}

AircraftParams read_aircraft_params(config::Section& aircraft) {
  AircraftParams p;
  for (const Field& f : fields()) aircraft.read(f.name, p.*f.member, f.limits);
  aircraft.finish();  // a typo first: it may be why the values disagree
  aircraft.validate([&] { p.validate(); });
  return p;
}

AircraftParams load_aircraft_params(const std::string& path) {
  return config::read_file(path, [](config::Section& top) {
    config::Section aircraft = top.section("aircraft");
    return read_aircraft_params(aircraft);
  });
}

}  // namespace skyobs::firmware
