// SPDX-License-Identifier: MIT
#include "skyobs/sim/gusts/gusty_path_flight.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "skyobs/coverage/coverage_planner.hpp"
#include "skyobs/math/constants.hpp"

namespace {

using namespace skyobs::sim;

using skyobs::math::kDeg;

skyobs::coverage::DubinsPath rectangle_plan() {
  skyobs::coverage::CoverageConfig cfg;
  return skyobs::coverage::DubinsPath(
      plan_coverage({{0, 0}, {1500, 0}, {1500, 800}, {0, 800}}, cfg).segments);
}

TEST(GustyPathFlightTest, WithoutGustsFliesThePathExactlyLevel) {
  gusts::VonKarmanParams calm;
  calm.sigma = {0.0, 0.0, 0.0};
  const gusts::VonKarmanGusts g(calm, 1, 1.0, 4096);
  const skyobs::coverage::DubinsPath path = rectangle_plan();
  const gusts::GustyPathFlight flight(path, 150.0, 15.0, g);
  const auto samples = flight.fly(32.0, 120.0);
  ASSERT_EQ(samples.size(), 120u * 32u + 1u);
  for (const auto& f : samples) {
    const skyobs::coverage::Pose2 p = path.at(15.0 * f.t);
    EXPECT_NEAR(f.distance, 15.0 * f.t, 1e-6);
    EXPECT_LT((f.p_W.head<2>() - p.p_W).norm(), 1e-6);
    EXPECT_DOUBLE_EQ(f.p_W.z(), 150.0);
    EXPECT_EQ(f.roll, 0.0);
    EXPECT_EQ(f.pitch, 0.0);
    EXPECT_NEAR(skyobs::coverage::wrap_angle(f.yaw - p.psi), 0.0, 1e-12);
  }
}

TEST(GustyPathFlightTest, LightTurbulencePerturbsByMetresAndAFewDegrees) {
  const gusts::VonKarmanParams light = gusts::VonKarmanParams::low_altitude(150.0, 7.7);
  const gusts::VonKarmanGusts g(light, 77);
  const skyobs::coverage::DubinsPath path = rectangle_plan();
  const gusts::GustyPathFlight flight(path, 150.0, 15.0, g);
  const auto samples = flight.fly(32.0);
  ASSERT_GT(samples.size(), 1000u);
  EXPECT_NEAR(samples.back().distance, path.length(), 1e-9);  // flown to the end
  double roll2 = 0.0, pitch2 = 0.0, off2 = 0.0, max_off = 0.0, max_step = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& f = samples[i];
    roll2 += f.roll * f.roll;
    pitch2 += f.pitch * f.pitch;
    const double off =
        std::hypot(f.p_W.z() - 150.0, (f.p_W.head<2>() - path.at(f.distance).p_W).norm());
    off2 += off * off;
    max_off = std::max(max_off, off);
    if (i > 0) max_step = std::max(max_step, (f.p_W - samples[i - 1].p_W).norm());
  }
  const double n = static_cast<double>(samples.size());
  const double roll_rms = std::sqrt(roll2 / n);
  const double pitch_rms = std::sqrt(pitch2 / n);
  EXPECT_GT(roll_rms, 0.5 * kDeg);
  EXPECT_LT(roll_rms, 6.0 * kDeg);
  EXPECT_GT(pitch_rms, 0.3 * kDeg);
  EXPECT_LT(pitch_rms, 6.0 * kDeg);
  EXPECT_GT(std::sqrt(off2 / n), 0.2);
  EXPECT_LT(max_off, 30.0);
  EXPECT_LT(max_step, 1.5 * 15.0 / 32.0);  // continuous: no jump beyond the ground speed
}

TEST(GustyPathFlightTest, RejectsBadValues) {
  const gusts::VonKarmanGusts g(gusts::VonKarmanParams{}, 1, 1.0, 4096);
  EXPECT_THROW(gusts::GustyPathFlight(rectangle_plan(), 150.0, 0.0, g), std::invalid_argument);
  EXPECT_THROW(gusts::GustyPathFlight(rectangle_plan(), -1.0, 15.0, g), std::invalid_argument);
  const gusts::GustyPathFlight f(rectangle_plan(), 150.0, 15.0, g);
  EXPECT_THROW(f.fly(0.0), std::invalid_argument);
}

}  // namespace
