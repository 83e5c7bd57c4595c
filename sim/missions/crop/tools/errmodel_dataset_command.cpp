// SPDX-License-Identifier: MIT
// `skyobs errmodel dataset`: flies crop missions into a dataset directory for `skyobs
// errmodel train|crossval|eval` (skyobs::mission::make_errmodel_dataset: overlap 30-90 %, turn
// radius 35-50 m, a snapshot every 100 keyframes). `skyobs errmodel` runs this executable
// (skyobs-errmodel-dataset) for its `dataset` subcommand: the error model belongs to the
// ground station, flying missions to the simulation.
//   skyobs errmodel dataset --out DIR [--runs 20 --max-duration 150 --jobs 2 --seed S
//                           --missions FILE,...]
#include <cstddef>
#include <exception>
#include <string>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "skyobs/sim/missions/errmodel_dataset.hpp"
#include "skyobs/util/process.hpp"

namespace {

int command_main(int argc, char** argv) {
  CLI::App app{"skyobs errmodel dataset: fly crop missions into a dataset directory"};
  app.name("skyobs errmodel dataset");
  skyobs::mission::ErrmodelDatasetOptions options;
  for (const char* area : {"boustrophedon", "hammer", "irregular", "l_shape", "ring"}) {
    options.mission_files.push_back(
        fmt::format("{}/launch/missions/crop_{}.yaml", SKYOBS_SOURCE_DIR, area));
  }
  // The default dataset: 20 runs, four per area, each the first 150 s of its coverage (about
  // 130 keyframes: the first turn and the start of the next leg), two at a time; under an
  // hour on a 2-core machine (docs/results/error_model.md).
  options.runs = 20;
  options.max_duration_s = 150.0;
  options.jobs = 2;
  app.add_option("--runs", options.runs, "number of crop missions")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--jobs", options.jobs, "runs flown at once (same graphs whatever)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--out", options.out_dir, "dataset directory")->required();
  app.add_option("--seed", options.seed, "draws each run's overlap, radius, gusts")
      ->capture_default_str();
  app.add_option("--missions", options.mission_files,
                 "the areas, flown in turn (default: launch/missions/crop_*.yaml)")
      ->delimiter(',');
  app.add_option("--max-duration", options.max_duration_s,
                 "[s] stop every flight then; inf: the whole coverage")
      ->capture_default_str();
  app.add_option("--snapshot-every", options.snapshot_every, "[keyframes]")->capture_default_str();
  app.add_flag("!--no-baseline", options.hessian_baseline,
               "graphs without the Hessian baseline (faster; eval then scores the model only)");
  CLI11_PARSE(app, argc, argv);

  options.progress = [&options](int run, const std::string& area, bool done) {
    fmt::print(stderr, "errmodel dataset: run {}/{} {}{}\n", run + 1, options.runs, area,
               done ? " (done before)" : "");
  };
  const auto runs = skyobs::mission::make_errmodel_dataset(options);
  std::size_t graphs = 0;
  for (const auto& r : runs) {
    fmt::print(
        "run {:3d} {:<20} overlap {:.2f} radius {:4.1f} m: {:4d} keyframes, ATE {:.3f} m, "
        "{} graphs{}\n",
        r.index, r.area, r.overlap, r.turn_radius, r.keyframes, r.ate_rmse_m, r.graphs.size(),
        r.resumed ? " (done before)" : "");
    graphs += r.graphs.size();
  }
  fmt::print("wrote {} graphs of {} runs to {}\n", graphs, runs.size(), options.out_dir);
  return graphs > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("errmodel", command_main, argc, argv, 1);
}
