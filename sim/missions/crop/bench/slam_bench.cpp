// SPDX-License-Identifier: MIT
// Figures of the SLAM on a rendered crop flight (a straight leg and a turn at 150 m): frames
// per CPU second on one core (OpenCV limited to one thread), the share of the ORB
// extraction, keyframes, map points and the keyframe ATE after Sim(3) alignment.
//   slam_bench [straight_m] [turn_rad] [every]   (every k-th image of the 32 Hz camera)
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>

#include <opencv2/core.hpp>

#include "skyobs/firmware/dubins.hpp"
#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"
#include "skyobs/sim/gusts/gusty_path_flight.hpp"
#include "skyobs/slam/monocular_slam.hpp"
#include "skyobs/slam/orb_extractor.hpp"
#include "skyobs/slam/trajectory_error.hpp"

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skyobs;
  const double straight = argc > 1 ? std::atof(argv[1]) : 250.0;
  const double turn = argc > 2 ? std::atof(argv[2]) : 1.6;
  const int every = argc > 3 ? std::atoi(argv[3]) : 3;
  cv::setNumThreads(1);

  firmware::DubinsSegment leg;
  leg.length = straight;
  std::vector<firmware::DubinsSegment> segments{leg};
  if (turn > 0.0) {
    firmware::DubinsSegment arc;
    arc.start = leg.end();
    arc.turn_radius = 40.0;
    arc.length = 40.0 * turn;
    segments.push_back(arc);
  }
  const sim::gusts::VonKarmanGusts gusts(sim::gusts::VonKarmanParams::low_altitude(150.0, 7.7), 7);
  const sim::gusts::GustyPathFlight flight(firmware::DubinsPath(segments), 150.0, 15.0, gusts);
  sim::ground::CropFieldConfig ground_config;
  ground_config.seed = 101;
  sim::ground::CropFieldGround ground(ground_config);
  sim::camera::DownCamera camera(sim::camera::CameraConfig{}, ground);
  std::vector<sim::camera::CameraImage> images;
  const auto samples = flight.fly(camera.config().rate_hz);
  for (std::size_t k = 0; k < samples.size(); k += static_cast<std::size_t>(every)) {
    const auto& s = samples[k];
    images.push_back(camera.render(std::llround(s.t * 1e6),
                                   sim::camera::camera_pose(s.p_W, s.roll, s.pitch, s.yaw)));
  }

  slam::SlamConfig config;
  config.camera = slam::PinholeCamera::from_hfov(camera.config().width, camera.config().height,
                                                 camera.config().hfov);
  slam::OrbExtractor orb(config.orb);
  double t0 = cpu_seconds();
  for (const auto& im : images) orb.extract(0, im.utime, im.image);
  const double extraction = cpu_seconds() - t0;

  slam::MonocularSlam slam(config);
  std::map<std::string, int> statuses;
  t0 = cpu_seconds();
  for (const auto& im : images) statuses[slam::to_string(slam.track(im.utime, im.image).status)]++;
  const double total = cpu_seconds() - t0;

  std::map<std::int64_t, Eigen::Vector3d> truth;
  for (const auto& im : images) truth[im.utime] = im.X_WC.translation();
  std::vector<Eigen::Vector3d> est, gt;
  for (const auto& p : slam.keyframe_trajectory()) {
    est.push_back(p.X_MC.translation());
    gt.push_back(truth.at(p.utime));
  }
  std::printf("%zu images at %.1f Hz, statuses:", images.size(), camera.config().rate_hz / every);
  for (const auto& [s, n] : statuses) std::printf(" %s %d", s.c_str(), n);
  std::printf(
      "\n%.1f frames per CPU second on one core (ORB extraction alone %.1f, %.0f %% of the time)\n",
      images.size() / total, images.size() / extraction, 100.0 * extraction / total);
  std::printf(
      "%zu keyframes, %zu map points, %zu covisibility edges, %zu loops closed (vocabulary of %d "
      "words)\n",
      slam.map().num_keyframes(), slam.map().num_points(), slam.map().covisibility_edges().size(),
      slam.loops().size(), slam.vocabulary().num_words());
  if (est.size() >= 3) {
    const auto e = slam::absolute_trajectory_error(est, gt);
    std::printf("keyframe ATE %.3f m RMSE, max %.3f m, over %.1f m (%.3f %%)\n", e.ate_rmse,
                e.ate_max, e.trajectory_length, 100.0 * e.ate_rmse / e.trajectory_length);
  }
  return 0;
}
