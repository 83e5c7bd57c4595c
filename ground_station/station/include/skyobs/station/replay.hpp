// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"

namespace skyobs::station {

/// What a replay found.
struct ReplayResult {
  bool identical = false;        ///< every recorded model and plan reproduced, bit for bit
  std::string first_difference;  ///< empty when identical: flow, time and what differs
  int models_compared = 0;
  int plans_compared = 0;
  std::vector<mission::LogEvent> log;  ///< what the fresh ground station emitted (canonical order)
};

/// Hardware-in-the-loop style replay of a recorded cloud mission or live station run: the
/// onboard flows of the log (firmware<i>/wind_sample, firmware<i>/state, with their recorded
/// DSAAM times) feed a fresh ground station (the mapper and planner of this build,
/// configured by `config`) under DSAAM time, as fast as it goes, and every model and plan it
/// emits is compared with the recorded one. A live station's log (it has live/status) is fed
/// as the station's boundary node fed it: live/status at its ticks, each vehicle's messages
/// on event flows at the tick they were taken at, to the last tick; the plan lead is the
/// recorded plans' (start_utime - time). The replay stops at the first difference, which it
/// names. It links no simulator: new ground-station code replays against old recordings.
/// @throws std::invalid_argument if the log lacks the onboard flows of the config's fleet.
ReplayResult replay_ground_station(const mission::CloudMissionConfig& config,
                                   const std::vector<mission::LogEvent>& log);

}  // namespace skyobs::station
