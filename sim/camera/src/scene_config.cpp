// SPDX-License-Identifier: MIT
#include "skyobs/sim/camera/scene_config.hpp"

#include <filesystem>
#include <stdexcept>

#include "skyobs/config/yaml_section.hpp"

#include "skyobs/sim/ground/image_ground.hpp"

namespace skyobs::sim::camera {
namespace {

// The keys of the procedural ground, which an orthophoto does not take.
constexpr const char* kProceduralKeys[] = {"seed",        "tile_px",     "max_cached_tiles",
                                           "block_size",  "parcel_size", "hedge_fraction",
                                           "tree_density"};

}  // namespace

SceneConfig read_scene_config(config::Section& top, const SceneConfig& defaults) {
  using config::kDeg;
  SceneConfig c = defaults;
  config::Section cam = top.section("camera");
  if (cam.present()) {
    cam.read("width", c.camera.width, config::at_least(8));
    cam.read("height", c.camera.height, config::at_least(8));
    double hfov_deg = c.camera.hfov / kDeg;
    cam.read("hfov_deg", hfov_deg, config::in_open(0.0, 170.0));
    c.camera.hfov = hfov_deg * kDeg;
    cam.read("rate_hz", c.camera.rate_hz, config::positive());
    cam.read("colour", c.camera.colour);
  }
  cam.validate([&] { c.camera.validate(); });

  config::Section g = top.section("ground");
  if (g.has("image")) {
    g.read("image", c.image_path);
    std::filesystem::path p(c.image_path);
    if (p.is_relative()) p = std::filesystem::path(g.file()).parent_path() / p;
    c.image_path = p.string();
    g.require("m_per_px", c.image_m_per_px, config::positive(), "the image's ground resolution");
    g.read_vector("centre", c.image_centre, "[x, y]");
    for (const char* key : kProceduralKeys) {
      if (g.has(key)) throw g.error(key, "a key of the procedural ground, not used with 'image'");
    }
  } else {
    ground::CropFieldConfig& f = c.crop_fields;
    g.read("seed", f.seed);
    g.read("m_per_px", f.m_per_px, config::positive());
    g.read("tile_px", f.tile_px, config::at_least(64));
    g.read("max_cached_tiles", f.max_cached_tiles, config::at_least(4));
    g.read("block_size", f.block_size, config::positive());
    g.read("parcel_size", f.parcel_size, config::positive());
    g.read("hedge_fraction", f.hedge_fraction, config::in_closed(0.0, 1.0));
    g.read("tree_density", f.tree_density, config::at_least(0.0));
    if (g.has("centre")) throw g.error("centre", "the centre of an 'image', which is not given");
    g.finish();  // a typo first: it may be why the values disagree
    // Between keys (block and parcel sizes, a power-of-two tile, the tree density's bound).
    g.validate([&] { f.validate(); });
  }
  return c;
}

SceneConfig load_scene_config(const std::string& path, const SceneConfig& defaults) {
  return config::read_file(path,
                           [&](config::Section& top) { return read_scene_config(top, defaults); });
}

std::unique_ptr<ground::GroundTexture> make_ground(const SceneConfig& config) {
  if (config.image_path.empty())
    return std::make_unique<ground::CropFieldGround>(config.crop_fields);
  return std::make_unique<ground::ImageGround>(
      ground::ImageGround::load(config.image_path, config.image_m_per_px, config.image_centre));
}

}  // namespace skyobs::sim::camera
