// SPDX-License-Identifier: MIT
#pragma once
// The live ground station: the cloud mission's mapper and planner (CloudStation), paced at
// wall time, against vehicles that speak plain LCM (see live_inbox.hpp for what it takes
// from them). It links no simulator.
//
// Under DSAAM, in one process:
//
//   live     the boundary: every tick (0.1 s) takes from the inbox the messages stamped
//            before the tick and emits them on event flows firmware<i>/state and
//            firmware<i>/wind_sample, at the tick's time; a message that arrives after its
//            tick was served is late, dropped and counted (the drop_late rule at the
//            boundary: nothing downstream waits for a vehicle). Its periodic flow
//            live/status (mission_status_t, one per tick) is the station's clock.
//   mapper   as in the simulated mission
//   planner  as in the simulated mission, each plan of time T starting at T + plan lead
//
// Station time t is wall time epoch + t; the nodes perform the events of t at wall time
// epoch + t + tolerance, so that a vehicle's message has `tolerance` to arrive. Each plan
// is published on planner/plan<i> (utime and start_utime in microseconds since the Unix
// epoch, signed with the link key if one is given) as soon as the planner emits it; for the
// operator's view (skyobs bridge_ros, rviz), every model on mapper/gp_model and the status
// once a second on live/status (its message names the stale vehicles), in the same clock.
//
// Every live run is a log: DIR/log.lcm holds every DSAAM flow of the station (what it took
// from the vehicles, at the times it gave them, and what it published), written as the run
// goes (a run that dies leaves it up to a replan period or so before), so that
// `skyobs replay DIR/log.lcm` gives every model and plan again, bit for bit; DIR/timing.json
// the plan latencies and the late and refused messages; DIR/mission.yaml the configuration.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "skyobs/link/link_signing.hpp"
#include "skyobs/mission/cloud_config.hpp"

namespace skyobs::station {

struct LiveStationOptions {
  mission::CloudMissionConfig config;  ///< its num_uavs is the fleet (firmware0..)
  std::string lcm_url;                 ///< where the vehicles speak
  std::optional<link::LinkKey> key;    ///< sign and verify every live message; null: plain
  std::string out_dir = "out/station";
  double tick_s = 0.1;         ///< [s] the boundary's period
  double tolerance_s = 0.25;   ///< [s] how long after its stamp a message is still taken
  double plan_lead_s = 2.0;    ///< [s] a plan of time T starts at T + plan_lead_s
  double stale_after_s = 3.0;  ///< [s] a vehicle silent this long is stale
  double duration_s = 0.0;     ///< [s] of station time; 0: until stopped
};

/// What a live run did (its figures are in DIR/timing.json too).
struct LiveStationResult {
  std::int64_t stop_us = 0;  ///< [us, station time] no event at or after it
  int plans_sent = 0;        ///< fleet plans published (every vehicle's)
  double wall_s = 0.0;
  std::string log_path, timing_path;
};

class LiveStation {
 public:
  /// Opens the LCM URL and checks the options. @throws std::invalid_argument naming what is
  /// wrong (a URL that cannot be opened, a tolerance, lead or tick out of range).
  explicit LiveStation(LiveStationOptions options);
  ~LiveStation();
  LiveStation(const LiveStation&) = delete;
  LiveStation& operator=(const LiveStation&) = delete;

  /// Runs until `stop` is non-zero (util::interrupt_flag(): the SIGINT or SIGTERM received)
  /// or for duration_s, then
  /// writes the log, the timing and the configuration. Prints a status line per replan
  /// period and what changes (a vehicle stale or back, the first refusal of each kind) on
  /// `status`. A station runs once. @throws what the run or the output throws.
  LiveStationResult run(const std::atomic<int>& stop, std::ostream& status);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skyobs::station
