// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/errmodel_dataset.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "skyobs/sim/missions/crop_mission.hpp"
#include "skyobs/sim/missions/crop_mission_file.hpp"
#include "skyobs/sim/random/rng.hpp"
#include "skyobs/util/atomic_file.hpp"

namespace skyobs::mission {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using util::write_file_atomically;

constexpr const char* kRunRecord = "dataset_run.json";  // written last: the run is complete

// The area's name: the mission file's `mission`, which names the dataset's graphs.
std::string area_name(const CropMissionFile& file) {
  if (file.mission.name.empty()) {
    throw std::invalid_argument(file.path +
                                ": mission: missing key (the area's name, for the graphs)");
  }
  return file.mission.name;
}

json to_json(const ErrmodelDatasetRun& r) {
  return {{"index", r.index},
          {"area", r.area},
          {"mission_file", r.mission_file},
          {"overlap", r.overlap},
          {"turn_radius", r.turn_radius},
          {"seed", r.seed},
          {"graphs", r.graphs},
          {"keyframes", r.keyframes},
          {"ate_rmse_m", r.ate_rmse_m}};
}

// A number of a report, or NaN when it is absent or null (e.g. no ATE for too few keyframes).
double number_or(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

// A run a previous call completed, if its record and every graph it lists are there.
bool read_completed_run(const fs::path& run_dir, const fs::path& out_dir, ErrmodelDatasetRun* run) {
  std::ifstream in(run_dir / kRunRecord);
  if (!in) return false;
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.contains("graphs") || !j.contains("keyframes")) return false;
  std::vector<std::string> graphs = j["graphs"].get<std::vector<std::string>>();
  for (const std::string& g : graphs) {
    if (!fs::exists(out_dir / g)) return false;
  }
  run->graphs = std::move(graphs);
  run->keyframes = j["keyframes"].get<int>();
  run->ate_rmse_m = number_or(j, "ate_rmse_m");
  run->resumed = true;
  return true;
}

}  // namespace

void ErrmodelDatasetOptions::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("errmodel dataset: " + what);
  };
  if (mission_files.empty()) fail("no mission file");
  if (runs < 1) fail(fmt::format("runs = {}: expected at least 1", runs));
  if (!(overlap_min > 0.0 && overlap_min <= overlap_max && overlap_max < 1.0)) {
    fail(fmt::format("overlap range [{}, {}]: expected 0 < min <= max < 1", overlap_min,
                     overlap_max));
  }
  if (!(radius_min > 0.0 && radius_min <= radius_max)) {
    fail(fmt::format("radius range [{}, {}] m: expected 0 < min <= max", radius_min, radius_max));
  }
  if (!(max_duration_s > 0.0)) fail(fmt::format("max duration {} s: expected > 0", max_duration_s));
  if (snapshot_every < 2)
    fail(fmt::format("snapshot every {} keyframes: expected >= 2", snapshot_every));
  if (jobs < 1) fail(fmt::format("jobs = {}: expected at least 1", jobs));
  if (out_dir.empty()) fail("no output directory");
}

namespace {

const std::string& mission_file(const ErrmodelDatasetOptions& options, int index) {
  return options.mission_files[static_cast<std::size_t>(index) % options.mission_files.size()];
}

// The parameters of run `index`, whose mission file is `file`.
ErrmodelDatasetRun run_parameters(const ErrmodelDatasetOptions& options, int index,
                                  const CropMissionFile& file) {
  ErrmodelDatasetRun run;
  run.index = index;
  run.mission_file = mission_file(options, index);
  run.area = area_name(file);
  sim::Rng rng(math::derive_seed(options.seed, fmt::format("errmodel-dataset/run{}", index)));
  run.overlap = rng.uniform(options.overlap_min, options.overlap_max);
  run.turn_radius = rng.uniform(options.radius_min, options.radius_max);
  run.seed = math::derive_seed(options.seed, fmt::format("errmodel-dataset/run{}/mission", index));
  return run;
}

}  // namespace

ErrmodelDatasetRun errmodel_dataset_run_parameters(const ErrmodelDatasetOptions& options,
                                                   int index) {
  return run_parameters(options, index, load_crop_mission_file(mission_file(options, index)));
}

