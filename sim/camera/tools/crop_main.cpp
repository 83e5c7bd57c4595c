// SPDX-License-Identifier: MIT
// `skyobs crop --fly-only --mission FILE --out DIR`: flies a crop mission's coverage plan
// through von Karman gusts (thesis 3.5.1) and writes the camera poses at the camera rate
// (poses.csv) and a few sample frames, to check a mission before the SLAM runs on it.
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
#include "sim/gusts/gusty_path_flight.hpp"
#include "sim/random/rng.hpp"

namespace {

using namespace skyobs::sim;

// gusts: {w20: 7.7} (MIL-F-8785C low altitude) or {sigma: [u, v, w], length: [u, v, w]}.
gusts::VonKarmanParams read_gusts(const std::string& path, double altitude) {
  const YAML::Node root = YAML::LoadFile(path);
  const YAML::Node g = root["gusts"];
  if (!g) return gusts::VonKarmanParams::low_altitude(altitude, 0.0);
  if (g["w20"]) return gusts::VonKarmanParams::low_altitude(altitude, g["w20"].as<double>());
  gusts::VonKarmanParams p;
  const auto sigma = g["sigma"].as<std::vector<double>>();
  const auto length = g["length"].as<std::vector<double>>();
  if (sigma.size() != 3 || length.size() != 3) {
    throw std::runtime_error("mission '" + path +
                             "' gusts: sigma and length must have 3 values (u, v, w)");
  }
  for (int c = 0; c < 3; ++c) {
    p.sigma[c] = sigma[c];
    p.length[c] = length[c];
  }
  p.validate();
  return p;
}

}  // namespace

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
  CLI11_PARSE(app, argc, argv);

  try {
    const coverage::CoverageMission mission = coverage::load_coverage_mission(mission_path);
    const camera::SceneConfig scene = camera::load_scene_config(mission_path);
    const std::uint64_t seed = YAML::LoadFile(mission_path)["seed"].as<std::uint64_t>(1);
    const coverage::CoveragePlan plan = coverage::plan_coverage(mission.area, mission.coverage);
    const gusts::VonKarmanParams gust_params = read_gusts(mission_path, mission.coverage.altitude);
    const gusts::VonKarmanGusts gust_field(gust_params, derive_seed(seed, "gusts"));
    const gusts::GustyPathFlight flight(coverage::DubinsPath(plan.segments),
                                        mission.coverage.altitude, mission.airspeed, gust_field);
    const auto samples = flight.fly(scene.camera.rate_hz, max_duration);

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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skyobs crop: %s\n", e.what());
    return 1;
  }
  return 0;
}
