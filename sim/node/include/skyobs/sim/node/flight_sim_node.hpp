// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "dsaam/node.hpp"
#include "dsaam/time.hpp"
#include "skyobs/sim/node/flight_sim.hpp"

namespace skyobs::sim {

/// Flow names of one UAV's simulated flight (docs/architecture.md, data flows of the cloud
/// mission).
struct FlightSimFlows {
  std::string actuators;  ///< in:  actuator_command_t from firmware[i] (an observation flow)
  std::string sensors;    ///< out: aircraft_sensors_t to firmware[i]
  std::string truth;      ///< out: aircraft_state_t, the truth; empty: not published

  /// The default names, matching firmware::FirmwareFlows::for_uav(): "firmware<i>/actuators",
  /// "flight<i>/sensors", "flight<i>/truth".
  static FlightSimFlows for_uav(int uav_id);
};

/// Periods of the simulated flight's outputs.
struct FlightSimTiming {
  dsaam::Time sensor_period_us = 100000;  ///< [us] sensors every 0.1 s (docs/architecture.md)
  dsaam::Time truth_period_us = 100000;   ///< [us] truth for the recorder and the report
  dsaam::Time start_us = 0;               ///< [us] first sensors and truth messages
};

/// Declares the flight's flows on `node`, calling `sim` (which must outlive the run):
///  - actuators in, into FlightSim::on_actuators();
///  - sensors and truth out, prediction flows from start_us: the readings of time T are
///    those of the truth flown up to T with the commands consumed before T, so the firmware
///    may answer them with the command of T on its observation flow (thesis 2.6.2) without
///    a cycle of observation flows.
/// @throws dsaam::TopologyError on a duplicate flow.
void wire_flight_sim(dsaam::Node& node, FlightSim& sim, const FlightSimFlows& flows,
                     const FlightSimTiming& timing = {});

}  // namespace skyobs::sim
