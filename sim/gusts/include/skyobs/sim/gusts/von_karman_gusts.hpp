// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace skyobs::sim::gusts {

/// Intensities and scale lengths of von Karman turbulence, per component of the path frame
/// (u along the flight path, v lateral, w vertical).
struct VonKarmanParams {
  std::array<double, 3> sigma{1.0, 1.0, 0.8};         // [m/s] rms gust velocity of u, v, w
  std::array<double, 3> length{300.0, 300.0, 150.0};  // [m] turbulence scale lengths L_u, L_v, L_w

  /// MIL-F-8785C low-altitude model (below 1000 ft), h in feet:
  ///   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
  ///   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4,
  /// W20 the wind speed 20 ft above the ground (light turbulence: 15 kt = 7.7 m/s;
  /// moderate 30 kt; severe 45 kt).
  /// @param altitude [m] above the ground, in [3.05, 304.8] (10 ft to 1000 ft).
  /// @param w20      [m/s] wind speed at 6.1 m (20 ft), >= 0.
  /// @throws std::invalid_argument outside these ranges: above 1000 ft the standard's
  ///   medium/high-altitude intensities come from exceedance tables; give them explicitly.
  static VonKarmanParams low_altitude(double altitude, double w20);

  /// @throws std::invalid_argument if a sigma is negative or a length not positive.
  void validate() const;
};

/// One-sided von Karman spectra of MIL-F-8785C, Omega the spatial frequency [rad/m]:
///   Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (1.339 L_u Omega)^2)^(5/6)
///   Phi_v(Omega) = sigma_v^2 (L_v / pi) (1 + 8/3 (1.339 L_v Omega)^2) / (1 + (1.339 L_v
///   Omega)^2)^(11/6)
/// and Phi_w as Phi_v with L_w, sigma_w; each integrates to sigma^2 over [0, inf).
/// @param component 0 = u (longitudinal form), 1 = v, 2 = w (transverse form).
double von_karman_spectrum(const VonKarmanParams& p, int component, double omega);

/// Correlation function R(xi) / sigma^2 the spectra above give (von Karman 1948):
///   f(xi) = 2^(2/3) / Gamma(1/3) (xi / a)^(1/3) K_{1/3}(xi / a),  a = 1.339 L  (longitudinal)
///   g(xi) = f(xi) + (xi / 2) f'(xi)                                           (transverse)
/// f integrates to L over [0, inf), g to L / 2.
double von_karman_correlation(const VonKarmanParams& p, int component, double xi);

/// Frozen von Karman turbulence (Taylor's hypothesis) the aircraft flies through: a seeded
/// Gaussian random field along the path, synthesised once by inverse FFT from the spectra
/// (random complex amplitudes of variance Phi(Omega_k) dOmega) on `num_samples` points
/// `spacing` apart, periodic over their length, and read by linear interpolation at the
/// distance flown. At airspeed V the time series u(t) = u_g(V t) has the temporal spectra
/// of MIL-F-8785C (Omega = omega / V).
class VonKarmanGusts {
 public:
  /// @param seed        draws of the amplitudes (math::derive_seed(mission_seed, name)).
  /// @param spacing     [m] distance between synthesised samples, > 0 (the spectrum is cut
  ///                    above pi / spacing).
  /// @param num_samples [-] power of two >= 1024; the field repeats after spacing * num_samples.
  /// @throws std::invalid_argument on bad parameters.
  VonKarmanGusts(const VonKarmanParams& params, std::uint64_t seed, double spacing = 1.0,
                 int num_samples = 1 << 17);

  /// [m/s] gust (u, v, w) in the path frame after `distance` metres flown: u along the
  /// path, v to the left, w up (MIL-F-8785C's v right and w down, flipped to FLU; the
  /// statistics are the same).
  Eigen::Vector3d at(double distance) const;
  /// [m/s] [ENU] the gust at `distance` for a path of heading psi (from +x counter-clockwise).
  Eigen::Vector3d at_W(double distance, double psi) const;

  const VonKarmanParams& params() const { return params_; }
  double period() const { return spacing_ * static_cast<double>(num_samples_); }
  /// The synthesised samples of one component (for analysis).
  const std::vector<double>& samples(int component) const { return samples_.at(component); }

 private:
  VonKarmanParams params_;
  double spacing_;
  int num_samples_;
  std::array<std::vector<double>, 3> samples_;
};

}  // namespace skyobs::sim::gusts
