// SPDX-License-Identifier: MIT
#include "skyobs/planner/fleet_utility.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::planner {

void rollout(const firmware::AircraftModel& model, const WindModel& wind, double airspeed,
             double dt, const FeasibleSet& set, const std::vector<UavStart>& starts, double t0,
             const Eigen::VectorXd& u, FleetTrajectory* out) {
  const int n = set.num_uavs();
  const int m = set.num_slices();
  out->states.resize(n);
  out->samples.resize(n * m, 4);
  for (int j = 0; j < n; ++j) {
    auto& states = out->states[j];
    states.resize(m + 1);
    states[0] = starts[j].state;
    for (int i = 0; i < m; ++i) {
      const double t = t0 + i * dt;
      const Eigen::Vector3d v_wind_W = wind.mean_wind(states[i].p_WB, t);
      states[i + 1] =
          model.propagate(states[i], to_command(set.control(u, j, i), airspeed), dt, v_wind_W);
      out->samples.row(j * m + i) << states[i + 1].p_WB.transpose(), t + dt;
    }
  }
}

double GoalBox::distance(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d outside =
      (lower - p_W).cwiseMax(p_W - upper).cwiseMax(Eigen::Vector3d::Zero());
  return outside.norm();
}

void GoalBox::validate() const {
  if (!(lower.allFinite() && upper.allFinite() && (lower.array() <= upper.array()).all())) {
    throw std::invalid_argument("planner::GoalBox: lower (" + std::to_string(lower.x()) + ", " +
                                std::to_string(lower.y()) + ", " + std::to_string(lower.z()) +
                                "), upper (" + std::to_string(upper.x()) + ", " +
                                std::to_string(upper.y()) + ", " + std::to_string(upper.z()) +
                                "), expected finite with lower <= upper");
  }
}

FleetUtility::FleetUtility(const firmware::AircraftModel& model, const WindModel& wind,
                           const InformationModel* information, const Options& options)
    : model_(model), wind_(wind), information_(information), options_(options) {
  const auto& w = options_.weights;
  if (!(std::isfinite(w.energy) && std::isfinite(w.information) && std::isfinite(w.goal) &&
        w.energy >= 0.0 && w.information >= 0.0 && w.goal >= 0.0)) {
    throw std::invalid_argument("planner::FleetUtility: weights (" + std::to_string(w.energy) +
                                ", " + std::to_string(w.information) + ", " +
                                std::to_string(w.goal) + "), expected finite and >= 0");
  }
  if (w.information != 0.0 && information_ == nullptr) {
    throw std::invalid_argument(
        "planner::FleetUtility: weights.information = " + std::to_string(w.information) +
        " but no information model, expected one (or w_I = 0)");
  }
  if (!(options_.dt > 0.0 && std::isfinite(options_.dt))) {
    throw std::invalid_argument("planner::FleetUtility: dt = " + std::to_string(options_.dt) +
                                " s, expected > 0");
  }
  options_.goal.validate();
  firmware::AircraftCommand climb;
  climb.turn_radius = firmware::kStraight;
  climb.p_in = model_.params().max_input_power;
  climb.airspeed = options_.airspeed;
  firmware::CommandReport report;
  max_climb_rate_ = model_.performance(climb, &report).climb_rate;
  if (report.airspeed_clamped || !(max_climb_rate_ > 0.0)) {
    throw std::invalid_argument("planner::FleetUtility: airspeed " +
                                std::to_string(options_.airspeed) +
                                " m/s gives V_zmax = " + std::to_string(max_climb_rate_) +
                                " m/s, expected an airspeed within the aircraft's limits "
                                "at which full power climbs");
  }
}

UtilityTerms FleetUtility::evaluate(const FeasibleSet& set, const std::vector<UavStart>& starts,
                                    double t0, const Eigen::VectorXd& u,
                                    FleetTrajectory* trajectory) const {
  FleetTrajectory& traj = trajectory != nullptr ? *trajectory : buffer_;
  rollout(model_, wind_, options_.airspeed, options_.dt, set, starts, t0, u, &traj);
  const int n = set.num_uavs();
  const int m = set.num_slices();
  const double horizon = m * options_.dt;

  UtilityTerms terms;
  const double p_max = model_.params().max_input_power;
  for (int j = 0; j < n; ++j) {
    double energy = 0.0;  // [J] sum_i P_in,i dt, eq. 1.7
    for (int i = 0; i < m; ++i) energy += set.control(u, j, i).p_in * options_.dt;
    terms.energy += 1.0 - energy / (p_max * horizon);
    // Eq. 1.9 with the sign that rewards approaching the box (see the class comment).
    const double approach = options_.goal.distance(traj.states[j][0].p_WB) -
                            options_.goal.distance(traj.states[j][m].p_WB);
    terms.goal += std::clamp(approach / (max_climb_rate_ * horizon), -1.0, 1.0);
  }
  terms.energy /= n;
  terms.goal /= n;
  const auto& w = options_.weights;
  if (w.information != 0.0) terms.information = information_->utility(traj.samples, n);
  terms.total = w.energy * terms.energy + w.information * terms.information + w.goal * terms.goal;
  return terms;
}

}  // namespace skyobs::planner
