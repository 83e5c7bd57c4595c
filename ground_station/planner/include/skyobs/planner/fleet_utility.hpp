// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/planner/feasible_set.hpp"
#include "skyobs/planner/models.hpp"

namespace skyobs::planner {

/// Where the fleet is at the start of a plan.
struct UavStart {
  firmware::AircraftState state;  ///< at t0
  SliceControl command;           ///< u_0, the command being flown at t0
};

/// The rolled-out trajectories of a fleet plan.
struct FleetTrajectory {
  /// states[j][k]: UAV j at t0 + k dt, k = 0..m.
  std::vector<std::vector<firmware::AircraftState>> states;
  /// The new samples, UAV-major: UAV j at t0 + k dt, k = 1..m (one per sampling period,
  /// the fleet samples the wind at 1 / dt), row j m + k - 1.
  SamplePoints samples;
};

/// Rolls a plan out with the aircraft model in the predicted wind (thesis 1.3.2.1): each
/// slice is flown with the closed-form propagation of appendix 1.B in the mean wind
/// predicted at the slice's start point and time, held over the slice.
/// @pre u is feasible (FeasibleSet::project), starts has one entry per UAV.
void rollout(const firmware::AircraftModel& model, const WindModel& wind, double airspeed,
             double dt, const FeasibleSet& set, const std::vector<UavStart>& starts, double t0,
             const Eigen::VectorXd& u, FleetTrajectory* out);

/// The goal box b of eq. 1.9, axis-aligned in the world frame.
struct GoalBox {
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();  ///< [m] [ENU]
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();  ///< [m] [ENU]
  /// [m] d_b(p): distance from p_W to the box, 0 inside (thesis eq. 1.9).
  double distance(const Eigen::Vector3d& p_W) const;
  /// @throws std::invalid_argument unless finite and lower <= upper.
  void validate() const;
};

/// The weights of eq. 1.10, and the scenarios of thesis 1.4.1.4.
struct UtilityWeights {
  double energy = 1.0 / 3.0;
  double information = 1.0 / 3.0;
  double goal = 1.0 / 3.0;
  static UtilityWeights all() { return {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0}; }
  static UtilityWeights no_information() { return {0.5, 0.0, 0.5}; }
  static UtilityWeights no_energy() { return {0.0, 0.5, 0.5}; }
};

/// The fleet utilities of one plan.
struct UtilityTerms {
  double energy = 0.0;       ///< U_E in [0, 1], eq. 1.7, fleet mean
  double information = 0.0;  ///< U_I in [0, 1], eq. 1.8 (0 when w_I = 0: not computed)
  double goal = 0.0;         ///< U_G in [-1, 1], eq. 1.9 (sign corrected, clipped), mean
  double total = 0.0;        ///< U_tot, eq. 1.10, in [-w_G, w_E + w_I + w_G]
};

/// The utility of a fleet plan (thesis 1.3.1):
///
///   U_E^(j) = 1 - sum_i P_in,i^(j) dt / (P_max Delta T)                          (1.7)
///   U_I     = eq. 1.8 of the joint new samples of the whole fleet (InformationModel)
///   U_G^(j) = clip((d_b(X^(j)_t0) - d_b(X^(j)_t0+DT)) / (V_zmax Delta T), -1, 1)   (1.9)
///   U_tot   = w_E mean_j U_E^(j) + w_I U_I + w_G mean_j U_G^(j)                   (1.10)
///
/// Departures from the thesis, both deliberate: eq. 1.9 as printed, d_b(end) - d_b(start),
/// rewards moving *away* from the box; the sign is flipped so that approaching it is
/// rewarded, as the text intends. And V_zmax Delta T normalises a vertical approach, but a
/// horizontal one at airspeed (or a wind-aided one) can exceed it by V / V_zmax (about 4
/// for the Mako): U_G is clipped to [-1, 1] so each term stays within a unit range.
///
/// Not thread-safe: evaluate reuses an internal trajectory buffer.
class FleetUtility {
 public:
  struct Options {
    double airspeed = 15.0;  ///< [m/s] V, thesis 1.4.1.4
    double dt = 1.0;         ///< [s] slice duration and sampling period
    GoalBox goal;            ///< the box b
    UtilityWeights weights;  ///< w_E, w_I, w_G
  };
  /// @param information may be null when weights.information == 0. The models must
  /// outlive this object.
  /// @throws std::invalid_argument on bad options, or a null information model with
  /// w_I != 0.
  FleetUtility(const firmware::AircraftModel& model, const WindModel& wind,
               const InformationModel* information, const Options& options);

  const Options& options() const { return options_; }
  /// [m/s] V_zmax: the steady climb rate of straight flight at P_max and V (eq. 1.23).
  double max_climb_rate() const { return max_climb_rate_; }

  /// The utilities of plan u (feasible) from `starts` at t0 [s]. If `trajectory` is not
  /// null it receives the rolled-out trajectories.
  UtilityTerms evaluate(const FeasibleSet& set, const std::vector<UavStart>& starts, double t0,
                        const Eigen::VectorXd& u, FleetTrajectory* trajectory = nullptr) const;

 private:
  const firmware::AircraftModel& model_;
  const WindModel& wind_;
  const InformationModel* information_;
  Options options_;
  double max_climb_rate_;
  mutable FleetTrajectory buffer_;
};

}  // namespace skyobs::planner
