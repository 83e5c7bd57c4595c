// SPDX-License-Identifier: MIT
// Test sequences rendered by sim/camera: the crop-mission camera (thesis 3.5.1: 150 m,
// 15 m/s, 800x600, HFOV 61 deg, 32 Hz) flying a straight leg and a turn through light gusts.
#pragma once

#include <cstdint>
#include <vector>

#include "skyobs/firmware/dubins.hpp"
#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"
#include "skyobs/sim/gusts/gusty_path_flight.hpp"
#include "skyobs/sim/gusts/von_karman_gusts.hpp"
#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam::test_data {

constexpr double kAltitude = 150.0;   // [m] thesis 3.5.1
constexpr double kAirspeed = 15.0;    // [m/s] thesis 3.5.1
constexpr double kTurnRadius = 40.0;  // [m] thesis runs: 35-50 m

struct Shot {
  std::int64_t utime;
  Eigen::Isometry3d X_WC;  // ground truth
};

/// Poses of a flight east along a straight leg of `straight` m, then a left turn of `turn`
/// rad, at camera_rate / every Hz (every k-th image of the 32 Hz camera).
inline std::vector<Shot> fly(double straight, double turn, int every, std::uint64_t seed = 7) {
  using namespace skyobs::sim;
  firmware::DubinsSegment leg;
  leg.start.p_W = Eigen::Vector2d(0.0, 0.0);
  leg.start.psi = 0.0;
  leg.length = straight;
  std::vector<firmware::DubinsSegment> segments{leg};
  if (turn > 0.0) {
    firmware::DubinsSegment arc;
    arc.start = leg.end();
    arc.turn_radius = kTurnRadius;
    arc.length = kTurnRadius * turn;
    segments.push_back(arc);
  }
  const gusts::VonKarmanGusts gust_field(gusts::VonKarmanParams::low_altitude(kAltitude, 7.7),
                                         seed);
  const gusts::GustyPathFlight flight(firmware::DubinsPath(segments), kAltitude, kAirspeed,
                                      gust_field);
  const camera::CameraConfig cam;
  std::vector<Shot> shots;
  const auto samples = flight.fly(cam.rate_hz);
  for (std::size_t k = 0; k < samples.size(); k += static_cast<std::size_t>(every)) {
    const auto& s = samples[k];
    shots.push_back(Shot{static_cast<std::int64_t>(std::llround(s.t * 1e6)),
                         camera::camera_pose(s.p_W, s.roll, s.pitch, s.yaw)});
  }
  return shots;
}

/// The renderer of the crop mission's camera over procedural crop fields.
class Renderer {
 public:
  explicit Renderer(std::uint64_t ground_seed = 101)
      : ground_(make_config(ground_seed)), camera_(sim::camera::CameraConfig{}, ground_) {}
  cv::Mat render(const Shot& s) { return camera_.render(s.utime, s.X_WC).image; }
  const sim::camera::DownCamera& camera() const { return camera_; }
  PinholeCamera pinhole() const {
    const auto& c = camera_.config();
    return PinholeCamera::from_hfov(c.width, c.height, c.hfov);
  }

 private:
  static sim::ground::CropFieldConfig make_config(std::uint64_t seed) {
    sim::ground::CropFieldConfig c;
    c.seed = seed;
    return c;
  }
  sim::ground::CropFieldGround ground_;
  sim::camera::DownCamera camera_;
};

}  // namespace skyobs::slam::test_data
