// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace YAML {
class Node;
}
namespace skyobs::config {
class Section;
}

namespace skyobs::sim {

/// One updraft core of the synthetic cumulus: a rising, axisymmetric bubble (see
/// CumulusWindField for the flow it induces). The names are the YAML keys.
struct ThermalParams {
  double x = 0.0;  ///< [m] ENU east of the core axis at t = 0 (it then drifts with mean_wind)
  double y = 0.0;  ///< [m] ENU north of the core axis at t = 0
  double radius =
      200.0;  ///< [m] R, horizontal scale of the core; w changes sign near 0.84 R (ring_exponent 2)
  double peak_w =
      4.5;  ///< [m/s] W, vertical wind on the axis at the bubble centre, life-cycle maximum
  double z_center = 1000.0;    ///< [m] height of the bubble centre at birth
  double half_height = 350.0;  ///< [m] H, vertical e-folding half-height of the bubble
  double rise_speed = 0.5;     ///< [m/s] ascent of the bubble centre after birth
  double t_birth = -300.0;     ///< [s] time the thermal starts to grow
  double growth_time = 120.0;  ///< [s] ramp of the strength from 0 to 1 (> 0)
  double mature_time = 600.0;  ///< [s] time at full strength (>= 0)
  double decay_time = 240.0;   ///< [s] ramp of the strength from 1 to 0 (> 0)
};

/// A closed interval [min, max] a random parameter is drawn from, uniformly (YAML: [min, max]).
struct Range {
  double min = 0.0;
  double max = 0.0;
};

/// Random placement of thermals, used when CumulusConfig::thermals is not given. Each
/// thermal's parameters are drawn uniformly from the ranges; centres are drawn uniformly in
/// a disk, at least min_spacing apart (the first one on the disk's centre if
/// first_at_center, so that the mission's start, under the cloud, has an updraft nearby).
/// The names are the YAML keys.
struct RandomThermalsConfig {
  int count = 3;                                     ///< [-] number of thermals, 0..32
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m] ENU (x, y) centre of the disk
  double spread_radius = 700.0;                      ///< [m] radius of the disk of centres
  double min_spacing =
      600.0;  ///< [m] minimum distance between centres (keeps edge downdrafts from stacking)
  bool first_at_center = true;  ///< the first thermal (the cloud's main updraft) sits on `center`
  Range radius{150.0, 250.0};
  Range peak_w{3.5, 4.5};
  Range z_center{950.0, 1050.0};
  Range half_height{300.0, 400.0};
  Range rise_speed{0.1, 0.4};
  Range t_birth{-400.0, 200.0};
  Range growth_time{60.0, 180.0};
  Range mature_time{300.0, 900.0};
  Range decay_time{120.0, 300.0};
};

/// Small-scale turbulence: a sum of random Fourier modes with the von Karman energy spectrum
/// (see CumulusWindField). The names are the YAML keys.
struct TurbulenceConfig {
  double sigma = 0.4;               ///< [m/s] standard deviation of each component, 0..5 (0: none)
  double length_scale = 100.0;      ///< [m] von Karman integral length scale L
  double min_wavelength = 10.0;     ///< [m] shortest wavelength of a mode (the 10 m LES grid)
  double max_wavelength = 4000.0;   ///< [m] longest wavelength of a mode
  int num_shells = 32;              ///< [-] wavenumber shells, log-spaced, 1..512
  int modes_per_shell = 4;          ///< [-] random directions per shell, 1..64
  double correlation_time = 120.0;  ///< [s] Gaussian time decorrelation of the modes in the
                                    ///< frame moving with the mean wind (> 0; large: frozen)
};

/// All the parameters of the synthetic cumulus (CumulusWindField). The defaults give a
/// vertical wind of roughly -3 to +5 m/s around a cloud base near 800 m: three thermals
/// with centres at 950-1050 m and half-heights of 300-400 m.
///
/// YAML (the `wind_field:` section of a mission file; every key but `seed` is optional and
/// takes the default above; an unknown key is an error):
/// ```yaml
/// wind_field:
///   seed: 7                      # required, integer >= 0
///   mean_wind: [2.0, 0.5]        # [m/s] (east, north), |component| <= 30
///   ring_exponent: 2.0           # n in [1, 4]: sharper, stronger edge downdraft as n grows
///   thermals:                    # optional explicit list; replaces random_thermals
///     - {x: 0, y: 0, radius: 200, peak_w: 4.5, z_center: 1000, half_height: 350,
///        rise_speed: 0.5, t_birth: -300, growth_time: 120, mature_time: 600, decay_time: 240}
///   random_thermals: {count: 3, center: [0, 0], spread_radius: 700, min_spacing: 600,
///                     first_at_center: true,
///                     radius: [150, 250], peak_w: [3.5, 4.5], ...}   # every Range as [min, max]
///   turbulence: {sigma: 0.4, length_scale: 100, min_wavelength: 10, max_wavelength: 4000,
///                num_shells: 32, modes_per_shell: 4, correlation_time: 120}
/// ```
/// Within a `thermals` entry every key is optional too (defaults of ThermalParams).
struct CumulusConfig {
  std::uint64_t seed = 1;                               ///< seeds thermal placement and turbulence
  Eigen::Vector2d mean_wind = Eigen::Vector2d::Zero();  ///< [m/s] ENU (east, north) advection
  double ring_exponent = 2.0;                           ///< n of the radial profile, 1..4
  /// True: fly `thermals` as given; false: draw them from random_thermals. YAML: true when
  /// the `thermals` key is present (even as an empty list: no thermals, turbulence only).
  bool use_explicit_thermals = false;
  std::vector<ThermalParams> thermals;  ///< used when use_explicit_thermals
  RandomThermalsConfig random_thermals;
  TurbulenceConfig turbulence;
};

/// Checks every value against its documented range.
/// @throws std::invalid_argument naming the key (as in YAML, e.g.
///         "wind_field.turbulence.sigma"), the value and the expected range.
void validate(const CumulusConfig& config);

/// Reads a `wind_field:` section (whose path must be "wind_field": validate() names the keys
/// from there) and validates it.
/// @throws std::invalid_argument "<file>: wind_field.<key>: ..." for a missing `seed`, an
///         unknown key, a value of the wrong type or out of its range.
CumulusConfig read_cumulus_config(config::Section& wind_field);

/// read_cumulus_config on the node of a `wind_field:` section (the node given, not its
/// parent); `where` names its file in messages.
CumulusConfig cumulus_config_from_yaml(const YAML::Node& section, const std::string& where);

/// The config as a `wind_field:` YAML document (every key written, defaults included), so
/// that an exported field records exactly what made it.
std::string to_yaml(const CumulusConfig& config);

}  // namespace skyobs::sim
