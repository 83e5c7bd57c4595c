// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dsaam/node.hpp"
#include "dsaam/time.hpp"
#include "skyobs/firmware/firmware.hpp"

namespace skyobs::firmware {

/// Flow names of one UAV's firmware (data flow of the cloud mission: docs/architecture.md).
struct FirmwareFlows {
  std::string sensors;      ///< in:  aircraft_sensors_t, from sim/flight[i]
  std::string plan;         ///< in:  control_plan_t, from gs/planner; empty: no plan input
  std::string actuators;    ///< out: actuator_command_t, to sim/flight[i] (observation)
  std::string wind_sample;  ///< out: wind_sample_t, to gs/mapper
  std::string state;        ///< out: aircraft_state_t, to gs/planner

  /// The default names for UAV `uav_id`: "flight<i>/sensors", "planner/plan<i>",
  /// "firmware<i>/actuators", "firmware<i>/wind_sample", "firmware<i>/state".
  static FirmwareFlows for_uav(int uav_id);
};

/// Periods of the firmware's outputs: 0.1 s actuators, 1 s samples and state.
struct FirmwareTiming {
  dsaam::Time actuator_period_us = 100000;  ///< [us]
  dsaam::Time sample_period_us = 1000000;   ///< [us] wind_sample and state
  dsaam::Time start_us = 0;                 ///< [us] first actuator command
};

/// A firmware flying as a live vehicle: its ground station is not a DSAAM node but a link
/// (plain LCM, wall time), so that the same firmware flies the simulated missions and against
/// a live station. Both are called on the node's thread; `epoch_us` is the wall time of the
/// node's time 0 [us since the Unix epoch] (its pacer's; 0 when not paced).
struct FirmwareLink {
  /// Every sample period (at the first actuator step at or after it): the state and the
  /// wind sample the DSAAM outputs would carry, to send to the station.
  std::function<void(std::int64_t epoch_us, dsaam::Time t, const aircraft_state_t& state,
                     const wind_sample_t& sample)>
      report;
  /// At every actuator step t: the plans that arrived since the last step, their times
  /// still in wall time; each goes to Firmware::on_plan() with `now` = t, after its times
  /// are mapped to the node's by epoch_us. What arrives when is the wall clock's: a vehicle's
  /// flight is not repeatable, the station's log of it is.
  std::function<std::vector<control_plan_t>(std::int64_t epoch_us, dsaam::Time t)> poll;
  /// Optional: the firmware's verdict on each plan poll() gave, with the executor's message
  /// ("plan 7 accepted: ...", "plan 8 refused: starts at ... in the past of ...").
  std::function<void(const control_plan_t& plan, PlanStatus status, const char* message)> verdict;
};

/// Declares the firmware's flows on `node`, each one calling `firmware` (which must outlive
/// the run):
///  - sensors in, consumed in order into Firmware::on_sensors();
///  - plan in (if named), into Firmware::on_plan() with the message's DSAAM time as "now";
///  - actuators out every actuator period from start_us, an observation flow, so the command
///    of time T follows the readings of T (thesis 2.6.2);
///  - wind_sample and state out every sample period from start_us + sample_period_us,
///    prediction flows (the planner's plan flow back is the observation one, so there is no
///    observation cycle): they carry what is known before the readings of their time.
/// With a `link` (which must outlive the run), the flows left empty (plan, wind_sample,
/// state) go over the link instead.
/// @throws dsaam::TopologyError on a duplicate flow.
void wire_firmware(dsaam::Node& node, Firmware& firmware, const FirmwareFlows& flows,
                   const FirmwareTiming& timing = {}, const FirmwareLink* link = nullptr);

}  // namespace skyobs::firmware
