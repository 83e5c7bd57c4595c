// SPDX-License-Identifier: MIT
#include "skyobs/planner/feasible_set.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::planner {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("planner::" + what);
}

std::string num(double v) {
  return std::to_string(v);
}

}  // namespace

firmware::AircraftCommand to_command(const SliceControl& control, double airspeed) {
  firmware::AircraftCommand command;
  command.turn_radius = control.curvature == 0.0 ? firmware::kStraight : 1.0 / control.curvature;
  command.p_in = control.p_in;
  command.airspeed = airspeed;
  return command;
}

SliceControl from_command(const firmware::AircraftCommand& command) {
  SliceControl control;
  control.curvature = std::isinf(command.turn_radius) ? 0.0 : 1.0 / command.turn_radius;
  control.p_in = command.p_in;
  return control;
}

ControlLimits ControlLimits::from_aircraft(const firmware::AircraftModel& model, double airspeed,
                                           double step_fraction) {
  const auto& p = model.params();
  require(airspeed >= p.min_airspeed && airspeed <= p.max_airspeed,
          "ControlLimits::from_aircraft: airspeed " + num(airspeed) + " m/s, expected within [" +
              num(p.min_airspeed) + ", " + num(p.max_airspeed) + "]");
  require(
      step_fraction > 0.0 && step_fraction <= 1.0,
      "ControlLimits::from_aircraft: step_fraction " + num(step_fraction) + ", expected in (0, 1]");
  ControlLimits limits;
  limits.max_curvature = 1.0 / model.min_turn_radius(airspeed);
  limits.min_p_in = p.min_input_power;
  limits.max_p_in = p.max_input_power;
  limits.max_curvature_step = step_fraction * 2.0 * limits.max_curvature;
  limits.max_p_in_step = step_fraction * (limits.max_p_in - limits.min_p_in);
  limits.validate();
  return limits;
}

void ControlLimits::validate() const {
  auto positive = [](double v, const char* name) {
    require(std::isfinite(v) && v > 0.0,
            std::string("ControlLimits: ") + name + " = " + num(v) + ", expected finite and > 0");
  };
  positive(max_curvature, "max_curvature");
  positive(max_curvature_step, "max_curvature_step");
  positive(max_p_in_step, "max_p_in_step");
  require(std::isfinite(min_p_in) && std::isfinite(max_p_in) && min_p_in < max_p_in,
          "ControlLimits: p_in range [" + num(min_p_in) + ", " + num(max_p_in) +
              "], expected finite with min < max");
}

FeasibleSet::FeasibleSet(const ControlLimits& limits, int num_slices,
                         std::vector<SliceControl> initial)
    : limits_(limits), num_slices_(num_slices), initial_(std::move(initial)) {
  limits_.validate();
  require(num_slices_ >= 1,
          "FeasibleSet: num_slices = " + std::to_string(num_slices_) + ", expected >= 1");
  require(!initial_.empty(), "FeasibleSet: no UAV (initial commands empty)");
  for (SliceControl& u0 : initial_) {
    if (std::isnan(u0.curvature)) u0.curvature = 0.0;
    if (std::isnan(u0.p_in)) u0.p_in = limits_.min_p_in;
    u0.curvature = std::clamp(u0.curvature, -limits_.max_curvature, limits_.max_curvature);
    u0.p_in = std::clamp(u0.p_in, limits_.min_p_in, limits_.max_p_in);
  }
  lower_.resize(dimension());
  upper_.resize(dimension());
  for (int k = 0; k < dimension(); k += 2) {
    lower_[k] = -limits_.max_curvature;
    upper_[k] = limits_.max_curvature;
    lower_[k + 1] = limits_.min_p_in;
    upper_[k + 1] = limits_.max_p_in;
  }
}

SliceControl FeasibleSet::control(const Eigen::VectorXd& u, int uav, int slice) const {
  const int k = index(uav, slice, num_slices_);
  return SliceControl{u[k], u[k + 1]};
}

void FeasibleSet::project(Eigen::VectorXd* u) const {
  require(u != nullptr && u->size() == dimension(),
          "FeasibleSet::project: vector of size " + std::to_string(u ? u->size() : -1) +
              ", expected " + std::to_string(dimension()));
  Eigen::VectorXd& x = *u;
  const double step[2] = {limits_.max_curvature_step, limits_.max_p_in_step};
  for (int j = 0; j < num_uavs(); ++j) {
    double previous[2] = {initial_[j].curvature, initial_[j].p_in};
    for (int i = 0; i < num_slices_; ++i) {
      const int k = index(j, i, num_slices_);
      for (int v = 0; v < 2; ++v) {
        double value = std::isnan(x[k + v]) ? previous[v] : x[k + v];
        const double lo = std::max(lower_[k + v], previous[v] - step[v]);
        const double hi = std::min(upper_[k + v], previous[v] + step[v]);
        value = std::clamp(value, lo, hi);
        x[k + v] = value;
        previous[v] = value;
      }
    }
  }
}

bool FeasibleSet::contains(const Eigen::VectorXd& u, double tolerance) const {
  if (u.size() != dimension()) return false;
  const double step[2] = {limits_.max_curvature_step, limits_.max_p_in_step};
  for (int j = 0; j < num_uavs(); ++j) {
    double previous[2] = {initial_[j].curvature, initial_[j].p_in};
    for (int i = 0; i < num_slices_; ++i) {
      const int k = index(j, i, num_slices_);
      for (int v = 0; v < 2; ++v) {
        const double value = u[k + v];
        if (!(value >= lower_[k + v] - tolerance && value <= upper_[k + v] + tolerance &&
              std::abs(value - previous[v]) <= step[v] + tolerance)) {
          return false;
        }
        previous[v] = value;
      }
    }
  }
  return true;
}

Eigen::VectorXd FeasibleSet::hold() const {
  Eigen::VectorXd u(dimension());
  for (int j = 0; j < num_uavs(); ++j) {
    for (int i = 0; i < num_slices_; ++i) {
      const int k = index(j, i, num_slices_);
      u[k] = initial_[j].curvature;
      u[k + 1] = initial_[j].p_in;
    }
  }
  return u;
}

Eigen::VectorXd FeasibleSet::random_sequence(Rng* rng) const {
  require(rng != nullptr, "FeasibleSet::random_sequence: null rng");
  Eigen::VectorXd u(dimension());
  const double step[2] = {limits_.max_curvature_step, limits_.max_p_in_step};
  for (int j = 0; j < num_uavs(); ++j) {
    double previous[2] = {initial_[j].curvature, initial_[j].p_in};
    for (int i = 0; i < num_slices_; ++i) {
      const int k = index(j, i, num_slices_);
      for (int v = 0; v < 2; ++v) {
        const double lo = std::max(lower_[k + v], previous[v] - step[v]);
        const double hi = std::min(upper_[k + v], previous[v] + step[v]);
        // Uniform over the reachable interval rather than a clamped step, so that the
        // walk does not pile up on the box bounds.
        previous[v] = u[k + v] = rng->uniform(lo, hi);
      }
    }
  }
  return u;
}

}  // namespace skyobs::planner
