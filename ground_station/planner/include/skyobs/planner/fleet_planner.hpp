// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/gp_model_t.hpp>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/planner/gp_models.hpp"
#include "skyobs/planner/planner.hpp"

namespace skyobs::planner {

/// Configuration of gs/planner.
struct FleetPlannerConfig {
  int num_uavs = 3;                    ///< fleet size N, > 0
  PlannerOptions planner;              ///< horizon, optimiser, goal, weights
  firmware::AircraftParams aircraft;   ///< the model plans are rolled out with
  int max_conditioning_samples = 100;  ///< GpInformationModel::Options
  std::uint64_t seed = 0;              ///< plan k uses seed + k (PlannerOptions::seed)
};

/// The three GPs (u east, v north, w up) of a gs/mapper snapshot, over its shared samples
/// (time input in seconds: utime * 1e-6). The planner and the mission report both rebuild
/// the map this way. O(n^3).
/// @throws std::invalid_argument on non-finite or non-positive hyperparameters.
std::vector<gp::GaussianProcess> gaussian_processes_from_model(const gp_model_t& model);

/// gs/planner without its transport (thesis 1.3, 1.4.1.3): keeps the latest wind model of
/// gs/mapper and the latest state of each UAV, and plans the fleet's next Delta T on
/// request, one control_plan_t per UAV. Each UAV's state is first propagated, with its
/// command in force, in the predicted mean wind, from its own timestamp to the plan's
/// start. Deterministic: plan k of a run uses seed + k.
class FleetPlanner {
 public:
  /// @throws std::invalid_argument on a bad configuration.
  explicit FleetPlanner(const FleetPlannerConfig& config);
  ~FleetPlanner();

  /// Adopts the wind model: the three GPs over the shared samples (time input in seconds,
  /// utime 1e-6), their posterior mean and information models. O(n^3).
  /// @throws std::invalid_argument on bad hyperparameters or samples.
  void set_model(const gp_model_t& model);
  /// Adopts the state of UAV msg.uav_id.
  /// @throws std::invalid_argument if uav_id is outside [0, num_uavs) or the state or its
  /// command is not usable (non-finite values, R = 0).
  void set_state(const aircraft_state_t& state);
  int num_uavs() const { return config_.num_uavs; }
  /// True once a model and a state of at least one UAV have been received.
  bool ready() const;

  /// The fleet's plans starting at start_utime [us], in UAV order; plan_id = plan count.
  /// The fleet planned is the UAVs of which a state was received: a UAV never heard of
  /// (a live vehicle not yet on the air) gets an empty plan (num_slices = 0, plan_id = -1)
  /// and holds back no other's.
  /// @throws std::logic_error unless ready(); std::invalid_argument if a state is newer
  /// than start_utime.
  std::vector<control_plan_t> plan(std::int64_t start_utime);
  /// The last plan's result (utilities, trajectory), if any.
  const std::optional<PlanResult>& last_result() const { return last_result_; }

 private:
  FleetPlannerConfig config_;
  firmware::AircraftModel model_;
  std::vector<gp::GaussianProcess> gps_;
  std::unique_ptr<GpWindModel> wind_;
  std::unique_ptr<GpInformationModel> information_;
  std::vector<std::optional<aircraft_state_t>> states_;
  std::int64_t plans_ = 0;
  std::optional<PlanResult> last_result_;
};

}  // namespace skyobs::planner
