// SPDX-License-Identifier: MIT
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dsaam/node.hpp"
#include "dsaam/time.hpp"
#include "skyobs/planner/fleet_planner.hpp"

namespace skyobs::planner {

/// Flow names of gs/planner (data flow of the cloud mission: docs/architecture.md).
struct PlannerFlows {
  std::string model;                ///< in:  gp_model_t, from gs/mapper
  std::vector<std::string> states;  ///< in:  aircraft_state_t, one flow per UAV
  std::vector<std::string> plans;   ///< out: control_plan_t, one flow per UAV (observation)
  /// The default names for a fleet of num_uavs: "mapper/gp_model" (as
  /// mapper::MapperFlows::for_fleet()), "firmware<i>/state" and "planner/plan<i>" (as
  /// firmware::FirmwareFlows::for_uav()).
  static PlannerFlows for_fleet(int num_uavs);
};

/// Period of the plans (thesis 1.4.1.3: re-planning every 10 s, each UAV flying the first
/// half of its 20 s plan).
struct PlannerTiming {
  dsaam::Time plan_period_us = 10000000;  ///< [us]
  dsaam::Time start_us = 10000000;        ///< [us] first plan
  /// [us] the plan of time T starts at T + lead_us, from the states propagated to then. 0 in
  /// simulation, where a plan reaches the firmware at its own DSAAM time; a live station
  /// sends the plan of T after learning and planning, so it starts it later than it can
  /// arrive (the plan latency budget), and the firmware never gets a plan already begun.
  dsaam::Time lead_us = 0;
};

/// Told the wall time [s] of each fleet plan, for the mission's timing breakdown only: no
/// result depends on it.
using PlannerWallTimeProbe = std::function<void(double wall_s)>;

/// Declares gs/planner's flows on `node`, calling `planner` (which must outlive the run):
///  - model in, into FleetPlanner::set_model();
///  - each state flow in, into FleetPlanner::set_state();
///  - each plan flow out every plan period from start_us, observation flows: the plan of
///    time T starts at T + lead_us and follows the model and the states of T; its utime
///    (when it was published) is T. The fleet is planned once per period, by whichever
///    plan flow's producer runs first at T; the others take their UAV's part of the same
///    joint plan. Until the planner is ready (a model and a UAV's state received), the
///    plans are empty (num_slices = 0, plan_id = -1), which the firmware refuses as
///    malformed and so keeps flying what it flies; so is the plan of a UAV of which no
///    state was received yet (FleetPlanner::plan).
/// @throws dsaam::TopologyError on a duplicate flow; std::invalid_argument if the flows
/// do not name one state and one plan flow per UAV of `planner`.
void wire_planner(dsaam::Node& node, FleetPlanner& planner, const PlannerFlows& flows,
                  const PlannerTiming& timing = {}, PlannerWallTimeProbe probe = {});

}  // namespace skyobs::planner
