// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/crop_mission_file.hpp"

#include "skyobs/sim/gusts/gust_config.hpp"
#include "skyobs/sim/missions/crop_slam_config.hpp"

namespace skyobs::mission {

CropMissionFile read_crop_mission_file(config::Section& top) {
  CropMissionFile f;
  f.path = top.file();
  f.mission = coverage::read_coverage_mission(top);
  f.scene = sim::camera::read_scene_config(top);
  top.read("seed", f.seed);
  config::Section gusts = top.section("gusts");
  f.gusts = sim::gusts::read_gust_params(gusts, f.mission.coverage.altitude);
  config::Section aircraft = top.section("aircraft");
  f.aircraft = firmware::read_aircraft_params(aircraft);
  config::Section slam = top.section("slam");
  const sim::camera::CameraConfig& camera = f.scene.camera;
  f.slam = read_crop_slam_config(
      slam, slam::PinholeCamera::from_hfov(camera.width, camera.height, camera.hfov));
  return f;
}

CropMissionFile load_crop_mission_file(const std::string& path) {
  return config::read_file(path, read_crop_mission_file);
}

}  // namespace skyobs::mission
