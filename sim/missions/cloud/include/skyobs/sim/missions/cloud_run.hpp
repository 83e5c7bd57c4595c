// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dsaam/executor.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/peer_runtime.hpp"
#include "dsaam/time.hpp"
#include "dsaam/timing.hpp"
#include "dsaam/topology.hpp"
#include "dsaam/transport_registry.hpp"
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
  /// A paced run's timing against the wall clock (factor 0 when not paced): every node's
  /// in process, this node's in a process of one node.
  dsaam::TimingStats timing;
  /// [us] The time the run was stopped before its end (its stop flag), else kTimeMax; and
  /// whether the log is then exactly that of a mission of that duration.
  dsaam::Time stopped_at = dsaam::kTimeMax;
  bool stop_exact = true;
};

/// The mission's validated topology (every node declared on scratch nodes).
dsaam::Topology cloud_topology(CloudMission& mission);

/// Runs the whole mission in this process over DSAAM's in-process transport, recording
/// every flow through a passive tap. A mission runs once.
/// @throws dsaam::TopologyError, dsaam::ContractError, dsaam::NodeError.
/// `pacing`: off (as fast as possible) by default; paced, the same bits when nothing is late.
/// `stop_flag`: when it becomes non-zero (SIGINT, SIGTERM: util::interrupt_flag()), the run
/// ends at the next whole second of simulation time past every node (stopped_at).
CloudRunOutput run_cloud_in_process(CloudMission& mission,
                                    dsaam::Executor executor = dsaam::Executor::kThreads,
                                    const ProgressFn& progress = {},
                                    const dsaam::PacingOptions& pacing = {},
                                    const std::atomic<int>* stop_flag = nullptr);

/// Runs one node of the mission in this process (one process per node) over a transport of
/// the registry (dsaam/transports.hpp) set up by `transport`, with the peers' `timing` (and
/// its pacing, which every process of the run must share),
/// recording the flows it emits; merging every node's part with merge_parts() gives the log
/// of the in-process run, byte for byte, whatever the transport.
/// @throws std::invalid_argument for an unknown node; whatever the transport throws (a
///   medium it cannot open, a missing or dead peer, named).
/// `stream_path`, when not empty: the node's flows are also written there as it goes (about
/// every half second of wall time, each time every event before the least `next` of its
/// flows, flushed), so that a process that dies leaves the log of what it emitted
/// (merge_partial_parts); the file is removed when the run ends.
CloudRunOutput run_cloud_node(CloudMission& mission, const std::string& node,
                              const dsaam::TransportConfig& transport,
                              const dsaam::PeerOptions& timing, const ProgressFn& progress = {},
                              const std::string& stream_path = {});

/// The partial logs the nodes of a run that failed streamed (run_cloud_node's stream_path),
/// cut at one time C so that every node's events before C are all there: C is the least,
/// over the parts, of the last time a part holds (a part holds all its events up to its
/// last one). @return the merged events before C, in canonical order, and C [us] in `*cut`
/// (0 and nothing when a part is missing or empty).
std::vector<LogEvent> merge_partial_parts(const dsaam::Topology& topology,
                                          const std::vector<std::string>& paths, dsaam::Time* cut);

/// The parts of a one-process-per-node run, merged into canonical order.
std::vector<LogEvent> merge_parts(const dsaam::Topology& topology,
                                  std::vector<std::vector<LogEvent>> parts);

}  // namespace skyobs::mission
