// SPDX-License-Identifier: MIT
#pragma once

#include <string>

namespace skyobs::config {
class Section;
}

namespace skyobs::firmware {

/// Constants of the aircraft model of thesis appendix 1.A. The defaults are the Mako of
/// thesis table 1.1, plus the constants the thesis uses but does not tabulate (marked
/// "assumption" below). All values SI.
struct AircraftParams {
  // Thesis table 1.1.
  double wing_span = 1.288;                  ///< [m] B_ref (informative: the model uses AR and S)
  double wing_area = 0.27;                   ///< [m^2] S_ref
  double aspect_ratio = 6.14;                ///< [-] AR
  double cruise_airspeed = 15.0;             ///< [m/s] V_cruise (thesis 1.4.1.4 flies at 15 m/s)
  double min_airspeed = 12.0;                ///< [m/s] V_min
  double max_airspeed = 25.0;                ///< [m/s] V_max
  double propulsion_efficiency = 0.45;       ///< [-] eta_p, P_prop = eta_p P_in (eq. 1.23)
  double max_lift_coefficient = 0.4;         ///< [-] C_Lmax
  double profile_drag_coefficient = 0.0233;  ///< [-] C_D0
  double oswald_efficiency = 0.93;           ///< [-] e
  double mass = 0.9;                         ///< [kg] m
  // Environment.
  double gravity = 9.81;       ///< [m/s^2] g
  double air_density = 1.225;  ///< [kg/m^3] rho, ISA sea level; constant in flight (thesis 1.A)
  // Assumptions: the thesis bounds P_in and sizes the battery without giving numbers.
  double min_input_power = 0.0;  ///< [W] lowest P_in: motor off (gliding)
  /// [W] highest P_in. Assumption: 100 W gives a 3.4 m/s climb at cruise, a mild climb
  /// consistent with the thesis' "not overly dynamic" trajectories (1.4.1.2).
  double max_input_power = 100.0;
  /// [J] full battery J(0). Assumption: a 3S 2000 mAh LiPo, 11.1 V x 2 Ah = 22.2 Wh; the
  /// thesis' five-minute missions then use about 20 % of it, as its figure 1.17 reports.
  double battery_energy = 79920.0;

  /// The Mako of thesis table 1.1 (the default-constructed value).
  static AircraftParams mako() { return AircraftParams{}; }

  /// Checks every value is finite and physical: positive sizes, efficiencies in (0, 1],
  /// 0 < V_min <= V_cruise <= V_max, 0 <= P_min <= P_max, and V_min above the stall speed
  /// sqrt(2 m g / (rho S C_Lmax)) so that n_max > 1 over the whole speed range.
  /// @throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
};

/// Reads the `aircraft:` section of a mission file (launch/missions/): its keys are the
/// field names above, every one optional (the Mako's value). The result is validated.
/// @throws std::invalid_argument "<file>: aircraft.<key>: ..." on an unknown key, a value
///   that is not a number or out of the field's range, "<file>: aircraft: ..." when the
///   values disagree (AircraftParams::validate).
AircraftParams read_aircraft_params(config::Section& aircraft);

/// Loads an aircraft file, whose only key is `aircraft:` (skyobs aircraft --config).
/// @throws std::invalid_argument if the file cannot be read or parsed, holds another key,
///   or as read_aircraft_params().
AircraftParams load_aircraft_params(const std::string& path);

}  // namespace skyobs::firmware
