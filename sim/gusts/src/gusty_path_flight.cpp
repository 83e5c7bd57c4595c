// SPDX-License-Identifier: MIT
#include "skyobs/sim/gusts/gusty_path_flight.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace skyobs::sim::gusts {
namespace {
constexpr int kSubsteps = 4;  // [-] integration steps per sample
}

GustyPathFlight::GustyPathFlight(firmware::DubinsPath path, double altitude, double airspeed,
                                 const VonKarmanGusts& gusts, double tracking_time)
    : path_(std::move(path)),
      altitude_(altitude),
      airspeed_(airspeed),
      gusts_(gusts),
      tau_(tracking_time) {
  if (!(altitude > 0.0) || !std::isfinite(altitude)) {
    throw std::invalid_argument("GustyPathFlight: altitude " + std::to_string(altitude) +
                                " m, expected > 0");
  }
  if (!(airspeed > 0.0) || !std::isfinite(airspeed)) {
    throw std::invalid_argument("GustyPathFlight: airspeed " + std::to_string(airspeed) +
                                " m/s, expected > 0");
  }
  if (!(tracking_time > 0.0) || !std::isfinite(tracking_time)) {
    throw std::invalid_argument("GustyPathFlight: tracking_time " + std::to_string(tracking_time) +
                                " s, expected > 0");
  }
}

std::vector<FlightSample> GustyPathFlight::fly(double rate_hz, double max_duration) const {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("GustyPathFlight::fly: rate_hz " + std::to_string(rate_hz) +
                                ", expected > 0");
  }
  const double dt = 1.0 / rate_hz;
  const double h = dt / kSubsteps;
  const double decay = std::exp(-h / tau_);
  double s = 0.0;
  double y = 0.0;
  double z = 0.0;
  std::vector<FlightSample> out;
  for (long k = 0;; ++k) {
    const double t = k * dt;
    if (t > max_duration) break;
    const firmware::Pose2 on_path = path_.at(s);
    const Eigen::Vector3d g = gusts_.at(s);
    const double beta = std::atan(g.y() / airspeed_);
    const double alpha = std::atan(g.z() / airspeed_);
    FlightSample f;
    f.t = t;
    f.distance = s;
    const Eigen::Vector2d left(-std::sin(on_path.psi), std::cos(on_path.psi));
    f.p_W << on_path.p_W + y * left, altitude_ + z;
    f.yaw = firmware::wrap_angle(on_path.psi - beta);
    f.roll = beta;
    f.pitch = -alpha;
    out.push_back(f);
    if (s >= path_.length()) break;
    for (int i = 0; i < kSubsteps; ++i) {
      const Eigen::Vector3d gi = gusts_.at(s);
      // Ground speed kept above half the airspeed: gusts slow, never stop, the aircraft.
      s = std::min(path_.length(), s + h * std::max(0.5 * airspeed_, airspeed_ + gi.x()));
      // Exact solution of dy/dt = v - y / tau over h with v held.
      y = y * decay + tau_ * (1.0 - decay) * gi.y();
      z = z * decay + tau_ * (1.0 - decay) * gi.z();
    }
  }
  return out;
}

}  // namespace skyobs::sim::gusts
