// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"

namespace skyobs::sim::camera {

/// What the camera sees: its parameters and the ground, read from YAML:
///
///   camera: {width: 800, height: 600, hfov_deg: 61, rate_hz: 32, colour: false}
///   ground: {seed: 1, m_per_px: 0.25, tile_px: 512, max_cached_tiles: 48}   # procedural
///   ground: {image: fields.png, m_per_px: 0.25, centre: [0, 0]}              # orthophoto
///
/// Every key is optional; a relative image path is relative to the YAML file.
struct SceneConfig {
  CameraConfig camera;
  ground::CropFieldConfig crop_fields;
  std::string image_path;                                  // empty: procedural crop fields
  double image_m_per_px = 0.25;                            // [m]
  Eigen::Vector2d image_centre = Eigen::Vector2d::Zero();  // [m] [ENU]
};

/// @throws std::runtime_error naming the file and the key on a bad file or value.
SceneConfig load_scene_config(const std::string& path, const SceneConfig& defaults = SceneConfig{});

/// The ground the config describes.
std::unique_ptr<ground::GroundTexture> make_ground(const SceneConfig& config);

}  // namespace skyobs::sim::camera
