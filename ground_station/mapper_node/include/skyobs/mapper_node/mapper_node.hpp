// SPDX-License-Identifier: MIT
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dsaam/node.hpp"
#include "dsaam/time.hpp"
#include "skyobs/mapper_node/wind_mapper.hpp"

namespace skyobs::mapper {

/// Flow names of gs/mapper (data flow of the cloud mission: docs/architecture.md).
struct MapperFlows {
  std::vector<std::string> wind_samples;  ///< in:  wind_sample_t, one flow per UAV
  std::string model;                      ///< out: gp_model_t, to gs/planner

  /// The default names for a fleet of num_uavs: "firmware<i>/wind_sample" (as
  /// firmware::FirmwareFlows::for_uav()) and "mapper/gp_model".
  static MapperFlows for_fleet(int num_uavs);
};

/// Period of the model output: 10 s, the re-planning period of thesis 1.4.1.3.
struct MapperTiming {
  dsaam::Time model_period_us = 10000000;  ///< [us]
  dsaam::Time start_us = 10000000;         ///< [us] first model
};

/// Told the wall time [s] of each model step (hyperparameter learning + snapshot), for the
/// mission's timing breakdown only: no result depends on it.
using MapperWallTimeProbe = std::function<void(double wall_s)>;

/// Declares the mapper's flows on `node`, each calling `mapper` (which must outlive the run):
///  - every wind sample flow in; the samples of a period go into WindMapper::add_sample() at
///    the model step, in time order (ties in the order the flows are given), whatever the
///    order the flows delivered them in;
///  - model out every model period from start_us, a prediction flow: the model of time T
///    learns its hyperparameters from, and carries, the samples of timestamps before T.
/// @throws dsaam::TopologyError on a duplicate flow.
void wire_mapper(dsaam::Node& node, WindMapper& mapper, const MapperFlows& flows,
                 const MapperTiming& timing = {}, MapperWallTimeProbe probe = {});

}  // namespace skyobs::mapper
