// SPDX-License-Identifier: MIT
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "rendered_sequence.hpp"
#include "skyobs/slam/orb_extractor.hpp"
#include "skyobs/slam/vocabulary.hpp"
#include "vocabulary_recipe.hpp"

namespace skyobs::slam {
namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The committed data/orb_vocabulary.bin is what its recipe makes, byte for byte: the
// vocabulary is reproducible from the source (retrain with slam_train_vocabulary).
TEST(SlamPlaceRecognitionTest, CommittedVocabularyIsWhatTheRecipeTrains) {
  cv::setNumThreads(1);
  const double t0 = cpu_seconds();
  const auto images = vocabulary_recipe::training_images();
  const double t1 = cpu_seconds();
  const Vocabulary v = Vocabulary::train(images, vocabulary_recipe::training_config());
  const double t2 = cpu_seconds();
  const std::string path = ::testing::TempDir() + "/retrained_vocabulary.bin";
  v.save(path);
  std::printf("%zu training images (rendered in %.1f CPU s), %d words, trained in %.1f CPU s\n",
              images.size(), t1 - t0, v.num_words(), t2 - t1);
  EXPECT_EQ(read_all(path), read_all(default_vocabulary_path()));
}

// Views of the tests' crop field (seed 101, never trained on): a view and the same place seen
// again 8 m away and turned by 90 degrees is the best match among six places 150 m apart, by a
// margin of 20 % of the score (crop fields repeat: measured 27-60 %, other places ~0.18).
TEST(SlamPlaceRecognitionTest, TheSamePlaceScoresAboveOtherPlaces) {
  const Vocabulary v = Vocabulary::load(default_vocabulary_path());
  test_data::Renderer renderer;
  OrbExtractor orb;
  auto bow_at = [&](double x, double y, double yaw) {
    test_data::Shot s{0, sim::camera::camera_pose(Eigen::Vector3d(x, y, 150.0), 0.0, 0.0, yaw)};
    const Frame f = orb.extract(0, 0, renderer.render(s));
    return v.transform(f.descriptors);
  };
  PlaceDatabase db;
  for (int k = 0; k < 6; ++k) db.add(k, bow_at(150.0 * k, 0.0, 0.0));
  int right = 0;
  for (int k = 0; k < 6; ++k) {
    const BowVector q = bow_at(150.0 * k + 6.0, 5.0, M_PI / 2);
    const auto c = db.query(q, {}, 0.0);
    ASSERT_FALSE(c.empty());
    // The database scores from its postings: the same bits as scoring the two bags.
    for (const auto& cand : c)
      EXPECT_EQ(cand.score, Vocabulary::score(q, db.bow(cand.keyframe))) << cand.keyframe;
    long best = -1;
    double best_s = 0.0, second_s = 0.0;
    for (const auto& cand : c) {
      if (cand.score > best_s) {
        second_s = best_s;
        best_s = cand.score;
        best = cand.keyframe;
      } else {
        second_s = std::max(second_s, cand.score);
      }
    }
    std::printf("place %d: best %ld score %.3f, second %.3f\n", k, best, best_s, second_s);
    right += best == k ? 1 : 0;
    if (best == k) {
      EXPECT_GT(best_s, 1.2 * second_s) << k;
    }
  }
  EXPECT_EQ(right, 6);
}

}  // namespace
}  // namespace skyobs::slam
