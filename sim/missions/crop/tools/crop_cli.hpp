// SPDX-License-Identifier: MIT
#pragma once
// The options of a crop run on a command line, shared by `skyobs crop` and the crop nodes
// of `skyobs node` (skyobs-node-crop): every process of a run must be given the same, and
// one command hands them on to the other (arguments()).
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dsaam/pacing.hpp"
#include "skyobs/firmware/path_follower.hpp"
#include "skyobs/sim/missions/crop_mission.hpp"

namespace skyobs::mission {

struct CropRunFlags {
  std::optional<double> overlap;
  std::optional<double> radius;
  std::optional<std::uint64_t> seed;
  double max_duration = std::numeric_limits<double>::infinity();
  double l1_distance = firmware::PathFollowerConfig{}.l1_distance;
  int snapshot_every = 100;
  int baseline_max_keyframes = CropMissionOptions{}.hessian_baseline_max_keyframes;
  bool baseline = true;
  std::string realtime = "off";

  void add_to(CLI::App& app) {
    app.add_option("--overlap", overlap,
                   "[-] lateral ground overlap of adjacent legs (default: the file's)");
    app.add_option("--radius", radius,
                   "[m] turn radius of the coverage plan (default: the file's)");
    app.add_option("--seed", seed, "mission seed, drawing the gusts (default: the file's)");
    app.add_option("--max-duration", max_duration, "[s] stop the flight after this time");
    app.add_option(
        "--l1-distance", l1_distance,
        "[m] L1 of the path follower (Park, Deyst & How 2004), below twice the turn radius");
    app.add_option("--snapshot-every", snapshot_every, "[keyframes] error-model snapshot period")
        ->capture_default_str();
    app.add_flag("!--no-baseline", baseline,
                 "snapshots without the Hessian baseline (faster; errmodel eval then has none)");
    app.add_option(
           "--baseline-max-keyframes", baseline_max_keyframes,
           "[keyframes] larger snapshots go without the Hessian baseline (its cost grows as n^3)")
        ->check(CLI::Range(3, 1000000))
        ->capture_default_str();
    app.add_option("--realtime", realtime,
                   "pace at FACTOR x wall time (1: real time, 0.5: half speed; the same "
                   "outputs); off: as fast as possible")
        ->capture_default_str();
  }

  /// The same flags as arguments of another command; numbers exactly (17 digits).
  std::vector<std::string> arguments() const {
    auto num = [](double v) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      return std::string(buf);
    };
    std::vector<std::string> a;
    if (overlap) a.insert(a.end(), {"--overlap", num(*overlap)});
    if (radius) a.insert(a.end(), {"--radius", num(*radius)});
    if (seed) a.insert(a.end(), {"--seed", std::to_string(*seed)});
    if (max_duration != std::numeric_limits<double>::infinity())
      a.insert(a.end(), {"--max-duration", num(max_duration)});
    a.insert(a.end(), {"--l1-distance", num(l1_distance), "--snapshot-every",
                       std::to_string(snapshot_every), "--baseline-max-keyframes",
                       std::to_string(baseline_max_keyframes), "--realtime", realtime});
    if (!baseline) a.push_back("--no-baseline");
    return a;
  }

  /// Into the mission's options. @throws std::invalid_argument on a bad --realtime.
  void apply(CropMissionOptions* m) const {
    m->overlap = overlap;
    m->turn_radius = radius;
    m->seed = seed;
    m->max_duration_s = max_duration;
    m->l1_distance = l1_distance;
    m->snapshot_every = snapshot_every;
    m->hessian_baseline = baseline;
    m->hessian_baseline_max_keyframes = baseline_max_keyframes;
    m->pacing.factor = realtime == "off" ? 0.0 : dsaam::parse_pacing_factor(realtime);
  }
};

}  // namespace skyobs::mission
