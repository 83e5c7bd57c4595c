// SPDX-License-Identifier: MIT
#pragma once

#include <memory>

#include "dsaam/node.hpp"
#include "skyobs/mission/cloud_config.hpp"

namespace skyobs::mapper {
class WindMapper;
}
namespace skyobs::planner {
class FleetPlanner;
}

namespace skyobs::station {

/// Wall time spent in the ground station's two expensive steps, for timing.json only (no
/// result depends on it). Each field is written by one node's thread and read after the run.
struct GroundStationWallTimes {
  double gp_fit_s = 0.0;    ///< [s] hyperparameter learning + model snapshots
  int gp_fits = 0;          ///< [-] model steps
  double planning_s = 0.0;  ///< [s] fleet plans
  int plans = 0;            ///< [-] fleet plans made
};

/// The ground station of the cloud mission (thesis 1.2-1.3), built from its mission file,
/// as two DSAAM nodes: whoever feeds them firmware<i>/wind_sample and firmware<i>/state
/// (the simulated fleet of sim/missions/cloud, or live vehicles) gets planner/plan<i>.
///
///   mapper   mapper::WindMapper:    firmware<i>/wind_sample -> mapper/gp_model
///   planner  planner::FleetPlanner: mapper/gp_model, firmware<i>/state -> planner/plan<i>
///
/// Models and plans every replan period from the first replan period. The seeds derive
/// from the mission seed and the component's name ("mapper", "planner").
class CloudStation {
 public:
  /// @pre config was validated (CloudMissionConfig::validate).
  /// @param plan_lead_us [us] each plan of time T starts at T + plan_lead_us
  ///        (planner::PlannerTiming::lead_us): 0 in simulation, the latency budget live.
  explicit CloudStation(const mission::CloudMissionConfig& config, dsaam::Time plan_lead_us = 0);
  ~CloudStation();
  CloudStation(const CloudStation&) = delete;
  CloudStation& operator=(const CloudStation&) = delete;

  void declare_mapper(dsaam::Node& node);
  void declare_planner(dsaam::Node& node);
  GroundStationWallTimes& wall_times() { return wall_times_; }

 private:
  mission::CloudMissionConfig config_;
  dsaam::Time plan_lead_us_;
  std::unique_ptr<mapper::WindMapper> mapper_;
  std::unique_ptr<planner::FleetPlanner> planner_;
  GroundStationWallTimes wall_times_;
};

}  // namespace skyobs::station
