// SPDX-License-Identifier: MIT
// How the crop mission's ORB vocabulary (data/orb_vocabulary.bin) is made: the descriptors
// of images rendered by sim/camera over the crop-field area of ground seed 303, trained with
// a fixed seed. The tests fly seed 101; of the missions, crop_ring.yaml flies this same
// area, so the ring's place recognition sees words learnt from its own ground (the other
// four areas are unseen by the vocabulary). Shared by the slam_train_vocabulary tool and the
// test that checks the committed file.
#pragma once

#include <cmath>
#include <vector>

#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"
#include "skyobs/slam/orb_extractor.hpp"
#include "skyobs/slam/vocabulary.hpp"

namespace skyobs::slam::vocabulary_recipe {

constexpr std::uint64_t kGroundSeed = 303;  // the ring mission's area (see above)

/// Descriptors of a rows x cols grid of views 80 m apart, at 130-170 m, each turned by a
/// different yaw (golden-angle steps) so that the words see every orientation of the rows.
inline std::vector<std::vector<Descriptor>> training_images(int rows = 10, int cols = 10) {
  sim::ground::CropFieldConfig ground_config;
  ground_config.seed = kGroundSeed;
  sim::ground::CropFieldGround ground(ground_config);
  sim::camera::DownCamera camera(sim::camera::CameraConfig{}, ground);
  // The features of the single FAST threshold of 12 the committed vocabulary was trained on
  // (the extractor now tries 20 first): the words serve the features of both,
  // 98 % the same corners on crop fields, and the file stays what this recipe makes.
  OrbConfig orb_config;
  orb_config.fast_threshold = orb_config.min_fast_threshold = 12;
  OrbExtractor orb{orb_config};
  std::vector<std::vector<Descriptor>> images;
  int k = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c, ++k) {
      const Eigen::Vector3d p_W(80.0 * c, 80.0 * r, 150.0 + 20.0 * std::sin(0.9 * k));
      const double yaw = std::fmod(2.39996 * k, 2.0 * M_PI);
      const auto image = camera.render(k * 100000, sim::camera::camera_pose(p_W, 0.0, 0.0, yaw));
      const Frame f = orb.extract(k, image.utime, image.image);
      std::vector<Descriptor> ds(f.size());
      for (std::size_t i = 0; i < f.size(); ++i)
        std::copy(f.descriptor(i), f.descriptor(i) + 32, ds[i].begin());
      images.push_back(std::move(ds));
    }
  }
  return images;
}

/// k = 10, L = 4: at most 10^4 words (DBoW2's ORB vocabulary has 10^6, trained on far more
/// varied imagery; crop fields have few distinct textures, and 10^4 words keep the file at
/// about half a megabyte).
inline VocabularyConfig training_config() {
  VocabularyConfig c;
  c.branching = 10;
  c.depth = 4;
  c.iterations = 8;
  c.seed = 12;
  return c;
}

}  // namespace skyobs::slam::vocabulary_recipe
