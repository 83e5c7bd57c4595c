// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "dsaam/executor.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/peer_options.hpp"
#include "dsaam/timing.hpp"
#include "dsaam/transport_registry.hpp"
#include "skyobs/sim/missions/crop_mission_file.hpp"
#include "skyobs/slam/monocular_slam.hpp"

namespace skyobs::mission {

/// What to fly and how: a crop mission file (launch/missions/crop_*.yaml) and the overrides
/// of `skyobs crop` (and of the error-model dataset runs of thesis 3.5.1: overlap 30-90 %,
/// turn radius 35-50 m).
struct CropMissionOptions {
  std::string config_path;            ///< mission YAML
  std::optional<double> overlap;      ///< [-] replaces coverage.overlap
  std::optional<double> turn_radius;  ///< [m] replaces coverage.turn_radius
  /// Replaces the mission's seed, from which the gusts are drawn (the ground texture keeps
  /// its own seed, ground.seed: the area stays the same field).
  std::optional<std::uint64_t> seed;
  double max_duration_s = std::numeric_limits<double>::infinity();  ///< [s] stop the flight then
  double l1_distance = 25.0;  ///< [m] L1 of the path follower (firmware default)
  /// Where the error-model snapshots go (DIR/snapshots/snapshot_NNN.json); empty: none.
  std::string out_dir;
  int snapshot_every = 100;  ///< [keyframes] thesis 3.5.1
  /// Give each snapshot the Hessian baseline (crop_graph_sample): some seconds per
  /// snapshot of a few hundred keyframes (error_model's hessian_baseline_bench).
  bool hessian_baseline = true;
  /// [keyframes] larger snapshots go without the baseline (and say so): its dense inverse
  /// grows as n^3 (2.3 s measured at 500 keyframes; by n^3 some 20 s at 1000 and 20 min at
  /// 4000, the size of a whole ring, which makes a snapshot every 100 keyframes).
  int hessian_baseline_max_keyframes = 1000;
  dsaam::Executor executor = dsaam::Executor::kThreads;
  /// Real-time mode (off by default): the camera's images and the SLAM's outputs at FACTOR x
  /// wall time; nothing changes in the outputs but timing.json's "realtime".
  dsaam::PacingOptions pacing;
  /// One node per process: run only this node, "camera" or "slam", over `transport` (which
  /// outlives the run), meeting the other at its start barrier; empty: both in this process.
  /// The camera's process gives only its timing; the SLAM's gives everything else.
  std::string node;
  const dsaam::TransportConfig* transport = nullptr;
  /// The peer runtime's timing and identity (crop_run_identity); `pacing` above paces.
  dsaam::PeerOptions peer;
  /// Told after each image [s of sim time] with the keyframes so far: progress display only.
  std::function<void(double t, std::size_t keyframes)> progress;
  /// In process: when it becomes non-zero (SIGINT, SIGTERM: util::interrupt_flag()), the run
  /// ends at the next whole second of simulation time past both nodes (CropRunResult::
  /// stopped_at) and the outputs are those of the part flown.
  const std::atomic<int>* stop_flag = nullptr;

  /// @throws std::invalid_argument naming the option when a value is out of range.
  void validate() const;
};

/// The identity of a crop run for the start barrier of one node per process: the mission
/// file's canonical text (comments and layout do not count) and every option the camera's
/// or the SLAM's results depend on. @throws std::runtime_error if the file cannot be read.
dsaam::RunIdentity crop_run_identity(const CropMissionOptions& options);

/// One error-model snapshot written during the run.
struct CropSnapshot {
  std::string path;           ///< DIR/snapshots/snapshot_NNN.json (error_model::write_graph)
  std::int64_t graph_id = 0;  ///< covisibility_graph_t.graph_id it was taken from
  std::int64_t utime = 0;     ///< [us]
  int keyframes = 0;
  int edges = 0;
  int dropped_edges = 0;  ///< edges whose features could not be computed (see crop_graph_sample)
  int dropped_keyframes =
      0;  ///< keyframes outside the graph's largest component (see crop_graph_sample)
  bool baseline = false;         ///< the snapshot carries the Hessian baseline
  std::string baseline_message;  ///< why not, when asked for
};

/// A keyframe of the final map with its ground truth.
struct CropKeyframe {
  long id = 0;
  std::int64_t utime = 0;                                          ///< [us]
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();          ///< SLAM estimate, map frame M
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();          ///< ground truth
  Eigen::Isometry3d X_WC_aligned = Eigen::Isometry3d::Identity();  ///< estimate on W (Sim3, metres)
};

/// What a crop mission produced.
struct CropRunResult {
  /// Simulation figures (report.json): the same options give the same bytes, except
  /// `frames_per_second`, the one wall-time figure the report carries.
  nlohmann::json report;
  nlohmann::json timing;        ///< wall-time figures (timing.json)
  nlohmann::json graph;         ///< the final covisibility graph for the figure (graph.json)
  dsaam::TimingStats realtime;  ///< a paced run's timing (factor 0 when not paced)
  std::vector<CropKeyframe> keyframes;  ///< final map, by id
  std::vector<CropSnapshot> snapshots;
  /// [us] Where the run was stopped before its end (stop_flag), else kTimeMax; and whether
  /// the outputs are then exactly those of a flight stopped there.
  dsaam::Time stopped_at = dsaam::kTimeMax;
  bool stop_exact = true;
};

/// The whole crop mission (docs/architecture.md, data flows): the coverage plan of the area, the
/// closed- loop flight through the gusts (sim/gusts GuidedPathFlight, flown first: no node depends
/// on it), then over DSAAM (in-process transport) the camera node rendering each image at
/// the camera rate (sim/camera DownCamera) into gs/slam (slam::wire_slam_node), which
/// publishes the keyframes and every snapshot_every keyframes (and at the end) the
/// covisibility graph; each graph also gives an error-model snapshot (crop_graph_sample) in
/// out_dir/snapshots. The report: ATE after Sim3 (Umeyama) alignment and RPE of the final
/// keyframe trajectory, counts, loop closures with the error between each closing
/// keyframe's predecessor and the loop keyframe before and after the correction.
/// @throws std::runtime_error / std::invalid_argument naming the file and key on a bad
///   mission file or option; the DSAAM errors of a broken run.
CropRunResult run_crop_mission(const CropMissionOptions& options);

/// run_crop_mission on a mission file already read (load_crop_mission_file), so that a caller
/// that needs the file first (the error-model dataset, for the area's name) parses it once.
/// @pre `file` is the file at options.config_path.
CropRunResult run_crop_mission(const CropMissionOptions& options, const CropMissionFile& file);

/// Writes timing.json, graph.json, the TUM trajectories (keyframes_slam.tum in M,
/// keyframes_truth.tum in W, keyframes_aligned.tum on W) and, last, report.json into dir,
/// each whole or not at all. `partial` (an interrupted run): all but report.json, and an
/// earlier run's report.json is removed.
/// @throws std::runtime_error when a file cannot be written.
void write_crop_outputs(const std::string& dir, const CropRunResult& result, bool partial = false);

/// One line per figure, for the terminal.
std::string crop_summary(const CropRunResult& result);

}  // namespace skyobs::mission
