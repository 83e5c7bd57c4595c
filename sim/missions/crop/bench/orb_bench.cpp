// SPDX-License-Identifier: MIT
// Cost of the ORB extraction on rendered crop-field images (a straight leg at 150 m, every
// 5th image of the 32 Hz camera), on one thread: milliseconds per image (the fastest of
// three passes, so that a busy machine disturbs it less) for the default OrbConfig and for
// variants of its FAST threshold, pyramid levels and feature count, with the share of each
// variant's keypoints that the default also extracts (same position and level).
//   orb_bench [levels threshold features]   (one variant only, without the comparison)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/core.hpp>

#include "skyobs/firmware/dubins.hpp"
#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"
#include "skyobs/sim/gusts/gusty_path_flight.hpp"
#include "skyobs/slam/orb_extractor.hpp"
#include "skyobs/slam/stage_times.hpp"

namespace {

std::vector<cv::Mat> render_leg() {
  using namespace skyobs;
  firmware::DubinsSegment leg;
  leg.length = 250.0;
  const sim::gusts::VonKarmanGusts gusts(sim::gusts::VonKarmanParams::low_altitude(150.0, 7.7), 7);
  const sim::gusts::GustyPathFlight flight(firmware::DubinsPath({leg}), 150.0, 15.0, gusts);
  sim::ground::CropFieldConfig ground_config;
  ground_config.seed = 101;
  sim::ground::CropFieldGround ground(ground_config);
  sim::camera::DownCamera camera(sim::camera::CameraConfig{}, ground);
  std::vector<cv::Mat> images;
  const auto samples = flight.fly(camera.config().rate_hz);
  for (std::size_t k = 0; k < samples.size(); k += 5) {
    const auto& s = samples[k];
    images.push_back(camera
                         .render(std::llround(s.t * 1e6),
                                 sim::camera::camera_pose(s.p_W, s.roll, s.pitch, s.yaw))
                         .image);
  }
  return images;
}

// [ms] per image, the fastest of three passes.
double extraction_ms(skyobs::slam::OrbExtractor& extractor, const std::vector<cv::Mat>& images) {
  double best = 1e300;
  for (int pass = 0; pass < 3; ++pass) {
    const double t0 = skyobs::slam::thread_cpu_seconds();
    for (const cv::Mat& im : images) extractor.extract(0, 0, im);
    best = std::min(
        best, 1e3 * (skyobs::slam::thread_cpu_seconds() - t0) / static_cast<double>(images.size()));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  using skyobs::slam::Frame;
  using skyobs::slam::OrbConfig;
  using skyobs::slam::OrbExtractor;
  cv::setNumThreads(1);
  const std::vector<cv::Mat> images = render_leg();
  std::vector<OrbConfig> variants;
  if (argc == 4) {
    OrbConfig c;
    c.num_levels = std::atoi(argv[1]);
    c.fast_threshold = std::atoi(argv[2]);
    c.num_features = std::atoi(argv[3]);
    variants.push_back(c);
  } else {
    for (const int levels : {8, 6}) {
      for (const int threshold : {20, 25, 30, 35, 40}) {
        for (const int features : {1500, 1000}) {
          OrbConfig c;
          c.num_levels = levels;
          c.fast_threshold = threshold;
          c.num_features = features;
          variants.push_back(c);
        }
      }
    }
  }
  OrbExtractor reference;
  std::vector<Frame> reference_frames;
  for (const cv::Mat& im : images) reference_frames.push_back(reference.extract(0, 0, im));
  const OrbConfig& d = reference.config();
  std::printf(
      "%zu images %dx%d, one thread; default: %d levels, FAST %d (then %d), %d features: %.2f ms "
      "per image\n",
      images.size(), images[0].cols, images[0].rows, d.num_levels, d.fast_threshold,
      d.min_fast_threshold, d.num_features, extraction_ms(reference, images));
  for (const OrbConfig& c : variants) {
    OrbExtractor extractor(c);
    long same = 0, total = 0;
    for (std::size_t k = 0; k < images.size(); ++k) {
      const Frame f = extractor.extract(0, 0, images[k]);
      for (const cv::KeyPoint& p : f.keypoints) {
        same += std::any_of(
            reference_frames[k].keypoints.begin(), reference_frames[k].keypoints.end(),
            [&](const cv::KeyPoint& q) { return p.pt == q.pt && p.octave == q.octave; });
      }
      total += static_cast<long>(f.keypoints.size());
    }
    std::printf(
        "%d levels, FAST %2d, %d features: %6.2f ms per image, %5.1f %% of its %.0f keypoints in "
        "the default's\n",
        c.num_levels, c.fast_threshold, c.num_features, extraction_ms(extractor, images),
        100.0 * static_cast<double>(same) / static_cast<double>(total),
        static_cast<double>(total) / static_cast<double>(images.size()));
  }
  return 0;
}
