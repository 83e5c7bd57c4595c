// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"

namespace skyobs::config {
class Section;
}

namespace skyobs::sim::camera {

/// What the camera sees: its parameters and the ground, read from YAML:
///
///   camera: {width: 800, height: 600, hfov_deg: 61, rate_hz: 32, colour: false}
///   ground: {seed: 1, m_per_px: 0.25, tile_px: 512, max_cached_tiles: 48}   # procedural
///   ground: {image: fields.png, m_per_px: 0.25, centre: [0, 0]}              # orthophoto
///
/// Every key is optional but an image's m_per_px; a relative image path is relative to the
/// YAML file. The procedural ground's keys and an image's exclude each other.
struct SceneConfig {
  CameraConfig camera;
  ground::CropFieldConfig crop_fields;
  std::string image_path;                                  // empty: procedural crop fields
  double image_m_per_px = 0.25;                            // [m]
  Eigen::Vector2d image_centre = Eigen::Vector2d::Zero();  // [m] [ENU]
};

/// Reads the `camera` and `ground` sections at the top of a mission file (a crop mission's:
/// the file's reader checks the keys nobody reads), over `defaults`.
/// @throws std::invalid_argument naming the file, section and key on a malformed or
///   out-of-range value.
SceneConfig read_scene_config(config::Section& top, const SceneConfig& defaults = SceneConfig{});

/// Loads a scene file, whose only keys are `camera` and `ground` (skyobs camera --config).
/// @throws std::invalid_argument naming the file and the key on a bad file or value.
SceneConfig load_scene_config(const std::string& path, const SceneConfig& defaults = SceneConfig{});

/// The ground the config describes.
std::unique_ptr<ground::GroundTexture> make_ground(const SceneConfig& config);

}  // namespace skyobs::sim::camera
