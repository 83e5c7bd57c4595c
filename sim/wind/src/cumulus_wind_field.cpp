// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/cumulus_wind_field.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "skyobs/math/constants.hpp"
#include "skyobs/sim/random/rng.hpp"

namespace skyobs::sim {
namespace {

using skyobs::math::kPi;
constexpr int kPlacementAttempts = 2000;  // [-] rejection-sampling draws per placement
constexpr int kPlacementRestarts = 50;    // [-] placements tried from scratch

double draw(Rng& rng, const Range& r) {
  return rng.uniform(r.min, r.max);
}

// Centres uniform in the disk, at least min_spacing apart: rejection sampling, restarted
// from scratch when a greedy placement paints itself into a corner.
std::vector<Eigen::Vector2d> draw_centres(const RandomThermalsConfig& g, Rng& rng) {
  for (int restart = 0; restart < kPlacementRestarts; ++restart) {
    std::vector<Eigen::Vector2d> centres;
    if (g.first_at_center && g.count > 0) centres.push_back(g.center);
    for (int attempt = 0;
         attempt < kPlacementAttempts && static_cast<int>(centres.size()) < g.count; ++attempt) {
      const double rho = g.spread_radius * std::sqrt(rng.uniform());  // uniform in the disk
      const double angle = rng.uniform(0.0, 2.0 * kPi);
      const Eigen::Vector2d c = g.center + rho * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      bool far_enough = true;
      for (const Eigen::Vector2d& other : centres) {
        if ((c - other).norm() < g.min_spacing) far_enough = false;
      }
      if (far_enough) centres.push_back(c);
    }
    if (static_cast<int>(centres.size()) == g.count) return centres;
  }
  throw std::invalid_argument(fmt::format(
      "wind_field.random_thermals: could not place {} thermals at least min_spacing {} m apart "
      "within spread_radius {} m; lower count or min_spacing",
      g.count, g.min_spacing, g.spread_radius));
}

std::vector<ThermalParams> draw_thermals(const CumulusConfig& c) {
  const RandomThermalsConfig& g = c.random_thermals;
  Rng rng(derive_seed(c.seed, "wind_field.thermals"));
  const std::vector<Eigen::Vector2d> centres = draw_centres(g, rng);
  std::vector<ThermalParams> out;
  for (const Eigen::Vector2d& centre : centres) {
    ThermalParams th;
    th.x = centre.x();
    th.y = centre.y();
    th.radius = draw(rng, g.radius);
    th.peak_w = draw(rng, g.peak_w);
    th.z_center = draw(rng, g.z_center);
    th.half_height = draw(rng, g.half_height);
    th.rise_speed = draw(rng, g.rise_speed);
    th.t_birth = draw(rng, g.t_birth);
    th.growth_time = draw(rng, g.growth_time);
    th.mature_time = draw(rng, g.mature_time);
    th.decay_time = draw(rng, g.decay_time);
    out.push_back(th);
  }
  return out;
}

// Life-cycle strength A(t) in [0, 1]: raised-cosine growth, plateau, raised-cosine decay.
double life_cycle(const ThermalParams& th, double t) {
  const double age = t - th.t_birth;
  if (age <= 0.0) return 0.0;
  if (age < th.growth_time) return 0.5 * (1.0 - std::cos(kPi * age / th.growth_time));
  const double decay_start = th.growth_time + th.mature_time;
  if (age <= decay_start) return 1.0;
  const double into_decay = age - decay_start;
  if (into_decay < th.decay_time) return 0.5 * (1.0 + std::cos(kPi * into_decay / th.decay_time));
  return 0.0;
}

// Von Karman 3D energy spectrum shape, E(k) ~ (kL)^4 / (1 + (kL)^2)^(17/6); the constant
// is left out because the modes are normalised to the requested variance.
double von_karman_shape(double k, double length_scale) {
  const double kl2 = (k * length_scale) * (k * length_scale);
  return kl2 * kl2 / std::pow(1.0 + kl2, 17.0 / 6.0);
}

// A unit vector uniform on the sphere.
Eigen::Vector3d random_direction(Rng& rng) {
  const double cos_theta = rng.uniform(-1.0, 1.0);
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const double phi = rng.uniform(0.0, 2.0 * kPi);
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

}  // namespace

CumulusWindField::CumulusWindField(const CumulusConfig& config) : config_(config) {
  validate(config_);
  thermals_ = config_.use_explicit_thermals ? config_.thermals : draw_thermals(config_);

  const TurbulenceConfig& tc = config_.turbulence;
  if (tc.sigma == 0.0) return;
  Rng rng(derive_seed(config_.seed, "wind_field.turbulence"));
  const double k_min = 2.0 * kPi / tc.max_wavelength;
  const double k_max = 2.0 * kPi / tc.min_wavelength;
  const double ratio = std::pow(k_max / k_min, 1.0 / tc.num_shells);
  std::vector<double> shell_energy(static_cast<std::size_t>(tc.num_shells));
  std::vector<double> shell_k(shell_energy.size());
  double total = 0.0;
  for (int j = 0; j < tc.num_shells; ++j) {
    const double k_lo = k_min * std::pow(ratio, j);
    const double k_hi = k_lo * ratio;
    shell_k[j] = std::sqrt(k_lo * k_hi);  // geometric centre of the shell
    shell_energy[j] = von_karman_shape(shell_k[j], tc.length_scale) * (k_hi - k_lo);
    total += shell_energy[j];
  }
  // sum over modes of a_m^2 / 2 = 3 sigma^2 (spatial mean of |u|^2).
  const double scale = 6.0 * tc.sigma * tc.sigma / total;
  const double omega_stddev = std::isinf(tc.correlation_time) ? 0.0 : 1.0 / tc.correlation_time;
  for (int j = 0; j < tc.num_shells; ++j) {
    const double a = std::sqrt(scale * shell_energy[j] / tc.modes_per_shell);
    for (int m = 0; m < tc.modes_per_shell; ++m) {
      const Eigen::Vector3d k_hat = random_direction(rng);
      // Two unit vectors spanning the plane normal to k_hat, then a random one in it.
      const Eigen::Vector3d helper =
          std::abs(k_hat.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
      const Eigen::Vector3d e1 = k_hat.cross(helper).normalized();
      const Eigen::Vector3d e2 = k_hat.cross(e1);
      const double beta = rng.uniform(0.0, 2.0 * kPi);
      Mode mode;
      mode.k = shell_k[j] * k_hat;
      mode.amplitude = a * (std::cos(beta) * e1 + std::sin(beta) * e2);
      mode.phase = rng.uniform(0.0, 2.0 * kPi);
      mode.omega = omega_stddev * rng.normal();
      modes_.push_back(mode);
    }
  }
}

double CumulusWindField::strength(std::size_t i, double t) const {
  if (i >= thermals_.size()) {
    throw std::out_of_range(
        fmt::format("CumulusWindField::strength: thermal {} of {}", i, thermals_.size()));
  }
  return life_cycle(thermals_[i], t);
}

Eigen::Vector3d CumulusWindField::thermal_wind(const Eigen::Vector3d& p_W, double t) const {
  const double n = config_.ring_exponent;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const ThermalParams& th : thermals_) {
    const double a = life_cycle(th, t);
    if (a == 0.0) continue;
    const double dx = p_W.x() - (th.x + config_.mean_wind.x() * t);
    const double dy = p_W.y() - (th.y + config_.mean_wind.y() * t);
    const double q = (dx * dx + dy * dy) / (th.radius * th.radius);
    const double z_c = th.z_center + th.rise_speed * std::max(t - th.t_birth, 0.0);
    const double zeta = (p_W.z() - z_c) / th.half_height;
    const double qn = std::pow(q, n);
    const double radial = std::exp(-qn);  // F(q) / q
    const double g = std::exp(-zeta * zeta);
    const double dg = -2.0 * zeta * g;  // G'(zeta)
    const double horizontal = -a * th.peak_w / (2.0 * th.half_height) * radial * dg;
    sum += Eigen::Vector3d(horizontal * dx, horizontal * dy,
                           a * th.peak_w * (1.0 - n * qn) * radial * g);
  }
  return sum;
}

Eigen::Vector3d CumulusWindField::turbulence(const Eigen::Vector3d& p_W, double t) const {
  const Eigen::Vector3d p_moving(p_W.x() - config_.mean_wind.x() * t,
                                 p_W.y() - config_.mean_wind.y() * t, p_W.z());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Mode& m : modes_) {
    sum += m.amplitude * std::cos(m.k.dot(p_moving) + m.omega * t + m.phase);
  }
  return sum;
}

Eigen::Vector3d CumulusWindField::wind(const Eigen::Vector3d& p_W, double t) const {
  const Eigen::Vector3d mean(config_.mean_wind.x(), config_.mean_wind.y(), 0.0);
  return mean + thermal_wind(p_W, t) + turbulence(p_W, t);
}

CumulusWindField::Bounds CumulusWindField::thermal_bounds() const {
  const double n = config_.ring_exponent;
  // Radial factor (1 - n q^n) exp(-q^n): maximum 1 at q = 0, minimum -n exp(-(1 + 1/n)).
  const double ring_min = -n * std::exp(-(1.0 + 1.0 / n));
  // Horizontal speed ~ s exp(-s^(2n)) * |G'|: max s exp(-s^(2n)) at s^(2n) = 1/(2n);
  // max |G'(zeta)| = sqrt(2) exp(-1/2) at zeta^2 = 1/2.
  const double s_peak = std::pow(1.0 / (2.0 * n), 1.0 / (2.0 * n));
  const double radial_peak = s_peak * std::exp(-1.0 / (2.0 * n));
  const double dg_peak = std::sqrt(2.0) * std::exp(-0.5);
  Bounds b;
  for (const ThermalParams& th : thermals_) {
    b.w_max += th.peak_w;
    b.w_min += ring_min * th.peak_w;
    b.horizontal_max += th.peak_w * th.radius / (2.0 * th.half_height) * radial_peak * dg_peak;
  }
  return b;
}

}  // namespace skyobs::sim
