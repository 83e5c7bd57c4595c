// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace skyobs::mission {

/// The error model's training data (thesis 3.5.1): crop missions over the mission areas with
/// the lateral overlap drawn in [30, 90] % and the turn radius in [35, 50] m, each writing a
/// snapshot of its covisibility graph every 100 new keyframes (and at its end).
struct ErrmodelDatasetOptions {
  /// The areas (launch/missions/crop_*.yaml); run k flies area k mod size(). Held-out
  /// evaluation groups the graphs by their area (the snapshot's "mission" field).
  std::vector<std::string> mission_files;
  int runs = 10;
  std::uint64_t seed = 1;                       ///< draws every run's overlap, radius and gust seed
  double overlap_min = 0.3, overlap_max = 0.9;  ///< [-]
  double radius_min = 35.0, radius_max = 50.0;  ///< [m]
  /// [s] stop each flight then (a small dataset for tests); infinity: the whole coverage.
  double max_duration_s = std::numeric_limits<double>::infinity();
  int snapshot_every = 100;      ///< [keyframes]
  bool hessian_baseline = true;  ///< snapshots carry the Hessian baseline (crop_graph_sample)
  /// Runs flown at once, each on its own threads (a run's SLAM keeps one core busy, its
  /// camera about half of another). The graphs do not depend on it, byte for byte.
  int jobs = 1;
  /// Output directory: the graphs as DIR/<area>_run<NNN>_snapshot_<MMM>.json (a dataset
  /// directory for `errmodel train|eval`), each run's crop outputs in DIR/runs/run<NNN>/,
  /// and DIR/runs/dataset.json listing the runs (not in DIR: every DIR/*.json is a graph).
  std::string out_dir;
  /// Told when a run starts (index, area, and whether it was already done); with jobs > 1
  /// from the worker threads, one call at a time.
  std::function<void(int run, const std::string& area, bool done_before)> progress;

  /// @throws std::invalid_argument naming the option when a value is out of range.
  void validate() const;
};

/// One run of the dataset.
struct ErrmodelDatasetRun {
  int index = 0;
  std::string area;  ///< the mission's name (its file's `mission` key)
  std::string mission_file;
  double overlap = 0.0;             ///< [-]
  double turn_radius = 0.0;         ///< [m]
  std::uint64_t seed = 0;           ///< the mission seed (gusts)
  std::vector<std::string> graphs;  ///< file names in out_dir
  int keyframes = 0;
  double ate_rmse_m = 0.0;  ///< [m] NaN when the run's report has none
  bool resumed = false;     ///< found done in out_dir, not flown again
};

/// The parameters of run `index` (the same whatever the number of runs, so a dataset can be
/// extended): area, overlap, radius and seed drawn from (seed, index) only.
ErrmodelDatasetRun errmodel_dataset_run_parameters(const ErrmodelDatasetOptions& options,
                                                   int index);

/// Flies the runs, `jobs` at a time (each also uses a thread per DSAAM node), skipping
/// those a previous call completed (a run is complete once its graphs are in out_dir and its
/// run folder holds dataset_run.json, written last: an interrupted dataset resumes), and
/// writes runs/dataset.json. Same options, same graph files, byte for byte, whatever `jobs`.
/// @throws std::invalid_argument on bad options; what run_crop_mission throws, naming the run
///   (with jobs > 1, the lowest-numbered failed run's, once the runs under way are done).
std::vector<ErrmodelDatasetRun> make_errmodel_dataset(const ErrmodelDatasetOptions& options);

}  // namespace skyobs::mission