namespace {

// Flies run k (or finds it done) into out_dir; `progress` is called under `progress_mutex`.
ErrmodelDatasetRun fly_run(const ErrmodelDatasetOptions& options, int k,
                           std::mutex* progress_mutex) {
  const fs::path out_dir(options.out_dir);
  // Read once: the area's name, and the mission the run flies.
  const CropMissionFile file = load_crop_mission_file(mission_file(options, k));
  ErrmodelDatasetRun run = run_parameters(options, k, file);
  const fs::path run_dir = out_dir / "runs" / fmt::format("run{:03d}", k);
  const bool done = read_completed_run(run_dir, out_dir, &run);
  if (options.progress) {
    const std::lock_guard<std::mutex> lock(*progress_mutex);
    options.progress(k, run.area, done);
  }
  if (done) return run;
  fs::remove_all(run_dir);  // an interrupted run starts again from nothing
  CropMissionOptions crop;
  crop.config_path = run.mission_file;
  crop.overlap = run.overlap;
  crop.turn_radius = run.turn_radius;
  crop.seed = run.seed;
  crop.max_duration_s = options.max_duration_s;
  crop.snapshot_every = options.snapshot_every;
  crop.hessian_baseline = options.hessian_baseline;
  crop.out_dir = run_dir.string();
  CropRunResult result;
  try {
    result = run_crop_mission(crop, file);
  } catch (const std::exception& e) {
    throw std::runtime_error(
        fmt::format("errmodel dataset: run {} ({}, overlap {:.3f}, radius {:.1f} m, "
                    "seed {}): {}",
                    k, run.mission_file, run.overlap, run.turn_radius, run.seed, e.what()));
  }
  write_crop_outputs(run_dir.string(), result);
  for (const CropSnapshot& s : result.snapshots) {
    const std::string name =
        fmt::format("{}_run{:03d}_{}", run.area, k, fs::path(s.path).filename().string());
    fs::rename(s.path, out_dir / name);
    run.graphs.push_back(name);
  }
  run.keyframes =
      result.report.contains("keyframes") && result.report["keyframes"].is_number_integer()
          ? result.report["keyframes"].get<int>()
          : 0;
  run.ate_rmse_m = number_or(result.report, "ate_rmse_m");
  write_file_atomically(run_dir / kRunRecord, to_json(run).dump(1) + "\n");
  return run;
}

}  // namespace

std::vector<ErrmodelDatasetRun> make_errmodel_dataset(const ErrmodelDatasetOptions& options) {
  options.validate();
  const fs::path out_dir(options.out_dir);
  fs::create_directories(out_dir / "runs");
  // Workers take the runs in index order; each run writes only its own files, so the
  // result does not depend on which worker flew it or when.
  std::vector<ErrmodelDatasetRun> runs(static_cast<std::size_t>(options.runs));
  std::vector<std::exception_ptr> failures(static_cast<std::size_t>(options.runs));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  auto work = [&] {
    for (int k = next++; k < options.runs && !failed; k = next++) {
      try {
        runs[static_cast<std::size_t>(k)] = fly_run(options, k, &progress_mutex);
      } catch (...) {
        failures[static_cast<std::size_t>(k)] = std::current_exception();
        failed = true;  // no new run starts; those under way finish
      }
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < std::min(options.jobs, options.runs); ++j) workers.emplace_back(work);
  work();
  for (std::thread& w : workers) w.join();
  for (const std::exception_ptr& f : failures) {
    if (f) std::rethrow_exception(f);
  }
  json all = json::array();
  for (const ErrmodelDatasetRun& r : runs) all.push_back(to_json(r));
  const json dataset = {
      {"seed", options.seed},
      {"overlap", {options.overlap_min, options.overlap_max}},
      {"turn_radius", {options.radius_min, options.radius_max}},
      {"snapshot_every", options.snapshot_every},
      {"max_duration_s",
       std::isfinite(options.max_duration_s) ? json(options.max_duration_s) : json(nullptr)},
      {"runs", all}};
  write_file_atomically(out_dir / "runs" / "dataset.json", dataset.dump(1) + "\n");
  return runs;
}

}  // namespace skyobs::mission
