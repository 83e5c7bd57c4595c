// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"

namespace skyobs::mission {

/// What a replay found.
struct ReplayResult {
  bool identical = false;        ///< every recorded model and plan reproduced, bit for bit
  std::string first_difference;  ///< empty when identical: flow, time and what differs
  int models_compared = 0;
  int plans_compared = 0;
  std::vector<LogEvent> log;  ///< what the fresh ground station emitted (canonical order)
};

/// Hardware-in-the-loop style replay of a recorded cloud mission: the onboard flows of the
/// log (firmware<i>/wind_sample, firmware<i>/state, with their recorded DSAAM times) feed a
/// fresh ground station (gs/mapper and gs/planner of this build, configured by `config`)
/// under DSAAM time, and every model and plan it emits is compared with the recorded one.
/// The replay stops at the first difference, which it names.
/// @throws std::invalid_argument if the log lacks the onboard flows of the config's fleet.
ReplayResult replay_ground_station(const CloudMissionConfig& config,
                                   const std::vector<LogEvent>& log);

}  // namespace skyobs::mission
