// SPDX-License-Identifier: MIT
// `skyobs camera render --pose X,Y,Z,ROLL,PITCH,YAW --out IMG.png [--config FILE]`: one
// image of the down-looking camera (thesis 3.5.1) over the configured ground, and its
// ground-truth pose and intrinsics on stdout.
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/camera/scene_config.hpp"

namespace {

std::vector<double> parse_pose(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw std::runtime_error("--pose: '" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != 6) {
    throw std::runtime_error("--pose '" + text + "' has " + std::to_string(v.size()) +
                             " values, expected X,Y,Z,ROLL,PITCH,YAW");
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skyobs camera: the down-looking camera of the crop mission (thesis 3.5.1)"};
  app.require_subcommand(1);
  CLI::App* render = app.add_subcommand("render", "render one image at a pose");
  std::string pose_text, out_path, config_path;
  bool degrees = false;
  bool grey = false;
  render
      ->add_option(
          "--pose", pose_text,
          "X,Y,Z,ROLL,PITCH,YAW: ENU position [m] and mount attitude (FLU roll, pitch, yaw [rad]; "
          "0,0,0 looks straight down, image top toward +x)")
      ->required();
  render->add_option("--out", out_path, "image file to write (PNG, JPEG, ...)")->required();
  render->add_option("--config", config_path, "scene YAML (camera: ..., ground: ...)");
  render->add_flag("--degrees", degrees, "ROLL,PITCH,YAW are in degrees");
  render->add_flag("--grey", grey, "write the grey image the SLAM sees instead of colour");
  CLI11_PARSE(app, argc, argv);

  try {
    const std::vector<double> p = parse_pose(pose_text);
    skyobs::sim::camera::SceneConfig defaults;
    defaults.camera.colour = true;  // for people; --grey or the config for the SLAM's view
    skyobs::sim::camera::SceneConfig scene =
        config_path.empty() ? defaults
                            : skyobs::sim::camera::load_scene_config(config_path, defaults);
    if (grey) scene.camera.colour = false;
    const double k = degrees ? 3.14159265358979323846 / 180.0 : 1.0;
    auto ground = skyobs::sim::camera::make_ground(scene);
    skyobs::sim::camera::DownCamera cam(scene.camera, *ground);
    const Eigen::Isometry3d X_WC =
        skyobs::sim::camera::camera_pose({p[0], p[1], p[2]}, k * p[3], k * p[4], k * p[5]);
    const auto shot = cam.render(0, X_WC);
    if (!cv::imwrite(out_path, shot.image))
      throw std::runtime_error("cannot write image '" + out_path + "'");
    const Eigen::Matrix3d K = cam.intrinsics();
    const Eigen::Quaterniond q(X_WC.linear());
    std::printf(
        "{\"image\": \"%s\", \"width\": %d, \"height\": %d, \"fx\": %.6f, \"cx\": %.2f, \"cy\": "
        "%.2f, "
        "\"p_WC\": [%.6f, %.6f, %.6f], \"q_WC_wxyz\": [%.9f, %.9f, %.9f, %.9f], \"mip_level\": "
        "%d}\n",
        out_path.c_str(), scene.camera.width, scene.camera.height, K(0, 0), K(0, 2), K(1, 2), p[0],
        p[1], p[2], q.w(), q.x(), q.y(), q.z(), shot.mip_level);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skyobs camera render: %s\n", e.what());
    return 1;
  }
  return 0;
}
