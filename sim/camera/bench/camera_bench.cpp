// SPDX-License-Identifier: MIT
// Frames per second of the down-looking camera (issue: >= 100 on one core), flying a
// straight leg at 150 m and 15 m/s with 32 Hz frames and a few degrees of attitude noise,
// over the procedural crop fields. Prints figures; it is not a test.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "skyobs/math/constants.hpp"
#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/ground/crop_field_ground.hpp"
#include "skyobs/sim/random/rng.hpp"

namespace {

using namespace skyobs::sim;

void run(bool colour, int frames) {
  ground::CropFieldConfig gcfg;
  gcfg.seed = 2026;
  ground::CropFieldGround ground(gcfg);
  camera::CameraConfig ccfg;
  ccfg.colour = colour;
  camera::DownCamera cam(ccfg, ground);
  Rng rng(derive_seed(2026, "camera_bench"));
  constexpr double kSpeed = 15.0;      // [m/s] thesis 3.5.1
  constexpr double kAltitude = 150.0;  // [m] thesis 3.5.1
  using skyobs::math::kDeg;
  const double yaw = 0.4;
  const double dt = 1.0 / ccfg.rate_hz;
  // The first frame generates its tiles; time the flight after it, tiles met on the way
  // included.
  cam.render(0, camera::camera_pose({0, 0, kAltitude}, 0, 0, yaw));
  const long tiles_before = ground.generated_tiles();
  const auto t0 = std::chrono::steady_clock::now();
  double checksum = 0.0;
  for (int i = 1; i <= frames; ++i) {
    const double s = kSpeed * dt * i;
    const auto X = camera::camera_pose({s * std::cos(yaw), s * std::sin(yaw), kAltitude},
                                       rng.normal(0, 2 * kDeg), rng.normal(0, 2 * kDeg),
                                       yaw + rng.normal(0, 1 * kDeg));
    checksum +=
        cam.render(static_cast<std::int64_t>(i * dt * 1e6), X).image.at<unsigned char>(300, 400);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "camera_bench %s 800x600: %d frames over %.0f m in %.3f s: %.1f frames/s (%ld tiles "
      "generated on the "
      "way, %.1f ms each frame) [checksum %.0f]\n",
      colour ? "colour" : "grey", frames, kSpeed * dt * frames, secs, frames / secs,
      ground.generated_tiles() - tiles_before, 1e3 * secs / frames, checksum);
}

}  // namespace

// camera_bench [--frames N]   (N = 1000 by default; tools/run-benchmarks --smoke uses 10)
int main(int argc, char** argv) {
  int frames = 1000;
  if (argc == 3 && std::string(argv[1]) == "--frames") frames = std::max(1, std::atoi(argv[2]));
  run(false, frames);
  run(true, frames);
  return 0;
}
