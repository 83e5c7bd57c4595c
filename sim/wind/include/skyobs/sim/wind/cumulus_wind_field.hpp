// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include <Eigen/Core>

#include "skyobs/sim/wind/cumulus_config.hpp"
#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::sim {

/// A seeded analytic 4D wind field of a cumulus (thesis 1.4.1.1 used a Meso-NH LES, which
/// cannot be had here; this field is sparse, dynamic and has 10 m structure in the same way).
///
///   wind(p, t) = (U, V, 0) + sum_i thermal_i(p, t) + turbulence(p - (U, V, 0) t, t)
///
/// **Thermals.** Each updraft core is an axisymmetric bubble given by a Stokes stream
/// function, so that its flow is exactly divergence-free (Boussinesq continuity): with
/// r the distance to the drifting axis (x_i + U t, y_i + V t), s = r / R, q = s^2,
/// zeta = (z - z_c(t)) / H, z_c(t) = z_center + rise_speed * max(t - t_birth, 0),
///
///   psi(r, z, t) = A(t) W R^2 / 2 * F(q) G(zeta),   F(q) = q exp(-q^n),  G = exp(-zeta^2)
///   w   =  (1/r) dpsi/dr = A W F'(q) G            = A W (1 - n q^n) exp(-q^n) G(zeta)
///   u_r = -(1/r) dpsi/dz = -A W R^2 / (2 H r) F(q) G'(zeta)
///   (u, v) = u_r (dx, dy) / r = -A W / (2 H) exp(-q^n) G'(zeta) (dx, dy)
///
/// (dx, dy from the axis; the last form has no singularity on the axis). Continuity:
/// du/dx + dv/dy = -(A W / H) G' (F/q + q (F/q)') = -(A W / H) G' F' = -dw/dz. The flow is a
/// vortex ring: updraft in the core (s < n^(-1/(2n))), inflow below the bubble centre,
/// outflow above it, and a compensating downdraft in a ring at the cloud edge whose
/// strongest value is -n exp(-(1 + 1/n)) W (-0.45 W for n = 2) at s = ((n + 1)/n)^(1/(2n)).
/// F(q) -> 0 far away: no net mass flux, so the horizontal flow dies out away from the
/// cloud instead of decaying as 1/r.
///
/// The life cycle A(t) rises from 0 to 1 over growth_time (raised cosine), stays at 1 for
/// mature_time and falls back to 0 over decay_time, while the bubble rises.
///
/// **Turbulence.** Kraichnan's random Fourier modes (Kraichnan 1970, "Diffusion by a random
/// velocity field"): N shells of wavenumbers k_j log-spaced between 2 pi / max_wavelength
/// and 2 pi / min_wavelength, M random directions each,
///
///   u_t(p', t) = sum_m a_m sigma_m cos(k_m . p' + omega_m t + phi_m),  sigma_m . k_m = 0,
///
/// with unit sigma_m perpendicular to k_m (so every mode, hence the sum, is divergence-free),
/// a_m^2 proportional to E(k_j) dk_j / M for the von Karman energy spectrum
/// E(k) ~ (k L)^4 / (1 + (k L)^2)^(17/6) (the 3D spectrum whose 1D spectra are the
/// von Karman gust model of MIL-F-8785C), scaled so that sum a_m^2 / 2 = 3 sigma^2, i.e. the
/// spatial mean of |u_t|^2 is 3 sigma^2; omega_m ~ N(0, 1 / correlation_time^2), which gives
/// each mode a Gaussian time correlation exp(-tau^2 / (2 T^2)). p' = p - (U, V, 0) t: the
/// eddies drift with the mean wind (Taylor's frozen turbulence, relaxed by omega).
///
/// The whole field is divergence-free everywhere and at all times. It does not vanish at
/// the ground (z = 0): it models the air around the cloud, hundreds of metres up.
class CumulusWindField final : public WindField {
 public:
  /// @throws std::invalid_argument if the config is out of range (see validate()) or the
  ///         random thermals cannot be placed min_spacing apart in spread_radius.
  explicit CumulusWindField(const CumulusConfig& config);

  Eigen::Vector3d wind(const Eigen::Vector3d& p_W, double t) const override;

  /// The thermal part alone (sum over thermals, without mean wind and turbulence) [m/s].
  Eigen::Vector3d thermal_wind(const Eigen::Vector3d& p_W, double t) const;

  /// The turbulence part alone [m/s].
  Eigen::Vector3d turbulence(const Eigen::Vector3d& p_W, double t) const;

  /// Life-cycle strength A(t) of thermal i, in [0, 1].
  double strength(std::size_t i, double t) const;

  /// Guaranteed bounds of the thermal part (hard bounds, from the closed forms above):
  /// w in [w_min, w_max] and |(u, v)| <= horizontal_max, everywhere and at all times.
  /// For one thermal they are reached; overlapping thermals add up, so they sum over
  /// thermals. The turbulence adds about +-3 sigma on top (it is Gaussian-like, unbounded
  /// in practice only by the sum of its amplitudes).
  struct Bounds {
    double w_min = 0.0;           ///< [m/s]
    double w_max = 0.0;           ///< [m/s]
    double horizontal_max = 0.0;  ///< [m/s]
  };
  Bounds thermal_bounds() const;

  /// The thermals in use (the explicit ones, or those drawn from random_thermals).
  const std::vector<ThermalParams>& thermals() const { return thermals_; }
  const CumulusConfig& config() const { return config_; }

 private:
  struct Mode {
    Eigen::Vector3d k;          // [rad/m] wavevector
    Eigen::Vector3d amplitude;  // [m/s] a_m sigma_m, perpendicular to k
    double omega;               // [rad/s]
    double phase;               // [rad]
  };

  CumulusConfig config_;
  std::vector<ThermalParams> thermals_;
  std::vector<Mode> modes_;
};

}  // namespace skyobs::sim
