// SPDX-License-Identifier: MIT
// `skyobs crop`: the crop-field mission of thesis chapter 3 end to end (coverage plan,
// closed-loop flight through the gusts, down-looking camera, SLAM under DSAAM), its report,
// trajectories, error-model snapshots and figure. See README.md.
//
// `skyobs crop --fly-only --config FILE --out DIR` flies the coverage plan only and writes
// the camera poses at the camera rate (poses.csv), the guidance steps (tracking.csv), a few
// sample frames, and prints the cross-track error figures, to check a mission before the
// SLAM runs on it.
#include <unistd.h>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "crop_cli.hpp"
#include "dsaam/transports.hpp"
#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/missions/crop_mission.hpp"
#include "skyobs/sim/missions/crop_mission_file.hpp"
#include "skyobs/sim/missions/guided_path_flight.hpp"
#include "skyobs/sim/random/rng.hpp"
#include "skyobs/util/atomic_file.hpp"
#include "skyobs/util/build_info.hpp"
#include "skyobs/util/process.hpp"

namespace fs = std::filesystem;
using namespace skyobs;  // NOLINT: a tool's main, reading the names plainly

namespace {

struct Options {
  bool fly_only = false;
  std::string config = std::string(SKYOBS_SOURCE_DIR) + "/launch/missions/crop_boustrophedon.yaml";
  std::string out = "out/crop";
  int frames = 5;
  std::string executor = "threads";
  bool figures = true;
  mission::CropRunFlags run;  // what every process of the run is given
  std::string transport = "inproc";
  std::string lcm_url;
};

int fly_only(const Options& o) {
  using namespace skyobs::sim;  // NOLINT
  const mission::CropMissionFile file = mission::load_crop_mission_file(o.config);
  coverage::CoverageMission mission = file.mission;
  if (o.run.overlap) mission.coverage.overlap = *o.run.overlap;
  if (o.run.radius) mission.coverage.turn_radius = *o.run.radius;
  const camera::SceneConfig& scene = file.scene;
  const std::uint64_t seed = o.run.seed ? *o.run.seed : file.seed;
  const coverage::CoveragePlan plan = coverage::plan_coverage(mission.area, mission.coverage);
  const gusts::VonKarmanParams& gust_params = file.gusts;
  const gusts::VonKarmanGusts gust_field(gust_params, derive_seed(seed, "gusts"));
  const firmware::AircraftModel aircraft(file.aircraft);
  mission::GuidedFlightConfig flight_config;
  flight_config.executor.path_following.l1_distance = o.run.l1_distance;
  const mission::GuidedPathFlight flight(
      aircraft, mission::to_path_segments(plan.segments, mission.coverage.altitude),
      mission.airspeed, gust_field, flight_config);
  const mission::GuidedFlight flown = flight.fly(scene.camera.rate_hz, o.run.max_duration);
  const auto& samples = flown.samples;

  fs::create_directories(o.out);
  const std::string poses_path = (fs::path(o.out) / "poses.csv").string();
  std::ofstream poses(poses_path);
  if (!poses) throw std::runtime_error("cannot write '" + poses_path + "'");
  poses << "# camera mount poses of skyobs crop --fly-only " << o.config
        << "; camera pose = sim::camera::camera_pose(x, y, z, roll, pitch, yaw)\n"
        << "utime,x,y,z,roll,pitch,yaw,distance\n";
  char line[256];
  for (const auto& f : samples) {
    std::snprintf(line, sizeof line, "%lld,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.3f\n",
                  static_cast<long long>(std::llround(f.t * 1e6)), f.p_W.x(), f.p_W.y(), f.p_W.z(),
                  f.roll, f.pitch, f.yaw, f.distance);
    poses << line;
  }
  const std::string track_path = (fs::path(o.out) / "tracking.csv").string();
  std::ofstream track(track_path);
  if (!track) throw std::runtime_error("cannot write '" + track_path + "'");
  track << "# guidance steps of skyobs crop --fly-only " << o.config
        << " (L1 = " << o.run.l1_distance << " m); cross_track > 0 left of the path\n"
        << "utime,segment,arc,path_distance,cross_track,altitude_error,turn_radius,p_in\n";
  for (const auto& r : flown.track) {
    std::snprintf(line, sizeof line, "%lld,%d,%d,%.3f,%.4f,%.4f,%.3f,%.3f\n",
                  static_cast<long long>(std::llround(r.t * 1e6)), r.segment, r.arc ? 1 : 0,
                  r.path_distance, r.cross_track, r.altitude_error, r.turn_radius, r.p_in);
    track << line;
  }
  auto ground = camera::make_ground(scene);
  camera::DownCamera cam(scene.camera, *ground);
  for (int i = 0; i < o.frames && !samples.empty(); ++i) {
    const std::size_t k = o.frames == 1 ? 0 : i * (samples.size() - 1) / (o.frames - 1);
    const auto& f = samples[k];
    const auto shot =
        cam.render(std::llround(f.t * 1e6), camera::camera_pose(f.p_W, f.roll, f.pitch, f.yaw));
    std::snprintf(line, sizeof line, "frame_%07zu.png", k);
    cv::imwrite((fs::path(o.out) / line).string(), shot.image);
  }
  std::printf(
      "%s: %zu legs in %d cells (skip %d, spacing %.1f m), path %.1f m, %zu poses at %.0f Hz over "
      "%.1f s, "
      "%d frames in %s\n",
      mission.name.c_str(), plan.legs.size(), plan.num_cells, plan.skip, plan.leg_spacing,
      plan.length(), samples.size(), scene.camera.rate_hz, samples.empty() ? 0.0 : samples.back().t,
      o.frames, o.out.c_str());
  std::printf("path following (L1 %.0f m, von Karman sigma %.2f/%.2f/%.2f m/s): %s\n",
              o.run.l1_distance, gust_params.sigma[0], gust_params.sigma[1], gust_params.sigma[2],
              flown.stats.summary().c_str());
  return 0;
}

// Progress on a terminal: one line rewritten every 10 s of sim time.
// On a terminal, one line rewritten every 10 s of flight; into a log (a batch, CI), a line
// every 300 s, so that a run of hours shows how far it got (stderr is unbuffered).
struct Progress {
  bool tty = isatty(STDERR_FILENO) != 0;
  double next = tty ? 0.0 : 300.0;
  void operator()(double t, std::size_t keyframes) {
    if (t < next) return;
    next = t + (tty ? 10.0 : 300.0);
    std::fprintf(stderr,
                 tty ? "\rcrop: t = %.0f s, %zu keyframes   " : "crop: t = %.0f s, %zu keyframes\n",
                 t, keyframes);
  }
  void end() const {
    if (tty) std::fprintf(stderr, "\n");
  }
};

// One process per node over LCM: the camera is `skyobs node camera`, a child given the same
// mission and options; the SLAM runs in this process, which writes the outputs.
mission::CropRunResult run_over_lcm(const Options& o, mission::CropMissionOptions* m) {
  std::unique_ptr<dsaam::TransportConfig> lcm = dsaam::transports().at("lcm").configure();
  if (o.lcm_url.empty())
    lcm->use_private_channel(static_cast<std::uint64_t>(getpid()));
  else
    *std::get<std::string*>(lcm->private_channel().target) = o.lcm_url;
  const fs::path parts = fs::path(o.out) / "parts";
  std::vector<std::string> args = {util::self_dir() + "/skyobs-node",
                                   "camera",
                                   "--mission",
                                   o.config,
                                   "--transport",
                                   "lcm",
                                   "--out",
                                   parts.string()};
  for (const std::string& a : dsaam::arguments(lcm->private_channel())) args.push_back(a);
  for (const std::string& a : o.run.arguments()) args.push_back(a);
  const pid_t camera = util::spawn(args);
  m->node = "slam";
  m->transport = lcm.get();
  m->peer.start_timeout_s = 30;
  m->peer.pacing = m->pacing;
  m->peer.identity = mission::crop_run_identity(*m);
  m->peer.identity.build = util::build_id();
  m->peer.identity.build_text = util::build_text();
  mission::CropRunResult result;
  try {
    result = mission::run_crop_mission(*m);
  } catch (...) {
    util::wait(camera);
    throw;
  }
  if (util::wait(camera) != 0)
    throw std::runtime_error("the camera process (skyobs node camera) failed");
  // The camera's figures from its process.
  std::ifstream in(parts / "camera.json");
  const nlohmann::json cam = nlohmann::json::parse(in);
  const double render_s = cam.at("render_s").get<double>();
  result.timing["render_s"] = render_s;
  result.timing["render_frames_per_second"] =
      render_s > 0.0 ? result.timing["images"].get<double>() / render_s : 0.0;
  result.timing["transport"] = "lcm: camera and SLAM in processes of their own";
  fs::remove_all(parts);
  return result;
}

int command_main(int argc, char** argv) {
  util::interrupt_flag();  // SIGINT, SIGTERM: a clean stop from now on (see below)
  CLI::App app{"skyobs crop: the crop-field mission (thesis chapter 3)"};
  Options o;
  app.add_flag("--fly-only", o.fly_only,
               "fly the coverage plan and write poses and sample frames (no SLAM)");
  app.add_option("--config,--mission", o.config, "mission file (launch/missions/crop_*.yaml)")
      ->capture_default_str();
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_option("--frames", o.frames, "--fly-only: sample frames to render, evenly spaced in time")
      ->check(CLI::Range(0, 1000));
  app.add_option("--executor", o.executor, "DSAAM executor: threads | single")
      ->check(CLI::IsMember({"threads", "single"}))
      ->capture_default_str();
  app.add_flag("!--no-figures", o.figures, "skip the matplotlib figure");
  o.run.add_to(app);
  app.add_option("--transport", o.transport,
                 "inproc: camera and SLAM in this process; lcm: the camera in a process of "
                 "its own (`skyobs node camera`), the SLAM in this one")
      ->check(CLI::IsMember({"inproc", "lcm"}))
      ->capture_default_str();
  app.add_option("--lcm-url", o.lcm_url, "lcm: LCM URL (default: a port of its own, ttl=0)");
  CLI11_PARSE(app, argc, argv);

  if (o.fly_only) return fly_only(o);

  mission::CropMissionOptions m;
  m.config_path = o.config;
  o.run.apply(&m);
  m.out_dir = o.out;
  m.executor = o.executor == "single" ? dsaam::Executor::kSingle : dsaam::Executor::kThreads;
  Progress progress;
  m.progress = [&progress](double t, std::size_t k) { progress(t, k); };
  const std::atomic<int>& interrupt = util::interrupt_flag();
  m.stop_flag = &interrupt;
  // Old snapshots of an earlier run in the same folder would read as this one's.
  fs::remove_all(fs::path(o.out) / "snapshots");
  const mission::CropRunResult result =
      o.transport == "inproc" ? mission::run_crop_mission(m) : run_over_lcm(o, &m);
  progress.end();
  if (result.realtime.factor > 0) std::cerr << result.realtime.summary();
  if (result.stopped_at != dsaam::kTimeMax) {
    // Interrupted: every output of the part flown, its report in partial.json (saying so)
    // instead of report.json, the mark of a whole run.
    mission::write_crop_outputs(o.out, result, /*partial=*/true);
    const double flown_s = static_cast<double>(result.stopped_at / 1000000);
    const nlohmann::json partial = {
        {"partial", true},
        {"why", std::string("interrupted (") + strsignal(interrupt.load()) + ")"},
        {"stopped_at_s", flown_s},
        {"exact", result.stop_exact},
        {"report", result.report}};
    util::write_file_atomically(fs::path(o.out) / "partial.json", partial.dump(1) + "\n");
    std::cout << mission::crop_summary(result);
    throw util::Interrupted(interrupt.load(),
                            fmt::format("interrupted ({}) at t = {:.0f} s: {} written (the "
                                        "outputs of the part flown), no report",
                                        strsignal(interrupt.load()), flown_s,
                                        (fs::path(o.out) / "partial.json").string()));
  }
  fs::remove(fs::path(o.out) / "partial.json");  // an earlier, interrupted run's
  mission::write_crop_outputs(o.out, result);
  if (o.figures) {
    const std::string cmd =
        fmt::format("/usr/bin/python3 '{}/plot_crop.py' '{}'", util::self_dir(), o.out);
    if (std::system(cmd.c_str()) != 0) {
      std::cerr << "crop: the figure failed (" << cmd << "); the report is complete\n";
    }
  }
  std::cout << mission::crop_summary(result)
            << "report: " << (fs::path(o.out) / "report.json").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("crop", command_main, argc, argv, 1);
}
