// SPDX-License-Identifier: MIT
#include "skyobs/sim/camera/scene_config.hpp"

#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "skyobs/config/yaml_key.hpp"

#include "skyobs/sim/ground/image_ground.hpp"

namespace skyobs::sim::camera {
using config::kDeg;
using config::read_key;

SceneConfig load_scene_config(const std::string& path, const SceneConfig& defaults) {
  SceneConfig c = defaults;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("scene config '" + path + "': " + e.what());
  }
  if (const YAML::Node cam = root["camera"]) {
    const std::string where = "scene config '" + path + "' camera";
    read_key(cam, "width", c.camera.width, where);
    read_key(cam, "height", c.camera.height, where);
    double hfov_deg = c.camera.hfov / kDeg;
    read_key(cam, "hfov_deg", hfov_deg, where);
    c.camera.hfov = hfov_deg * kDeg;
    read_key(cam, "rate_hz", c.camera.rate_hz, where);
    read_key(cam, "colour", c.camera.colour, where);
  }
  if (const YAML::Node g = root["ground"]) {
    const std::string where = "scene config '" + path + "' ground";
    if (g["image"]) {
      read_key(g, "image", c.image_path, where);
      std::filesystem::path p(c.image_path);
      if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
      c.image_path = p.string();
      if (!g["m_per_px"])
        throw std::runtime_error(where + ": 'image' needs 'm_per_px' (its ground resolution)");
      read_key(g, "m_per_px", c.image_m_per_px, where);
      if (g["centre"]) {
        std::vector<double> xy;
        read_key(g, "centre", xy, where);
        if (xy.size() != 2) throw std::runtime_error(where + ": 'centre' must be [x, y] in metres");
        c.image_centre = {xy[0], xy[1]};
      }
    } else {
      std::uint64_t seed = c.crop_fields.seed;
      read_key(g, "seed", seed, where);
      c.crop_fields.seed = seed;
      read_key(g, "m_per_px", c.crop_fields.m_per_px, where);
      read_key(g, "tile_px", c.crop_fields.tile_px, where);
      read_key(g, "max_cached_tiles", c.crop_fields.max_cached_tiles, where);
      read_key(g, "block_size", c.crop_fields.block_size, where);
      read_key(g, "parcel_size", c.crop_fields.parcel_size, where);
      read_key(g, "hedge_fraction", c.crop_fields.hedge_fraction, where);
      read_key(g, "tree_density", c.crop_fields.tree_density, where);
    }
  }
  try {
    c.camera.validate();
    if (c.image_path.empty()) c.crop_fields.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("scene config '" + path + "': " + e.what());
  }
  return c;
}

std::unique_ptr<ground::GroundTexture> make_ground(const SceneConfig& config) {
  if (config.image_path.empty())
    return std::make_unique<ground::CropFieldGround>(config.crop_fields);
  return std::make_unique<ground::ImageGround>(
      ground::ImageGround::load(config.image_path, config.image_m_per_px, config.image_centre));
}

}  // namespace skyobs::sim::camera
