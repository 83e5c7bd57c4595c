// SPDX-License-Identifier: MIT
// `skyobs crop --fly-only --mission FILE --out DIR`: flies a crop mission's coverage plan
// through von Karman gusts (thesis 3.5.1), the firmware's L1 path follower in the loop, and
// writes the camera poses at the camera rate (poses.csv), the guidance steps (tracking.csv),
// a few sample frames, and prints the cross-track error figures, to check a mission before
// the SLAM runs on it.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/camera/down_camera.hpp"
#include "sim/camera/scene_config.hpp"
#include "sim/coverage/coverage_mission.hpp"
#include "sim/gusts/gust_config.hpp"
#include "sim/gusts/guided_path_flight.hpp"
#include "sim/random/rng.hpp"
#include "skyobs/firmware/aircraft_params.hpp"

using namespace skyobs::sim;  // NOLINT: a tool's main, reading sim's names plainly

int main(int argc, char** argv) {
  CLI::App app{"skyobs crop: the crop-field mission (thesis chapter 3)"};
  bool fly_only = false;
  std::string mission_path, out_dir;
  int frames = 5;
  double max_duration = std::numeric_limits<double>::infinity();
  app.add_flag("--fly-only", fly_only,
               "fly the coverage plan and write poses and sample frames (no SLAM)")
      ->required();
  app.add_option("--mission", mission_path, "mission YAML (launch/missions/crop_*.yaml)")
      ->required();
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--frames", frames, "sample frames to render, evenly spaced in time")
      ->check(CLI::Range(0, 1000));
  app.add_option("--max-duration", max_duration, "[s] stop the flight after this time");
  double l1_distance = skyobs::firmware::PathFollowerConfig{}.l1_distance;
  app.add_option("--l1-distance", l1_distance,
                 "[m] L1 of the path follower (Park, Deyst & How 2004), below twice the turn "
                 "radius");
  CLI11_PARSE(app, argc, argv);

  try {
    const coverage::CoverageMission mission = coverage::load_coverage_mission(mission_path);
    const camera::SceneConfig scene = camera::load_scene_config(mission_path);
    const std::uint64_t seed = YAML::LoadFile(mission_path)["seed"].as<std::uint64_t>(1);
    const coverage::CoveragePlan plan = coverage::plan_coverage(mission.area, mission.coverage);
    const gusts::VonKarmanParams gust_params =
        gusts::load_gust_params(mission_path, mission.coverage.altitude);
    const gusts::VonKarmanGusts gust_field(gust_params, derive_seed(seed, "gusts"));
    const skyobs::firmware::AircraftModel aircraft(
        skyobs::firmware::LoadAircraftParams(mission_path));
    gusts::GuidedFlightConfig flight_config;
    flight_config.executor.path_following.l1_distance = l1_distance;
    const gusts::GuidedPathFlight flight(
        aircraft, gusts::to_path_segments(plan.segments, mission.coverage.altitude),
        mission.airspeed, gust_field, flight_config);
    const gusts::GuidedFlight flown = flight.fly(scene.camera.rate_hz, max_duration);
    const auto& samples = flown.samples;

    std::filesystem::create_directories(out_dir);
    const std::string poses_path = (std::filesystem::path(out_dir) / "poses.csv").string();
    std::ofstream poses(poses_path);
    if (!poses) throw std::runtime_error("cannot write '" + poses_path + "'");
    poses << "# camera mount poses of skyobs crop --fly-only " << mission_path
          << "; camera pose = sim::camera::camera_pose(x, y, z, roll, pitch, yaw)\n"
          << "utime,x,y,z,roll,pitch,yaw,distance\n";
    char line[256];
    for (const auto& f : samples) {
      std::snprintf(line, sizeof line, "%lld,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.3f\n",
                    static_cast<long long>(std::llround(f.t * 1e6)), f.p_W.x(), f.p_W.y(),
                    f.p_W.z(), f.roll, f.pitch, f.yaw, f.distance);
      poses << line;
    }
    const std::string track_path = (std::filesystem::path(out_dir) / "tracking.csv").string();
    std::ofstream track(track_path);
    if (!track) throw std::runtime_error("cannot write '" + track_path + "'");
    track << "# guidance steps of skyobs crop --fly-only " << mission_path
          << " (L1 = " << l1_distance << " m); cross_track > 0 left of the path\n"
          << "utime,segment,arc,path_distance,cross_track,altitude_error,turn_radius,p_in\n";
    for (const auto& r : flown.track) {
      std::snprintf(line, sizeof line, "%lld,%d,%d,%.3f,%.4f,%.4f,%.3f,%.3f\n",
                    static_cast<long long>(std::llround(r.t * 1e6)), r.segment, r.arc ? 1 : 0,
                    r.path_distance, r.cross_track, r.altitude_error, r.turn_radius, r.p_in);
      track << line;
    }
    auto ground = camera::make_ground(scene);
    camera::DownCamera cam(scene.camera, *ground);
    for (int i = 0; i < frames && !samples.empty(); ++i) {
      const std::size_t k = frames == 1 ? 0 : i * (samples.size() - 1) / (frames - 1);
      const auto& f = samples[k];
      const auto shot =
          cam.render(std::llround(f.t * 1e6), camera::camera_pose(f.p_W, f.roll, f.pitch, f.yaw));
      std::snprintf(line, sizeof line, "frame_%07zu.png", k);
      cv::imwrite((std::filesystem::path(out_dir) / line).string(), shot.image);
    }
    std::printf(
        "%s: %zu legs in %d cells (skip %d, spacing %.1f m), path %.1f m, %zu poses at %.0f Hz "
        "over %.1f s, "
        "%d frames in %s\n",
        mission.name.c_str(), plan.legs.size(), plan.num_cells, plan.skip, plan.leg_spacing,
        plan.length(), samples.size(), scene.camera.rate_hz,
        samples.empty() ? 0.0 : samples.back().t, frames, out_dir.c_str());
    std::printf("path following (L1 %.0f m, von Karman sigma %.2f/%.2f/%.2f m/s): %s\n",
                l1_distance, gust_params.sigma[0], gust_params.sigma[1], gust_params.sigma[2],
                flown.stats.summary().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skyobs crop: %s\n", e.what());
    return 1;
  }
  return 0;
}
