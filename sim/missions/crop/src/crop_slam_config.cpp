// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/crop_slam_config.hpp"

#include <stdexcept>
#include <variant>
#include <vector>

#include "skyobs/config/yaml_section.hpp"

namespace skyobs::mission {
namespace {

// One setting of the `slam:` section: its sub-section ("" at the top), its key, the field.
struct Setting {
  const char* section;
  const char* key;
  std::variant<int*, double*, float*, bool*> field;
};

// The one table both the reader and the report use. Not every field is here: the camera
// comes from the scene, the vocabulary is the project's, and the initialiser's and the
// optimiser's settings have not been needed by an experiment yet.
std::vector<Setting> settings(slam::SlamConfig* c) {
  return {
      {"orb", "num_features", &c->orb.num_features},
      {"orb", "scale_factor", &c->orb.scale_factor},
      {"orb", "num_levels", &c->orb.num_levels},
      {"orb", "fast_threshold", &c->orb.fast_threshold},
      {"orb", "min_fast_threshold", &c->orb.min_fast_threshold},
      {"local_mapper", "triangulation_neighbours", &c->local_mapper.triangulation_neighbours},
      {"local_mapper", "min_found_ratio", &c->local_mapper.min_found_ratio},
      {"local_mapper", "fusion_neighbours", &c->local_mapper.fusion_neighbours},
      {"local_mapper", "fusion_second_neighbours", &c->local_mapper.fusion_second_neighbours},
      {"local_mapper", "fusion_radius", &c->local_mapper.fusion_radius},
      {"local_mapper", "bundle_adjustment", &c->local_mapper.bundle_adjustment},
      {"local_mapper", "bundle_adjustment_max_keyframes",
       &c->local_mapper.bundle_adjustment_max_keyframes},
      {"loop_closer", "min_keyframes_between", &c->loop_closer.min_keyframes_between},
      {"loop_closer", "consistency", &c->loop_closer.consistency},
      {"loop_closer", "min_bow_matches", &c->loop_closer.min_bow_matches},
      {"loop_closer", "min_projected_matches", &c->loop_closer.min_projected_matches},
      {"loop_closer", "min_pose_inliers", &c->loop_closer.min_pose_inliers},
      {"loop_closer", "global_ba_iterations", &c->loop_closer.global_ba_iterations},
      {"loop_closer", "global_ba_handover_keyframes", &c->loop_closer.global_ba_handover_keyframes},
      {"loop_closer", "max_correction_per_path", &c->loop_closer.max_correction_per_path},
      {"", "loop_closing", &c->loop_closing},
      {"", "keyframe_culling", &c->keyframe_culling},
      {"", "culling_redundancy", &c->culling_redundancy},
      {"", "min_tracked", &c->min_tracked},
      {"", "keyframe_ratio", &c->keyframe_ratio},
      {"", "max_keyframe_interval", &c->max_keyframe_interval},
      {"", "local_keyframe_neighbours", &c->local_keyframe_neighbours},
      {"", "local_map_max_keyframes", &c->local_map_max_keyframes},
  };
}

}  // namespace

slam::SlamConfig read_crop_slam_config(config::Section& slam_section,
                                       const slam::PinholeCamera& camera) {
  slam::SlamConfig config;
  config.camera = camera;
  for (const Setting& s : settings(&config)) {
    config::Section sec = *s.section ? slam_section.section(s.section) : slam_section;
    std::visit([&](auto* field) { sec.read(s.key, *field); }, s.field);
  }
  slam_section.finish();  // a typo first: it may be why a value is out of range
  // Each part's ranges are its own validate()'s, said at the part's section.
  slam_section.section("orb").validate([&] { config.orb.validate(); });
  slam_section.section("local_mapper").validate([&] { config.local_mapper.validate(); });
  slam_section.section("loop_closer").validate([&] { config.loop_closer.validate(); });
  slam_section.validate([&] { config.validate(); });
  return config;
}

nlohmann::json crop_slam_settings_json(const slam::SlamConfig& config) {
  slam::SlamConfig copy = config;
  nlohmann::json out = nlohmann::json::object();
  for (const Setting& s : settings(&copy)) {
    nlohmann::json& at = *s.section ? out[s.section] : out;
    std::visit([&](auto* field) { at[s.key] = *field; }, s.field);
  }
  return out;
}

}  // namespace skyobs::mission
