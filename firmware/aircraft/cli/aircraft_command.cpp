// SPDX-License-Identifier: MIT
// `skyobs aircraft`: prints the closed-form trajectory of the Mako model under one constant
// command as CSV t,x,y,z,psi,gamma,energy_j, to check the model from outside.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/firmware/aircraft_params.hpp"

namespace {

using skyobs::firmware::AircraftCommand;
using skyobs::firmware::AircraftModel;
using skyobs::firmware::AircraftParams;
using skyobs::firmware::AircraftState;
using skyobs::firmware::CommandReport;

// A number, or inf / +inf / -inf / straight for straight flight.
double parse_radius(const std::string& text) {
  if (text == "straight") return skyobs::firmware::kStraight;
  char* end = nullptr;
  const double r = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || std::isnan(r) || r == 0.0) {
    throw std::invalid_argument("--radius '" + text +
                                "': expected a non-zero number of metres, or inf");
  }
  return r;
}

Eigen::Vector3d parse_wind(const std::string& text) {
  Eigen::Vector3d w;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &w.x(), &w.y(), &w.z(), &tail) != 3 ||
      !w.allFinite()) {
    throw std::invalid_argument("--wind '" + text + "': expected WX,WY,WZ in m/s, e.g. 2,0,0.5");
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Closed-form trajectory of the Mako model (thesis appendix 1.B) under one "
      "command, as CSV t,x,y,z,psi,gamma,energy_j from the origin with a full battery"};
  double power = 0.0, duration = 0.0, dt = 0.0, gamma0 = 0.0, psi0 = 0.0;
  std::string radius_text, wind_text = "0,0,0", config;
  double airspeed = std::nan("");
  app.add_option("--power", power, "[W] battery input power P_in")->required();
  app.add_option("--radius", radius_text,
                 "[m] signed turn radius, > 0 left (counter-clockwise); inf for straight")
      ->required();
  app.add_option("--duration", duration, "[s] duration")->required()->check(CLI::NonNegativeNumber);
  app.add_option("--dt", dt, "[s] output period")->required()->check(CLI::PositiveNumber);
  app.add_option("--gamma0", gamma0, "[rad] initial flight-path angle");
  app.add_option("--psi0", psi0, "[rad] initial heading, from +x counter-clockwise");
  app.add_option("--wind", wind_text, "[m/s] constant wind WX,WY,WZ (ENU)");
  app.add_option("--airspeed", airspeed, "[m/s] airspeed V (default: cruise airspeed)");
  app.add_option("--config", config,
                 "aircraft file, its one key `aircraft:` overriding the Mako's constants");
  CLI11_PARSE(app, argc, argv);

  try {
    const AircraftParams params =
        config.empty() ? AircraftParams::mako() : skyobs::firmware::load_aircraft_params(config);
    const AircraftModel model(params);
    AircraftCommand command;
    command.turn_radius = parse_radius(radius_text);
    command.p_in = power;
    command.airspeed = std::isnan(airspeed) ? params.cruise_airspeed : airspeed;
    const Eigen::Vector3d wind = parse_wind(wind_text);

    CommandReport report;
    const AircraftCommand applied = model.clamp(command, &report);
    model.performance(applied, &report);  // adds climb_clamped
    if (report.any()) {
      std::cerr << "skyobs aircraft: command outside the limits (" << report.to_string()
                << "); flying R = " << applied.turn_radius << " m, P_in = " << applied.p_in
                << " W, V = " << applied.airspeed << " m/s\n";
    }

    AircraftState start;
    start.psi = skyobs::firmware::wrap_heading(psi0);
    start.gamma = gamma0;
    start.energy_j = params.battery_energy;
    std::cout << "t,x,y,z,psi,gamma,energy_j\n";
    // Every row from the start state: closed form, no accumulated stepping error.
    const auto print = [&](double t) {
      const AircraftState s = model.propagate(start, applied, t, wind);
      std::cout << fmt::format("{:.6f},{:.6f},{:.6f},{:.6f},{:.9f},{:.9f},{:.3f}\n", t, s.p_WB.x(),
                               s.p_WB.y(), s.p_WB.z(), s.psi, s.gamma, s.energy_j);
    };
    const long steps = static_cast<long>(std::floor(duration / dt * (1.0 + 1e-12)));
    for (long k = 0; k <= steps; ++k) print(static_cast<double>(k) * dt);
    if (duration - static_cast<double>(steps) * dt > 1e-9 * dt) print(duration);
  } catch (const std::exception& e) {
    std::cerr << "skyobs aircraft: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
