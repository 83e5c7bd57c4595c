// SPDX-License-Identifier: MIT
#include "sim/camera/scene_config.hpp"

#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "sim/ground/image_ground.hpp"

namespace skyobs::sim::camera {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

template <typename T>
void read(const YAML::Node& node, const char* key, T& value, const std::string& where) {
  if (!node[key]) return;
  try {
    value = node[key].as<T>();
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + ": key '" + key + "': " + e.what());
  }
}
}  // namespace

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
    read(cam, "width", c.camera.width, where);
    read(cam, "height", c.camera.height, where);
    double hfov_deg = c.camera.hfov / kDeg;
    read(cam, "hfov_deg", hfov_deg, where);
    c.camera.hfov = hfov_deg * kDeg;
    read(cam, "rate_hz", c.camera.rate_hz, where);
    read(cam, "colour", c.camera.colour, where);
  }
  if (const YAML::Node g = root["ground"]) {
    const std::string where = "scene config '" + path + "' ground";
    if (g["image"]) {
      read(g, "image", c.image_path, where);
      std::filesystem::path p(c.image_path);
      if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
      c.image_path = p.string();
      if (!g["m_per_px"])
        throw std::runtime_error(where + ": 'image' needs 'm_per_px' (its ground resolution)");
      read(g, "m_per_px", c.image_m_per_px, where);
      if (g["centre"]) {
        std::vector<double> xy;
        read(g, "centre", xy, where);
        if (xy.size() != 2) throw std::runtime_error(where + ": 'centre' must be [x, y] in metres");
        c.image_centre = {xy[0], xy[1]};
      }
    } else {
      std::uint64_t seed = c.crop_fields.seed;
      read(g, "seed", seed, where);
      c.crop_fields.seed = seed;
      read(g, "m_per_px", c.crop_fields.m_per_px, where);
      read(g, "tile_px", c.crop_fields.tile_px, where);
      read(g, "max_cached_tiles", c.crop_fields.max_cached_tiles, where);
      read(g, "block_size", c.crop_fields.block_size, where);
      read(g, "parcel_size", c.crop_fields.parcel_size, where);
      read(g, "hedge_fraction", c.crop_fields.hedge_fraction, where);
      read(g, "tree_density", c.crop_fields.tree_density, where);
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
