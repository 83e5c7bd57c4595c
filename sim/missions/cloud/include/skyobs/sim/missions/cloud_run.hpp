// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dsaam/executor.hpp"
#include "dsaam/lcm/lcm_transport.hpp"
#include "dsaam/time.hpp"
#include "dsaam/topology.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/sim/missions/cloud_mission.hpp"

namespace skyobs::mission {

/// Called (from a tap's thread) at each plan the planner emits, with its timestamp [us].
using ProgressFn = std::function<void(dsaam::Time plan_utime)>;

/// What a run produced. Only `log` is a simulation result; the rest is for timing.json.
struct CloudRunOutput {
  std::vector<LogEvent> log;  ///< every flow, canonical order (FlowRecorder)
  GroundStationWallTimes ground_station;
  double wall_s = 0.0;         ///< [s] the DSAAM run
  std::uint64_t messages = 0;  ///< messages emitted
};

/// The mission's validated topology (every node declared on scratch nodes).
dsaam::Topology CloudTopology(CloudMission& mission);

/// Runs the whole mission in this process over DSAAM's in-process transport, recording
/// every flow through a passive tap. A mission runs once.
/// @throws dsaam::TopologyError, dsaam::ContractError, dsaam::NodeError.
CloudRunOutput RunCloudInProcess(CloudMission& mission,
                                 dsaam::Executor executor = dsaam::Executor::kThreads,
                                 const ProgressFn& progress = {});

/// How the nodes of a one-process-per-node run talk: LCM over UDP multicast, or Cyclone
/// DDS (when this build has it: CloudDdsAvailable()). Both give the bits of the in-process
/// run.
struct NodeTransportOptions {
  enum class Kind { kLcm, kDds };
  Kind kind = Kind::kLcm;
  dsaam::lcm::LcmOptions lcm;     ///< kLcm: URL and timeouts
  std::uint32_t dds_domain = 0;   ///< kDds: DDS domain id, one per run (0-230)
  double start_timeout_s = 30.0;  ///< kDds: wait this long for every peer at start
  double peer_timeout_s = 30.0;   ///< kDds: a peer silent this long has died
};

/// True when this build has the DDS transport (Cyclone DDS was found).
bool CloudDdsAvailable();

/// Runs one node of the mission in this process over `transport` (one process per node),
/// recording the flows it emits; merging every node's part with MergeParts() gives the log
/// of the in-process run, byte for byte.
/// @throws std::invalid_argument for an unknown node; std::runtime_error for DDS in a build
///   without it; whatever the transport's run throws (a missing or dead peer, named).
CloudRunOutput RunCloudNode(CloudMission& mission, const std::string& node,
                            const NodeTransportOptions& transport, const ProgressFn& progress = {});

/// The parts of a one-process-per-node run, merged into canonical order.
std::vector<LogEvent> MergeParts(const dsaam::Topology& topology,
                                 std::vector<std::vector<LogEvent>> parts);

}  // namespace skyobs::mission
