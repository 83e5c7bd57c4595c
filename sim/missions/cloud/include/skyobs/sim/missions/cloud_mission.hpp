// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/node.hpp"
#include "dsaam/time.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/sim/wind/wind_field.hpp"
#include "skyobs/station/cloud_station.hpp"

namespace skyobs::sim {
class FlightSim;
}
namespace skyobs::firmware {
class Firmware;
struct FirmwareLink;
}  // namespace skyobs::firmware

namespace skyobs::mission {

using station::GroundStationWallTimes;

/// The cloud mission of thesis 1.4 as DSAAM nodes (docs/architecture.md, data flows of the cloud
/// mission), for any transport:
///
///   flight<i>   sim::FlightSim:        firmware<i>/actuators -> flight<i>/sensors, flight<i>/truth
///   firmware<i> firmware::Firmware:    flight<i>/sensors, planner/plan<i> ->
///                                      firmware<i>/actuators, /wind_sample, /state
///   mapper      mapper::WindMapper:    firmware<i>/wind_sample -> mapper/gp_model
///   planner     planner::FleetPlanner: mapper/gp_model, firmware<i>/state -> planner/plan<i>
///
/// The mapper and the planner are the ground station's own (station::CloudStation), as a
/// live station runs them against real vehicles.
/// The mission owns every component (all are cheap to build) so that each process of a
/// one-process-per-node run declares the whole topology, and runs its own node. Every seed
/// derives from the mission seed and the component's name (docs/conventions.md, determinism).
/// Times: sensors, actuators and truth every 0.1 s from 0; wind samples and states every
/// dt from dt; models and plans every replan period from the first replan period. The run
/// stops after the messages of t = duration, so the mission covers [0, duration].
class CloudMission {
 public:
  /// @throws std::invalid_argument on a bad config or wind field.
  explicit CloudMission(const CloudMissionConfig& config);
  ~CloudMission();
  CloudMission(const CloudMission&) = delete;
  CloudMission& operator=(const CloudMission&) = delete;

  const CloudMissionConfig& config() const { return config_; }
  /// The true wind (the sim's; the report's reference).
  const std::shared_ptr<const sim::WindField>& wind() const { return wind_; }
  /// The initial headings [rad] actually flown (drawn from the seed unless configured).
  const std::vector<double>& headings() const { return headings_; }

  /// Node names in declaration order: flight0.., firmware0.., mapper, planner (no mapper and
  /// planner when live).
  std::vector<std::string> node_names() const;
  /// Declares the flows of the node called `node.name()` (one of node_names()).
  /// @throws std::invalid_argument for another name; dsaam::TopologyError if declared twice.
  void declare(dsaam::Node& node);
  /// Run stop time [us]: just after the messages of t = duration.
  dsaam::Time stop_utime() const;
  /// Timestamps of the plans [us] (and of the models): replan period, 2 x, ... <= duration.
  std::vector<dsaam::Time> plan_times() const;

  GroundStationWallTimes& wall_times() { return station_->wall_times(); }

  /// The mission's vehicles only (flight<i>, firmware<i>), flying against a live ground
  /// station (skyobs station --live): each firmware's plan, wind_sample and state go over its
  /// link (set_firmware_link) instead of DSAAM flows. Call before declare(); every process of
  /// the run must (the topology differs).
  void fly_live() { live_ = true; }
  bool live() const { return live_; }
  /// The link of firmware<i> in a live run, which must outlive it; without one that firmware
  /// reports to nobody and gets no plan. @throws std::out_of_range for another i.
  void set_firmware_link(int i, const firmware::FirmwareLink* link);

 private:
  CloudMissionConfig config_;
  std::shared_ptr<const sim::WindField> wind_;
  std::vector<double> headings_;
  std::vector<std::unique_ptr<sim::FlightSim>> flights_;
  std::vector<std::unique_ptr<firmware::Firmware>> firmwares_;
  std::unique_ptr<station::CloudStation> station_;
  bool live_ = false;
  std::vector<const firmware::FirmwareLink*> links_;
};

}  // namespace skyobs::mission
