// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/planner/feasible_set.hpp"
#include "skyobs/planner/fleet_utility.hpp"
#include "skyobs/planner/models.hpp"
#include "skyobs/planner/spsa.hpp"

namespace skyobs::planner {

/// Settings of the planner (thesis 1.3.2, 1.4.1.4).
struct PlannerOptions {
  int num_slices = 20;          ///< m, slices of the horizon Delta T = m dt
  double dt = 1.0;              ///< [s] slice duration, and the sampling period
  double airspeed = 15.0;       ///< [m/s] V, held constant
  double step_fraction = 0.25;  ///< Delta u_max as a fraction of range (ControlLimits)
  int num_random = 200;         ///< constrained random sequences, thesis 1.4.1.4
  int spsa_iterations = 400;    ///< thesis 1.4.1.4
  double alpha = 0.602;         ///< eq. 1.15
  double gamma = 0.101;         ///< eq. 1.15
  double c_fraction = 0.05;     ///< c = 5 % of each variable's range, thesis 1.3.2.2
  int gain_estimates = 4;       ///< see SpsaOptions::gain_estimates
  double initial_step = 2.0;    ///< see SpsaOptions::initial_step
  GoalBox goal;                 ///< box b of eq. 1.9
  UtilityWeights weights;       ///< eq. 1.10
  std::uint64_t seed = 0;       ///< the plan's random draws; same seed, same plan
  void validate() const;        ///< @throws std::invalid_argument naming the field
};

/// A fleet plan and how it was found.
struct PlanResult {
  Eigen::VectorXd controls;  ///< 2 N m variables, FeasibleSet layout
  std::vector<std::vector<firmware::AircraftCommand>> commands;  ///< [j][i]
  FleetTrajectory trajectory;          ///< predicted rollout of `commands`
  UtilityTerms utility;                ///< of the plan
  UtilityTerms random_search_utility;  ///< of the best random sequence
  double spsa_gain = 0.0;              ///< the a SPSA set for itself
  int evaluations = 0;                 ///< utility evaluations in all
};

/// The fleet trajectory optimiser of thesis 1.3.2: the best of `num_random` constrained
/// random control sequences (and of holding the current commands), then constrained SPSA
/// from it, in variables scaled to [0, 1] by their box so that one gain a serves kappa
/// and P_in alike. The wind and information models must outlive the planner.
class Planner {
 public:
  /// @throws std::invalid_argument on bad options, or a null information model with
  /// weights.information != 0.
  Planner(const firmware::AircraftModel& model, const WindModel& wind,
          InformationModel* information, const PlannerOptions& options);

  const PlannerOptions& options() const { return options_; }
  const ControlLimits& limits() const { return limits_; }
  const FleetUtility& utility() const { return utility_; }

  /// The plan of the fleet from `starts` at t0 [s].
  /// @throws std::invalid_argument if starts is empty or a state is not finite.
  PlanResult plan(const std::vector<UavStart>& starts, double t0);

 private:
  const firmware::AircraftModel& model_;
  InformationModel* information_;
  PlannerOptions options_;
  ControlLimits limits_;
  FleetUtility utility_;
};

}  // namespace skyobs::planner
