// SPDX-License-Identifier: MIT
#include "skyobs/sim/gusts/von_karman_gusts.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include <unsupported/Eigen/FFT>

#include "skyobs/math/constants.hpp"
#include "skyobs/sim/random/rng.hpp"

namespace skyobs::sim::gusts {
namespace {

using skyobs::math::kPi;
constexpr double kFeet = 0.3048;  // [m/ft]
constexpr double kA = 1.339;      // [-] von Karman's constant of the spectra, MIL-F-8785C

void check_component(int c) {
  if (c < 0 || c > 2)
    throw std::invalid_argument("von Karman: component " + std::to_string(c) +
                                ", expected 0, 1 or 2");
}

// Longitudinal correlation f(r), r = xi / a.
double f_of(double r) {
  if (r < 1e-12) return 1.0;
  static const double k = std::pow(2.0, 2.0 / 3.0) / std::tgamma(1.0 / 3.0);
  return k * std::cbrt(r) * std::cyl_bessel_k(1.0 / 3.0, r);
}

}  // namespace

VonKarmanParams VonKarmanParams::low_altitude(double altitude, double w20) {
  if (!(altitude >= 10.0 * kFeet && altitude <= 1000.0 * kFeet)) {
    throw std::invalid_argument("VonKarmanParams::low_altitude: altitude " +
                                std::to_string(altitude) +
                                " m outside the low-altitude model's [3.05, 304.8] m (10-1000 ft)");
  }
  if (!(w20 >= 0.0) || !std::isfinite(w20)) {
    throw std::invalid_argument("VonKarmanParams::low_altitude: w20 " + std::to_string(w20) +
                                " m/s, expected >= 0");
  }
  const double h = altitude / kFeet;  // [ft]
  const double q = 0.177 + 0.000823 * h;
  VonKarmanParams p;
  const double l_uv = h / std::pow(q, 1.2) * kFeet;
  p.length = {l_uv, l_uv, altitude};
  const double sigma_w = 0.1 * w20;
  const double sigma_uv = sigma_w / std::pow(q, 0.4);
  p.sigma = {sigma_uv, sigma_uv, sigma_w};
  return p;
}

void VonKarmanParams::validate() const {
  for (int c = 0; c < 3; ++c) {
    if (!(sigma[c] >= 0.0) || !std::isfinite(sigma[c])) {
      throw std::invalid_argument("VonKarmanParams: sigma[" + std::to_string(c) + "] = " +
                                  std::to_string(sigma[c]) + " m/s, expected finite and >= 0");
    }
    if (!(length[c] > 0.0) || !std::isfinite(length[c])) {
      throw std::invalid_argument("VonKarmanParams: length[" + std::to_string(c) + "] = " +
                                  std::to_string(length[c]) + " m, expected finite and > 0");
    }
  }
}

double von_karman_spectrum(const VonKarmanParams& p, int component, double omega) {
  check_component(component);
  const double L = p.length[component];
  const double s2 = p.sigma[component] * p.sigma[component];
  const double x2 = (kA * L * omega) * (kA * L * omega);
  if (component == 0) return s2 * (2.0 * L / kPi) / std::pow(1.0 + x2, 5.0 / 6.0);
  return s2 * (L / kPi) * (1.0 + 8.0 / 3.0 * x2) / std::pow(1.0 + x2, 11.0 / 6.0);
}

double von_karman_correlation(const VonKarmanParams& p, int component, double xi) {
  check_component(component);
  const double a = kA * p.length[component];
  const double r = std::abs(xi) / a;
  if (component == 0) return f_of(r);
  // g = f + (xi / 2) df/dxi = f + (r / 2) df/dr; df/dr by a central difference.
  const double h = 1e-5 * std::max(r, 1e-3);
  const double df = (f_of(r + h) - f_of(std::max(0.0, r - h))) / (r + h - std::max(0.0, r - h));
  return f_of(r) + 0.5 * r * df;
}

VonKarmanGusts::VonKarmanGusts(const VonKarmanParams& params, std::uint64_t seed, double spacing,
                               int num_samples)
    : params_(params), spacing_(spacing), num_samples_(num_samples) {
  params_.validate();
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw std::invalid_argument("VonKarmanGusts: spacing " + std::to_string(spacing) +
                                " m, expected > 0");
  }
  if (num_samples < 1024 || (num_samples & (num_samples - 1)) != 0) {
    throw std::invalid_argument("VonKarmanGusts: num_samples " + std::to_string(num_samples) +
                                ", expected a power of two >= 1024");
  }
  const int n = num_samples;
  const double d_omega = 2.0 * kPi / (spacing * n);  // [rad/m]
  Eigen::FFT<double> fft;
  for (int c = 0; c < 3; ++c) {
    Rng rng(derive_seed(seed, c == 0 ? "u" : (c == 1 ? "v" : "w")));
    // x_j = sum_k Z_k exp(2 pi i k j / n), Z_{n-k} = conj(Z_k) so x is real; with
    // Z_k = c_k (g1 + i g2), c_k = sqrt(Phi(Omega_k) dOmega) / 2, each pair k, n-k
    // contributes variance Phi(Omega_k) dOmega: the sum is sigma^2 up to the cut at
    // Omega = pi / spacing and the missing mean (k = 0, zero-mean gusts).
    std::vector<std::complex<double>> z(n, {0.0, 0.0});
    for (int k = 1; k < n / 2; ++k) {
      const double ck = 0.5 * std::sqrt(von_karman_spectrum(params_, c, k * d_omega) * d_omega);
      const double g1 = rng.normal();
      const double g2 = rng.normal();
      z[k] = {ck * g1, ck * g2};
      z[n - k] = std::conj(z[k]);
    }
    std::vector<std::complex<double>> x;
    fft.inv(x, z);  // Eigen's inverse divides by n
    samples_[c].resize(n);
    for (int j = 0; j < n; ++j) samples_[c][j] = x[j].real() * n;
  }
}

Eigen::Vector3d VonKarmanGusts::at(double distance) const {
  const double period_m = period();
  double s = std::fmod(distance, period_m);
  if (s < 0.0) s += period_m;
  const double idx = s / spacing_;
  const int i0 = static_cast<int>(std::floor(idx)) % num_samples_;
  const int i1 = (i0 + 1) % num_samples_;
  const double t = idx - std::floor(idx);
  Eigen::Vector3d g;
  for (int c = 0; c < 3; ++c) g[c] = (1.0 - t) * samples_[c][i0] + t * samples_[c][i1];
  return g;
}

Eigen::Vector3d VonKarmanGusts::at_W(double distance, double psi) const {
  const Eigen::Vector3d g = at(distance);
  const double c = std::cos(psi);
  const double s = std::sin(psi);
  return {c * g.x() - s * g.y(), s * g.x() + c * g.y(), g.z()};
}

}  // namespace skyobs::sim::gusts
