// SPDX-License-Identifier: MIT
#include "skyobs/sim/sensors/sensor_suite.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include "skyobs/math/constants.hpp"

namespace skyobs::sim {
namespace {

using ::testing::HasSubstr;

using skyobs::math::kPi;
constexpr double kStatTolerance = 0.05;  // [-] relative, on a std from >= 20000 samples

SensorTruth cruise(double t) {
  SensorTruth s;
  s.p_WB = Eigen::Vector3d(15.0 * t, 0.0, 800.0 + 0.5 * t);
  s.v_WB_W = Eigen::Vector3d(15.0, 0.0, 0.5);
  s.airspeed = 15.0;
  s.roll = 0.1;
  s.pitch = -0.05;
  s.yaw = 0.3;
  s.energy_j = 200e3 - 40.0 * t;
  return s;
}

// Only white noise: the biases and constant errors switched off.
SensorNoise white_only() {
  SensorNoise n;
  n.gps.bias_sigma_horizontal = 0.0;
  n.gps.bias_sigma_vertical = 0.0;
  n.airspeed.scale_sigma = 0.0;
  n.attitude.roll_pitch_bias_sigma = 0.0;
  n.attitude.yaw_bias_sigma = 0.0;
  n.battery.gain_sigma = 0.0;
  return n;
}

struct Stats {
  double mean = 0, std = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  for (const double v : x) s.mean += v / x.size();
  for (const double v : x) s.std += (v - s.mean) * (v - s.mean) / x.size();
  s.std = std::sqrt(s.std);
  return s;
}

TEST(SensorSuiteTest, WhiteNoiseHasTheDocumentedStd) {
  const SensorNoise n = white_only();
  SensorSuite suite(n, 12);
  std::vector<double> px, pz, vy, vz, as, roll, yaw, energy;
  for (int i = 0; i < 20000; ++i) {
    const double t = 0.1 * i;
    const SensorTruth truth = cruise(t);
    const SensorReadings r = suite.measure(t, truth);
    EXPECT_EQ(r.t, t);
    EXPECT_TRUE(r.gps_fix);
    px.push_back(r.p_WB.x() - truth.p_WB.x());
    pz.push_back(r.p_WB.z() - truth.p_WB.z());
    vy.push_back(r.v_WB_W.y() - truth.v_WB_W.y());
    vz.push_back(r.v_WB_W.z() - truth.v_WB_W.z());
    as.push_back(r.airspeed - truth.airspeed);
    roll.push_back(r.roll - truth.roll);
    yaw.push_back(r.yaw - truth.yaw);
    energy.push_back(r.energy_j - truth.energy_j);
  }
  const auto expect_std = [](const std::vector<double>& x, double sigma, const char* what) {
    const Stats s = stats(x);
    EXPECT_NEAR(s.std, sigma, kStatTolerance * sigma) << what;
    EXPECT_NEAR(s.mean, 0.0, 4.0 * sigma / std::sqrt(x.size())) << what;
  };
  expect_std(px, n.gps.position_sigma_horizontal, "gps x");
  expect_std(pz, n.gps.position_sigma_vertical, "gps z");
  expect_std(vy, n.gps.velocity_sigma_horizontal, "gps vy");
  expect_std(vz, n.gps.velocity_sigma_vertical, "gps vz");
  expect_std(as, n.airspeed.sigma, "airspeed");
  expect_std(roll, n.attitude.roll_pitch_sigma, "roll");
  expect_std(yaw, n.attitude.yaw_sigma, "yaw");
  expect_std(energy, n.battery.sigma, "battery");
}

TEST(SensorSuiteTest, GpsBiasWandersSlowlyWithItsStd) {
  SensorNoise n;
  n.gps.position_sigma_horizontal = 0.0;
  n.gps.bias_tau = 20.0;
  std::vector<double> err, step;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    SensorSuite suite(n, seed);
    double previous = 0.0;
    for (int i = 0; i < 5000; ++i) {
      const double t = 0.1 * i;
      const double e = suite.measure(t, cruise(t)).p_WB.y() - cruise(t).p_WB.y();
      if (i > 0) step.push_back(e - previous);
      previous = e;
      err.push_back(e);
    }
  }
  EXPECT_NEAR(stats(err).std, n.gps.bias_sigma_horizontal, 0.1 * n.gps.bias_sigma_horizontal);
  // A 0.1 s step of a tau = 20 s process: std sigma sqrt(2 (1 - exp(-dt/tau))).
  EXPECT_NEAR(stats(step).std,
              n.gps.bias_sigma_horizontal * std::sqrt(2 * (1 - std::exp(-0.1 / 20))), 0.05 * 0.15);
}

TEST(SensorSuiteTest, ConstantErrorsAreDrawnOncePerSeed) {
  SensorNoise n = white_only();
  n.airspeed.scale_sigma = 0.05;
  n.airspeed.sigma = 0.0;
  n.battery.gain_sigma = 0.02;
  n.battery.sigma = 0.0;
  SensorSuite suite(n, 3);
  EXPECT_NE(suite.airspeed_scale_error(), 0.0);
  for (int i = 0; i < 100; ++i) {
    const double t = 1.0 * i;
    const SensorTruth truth = cruise(t);
    const SensorReadings r = suite.measure(t, truth);
    EXPECT_NEAR(r.airspeed, 15.0 * (1 + suite.airspeed_scale_error()), 1e-12);
    // E0 - (1 + gain) (E0 - E): exact at the start, the gain error grows with energy used.
    EXPECT_NEAR(r.energy_j, 200e3 - (1 + suite.battery_gain_error()) * 40.0 * t, 1e-6);
  }
}

TEST(SensorSuiteTest, SameSeedSameReadingsOtherSeedOther) {
  SensorSuite a(SensorNoise{}, 77), b(SensorNoise{}, 77), c(SensorNoise{}, 78);
  for (int i = 0; i < 50; ++i) {
    const double t = 0.1 * i;
    const SensorReadings ra = a.measure(t, cruise(t));
    const SensorReadings rb = b.measure(t, cruise(t));
    const SensorReadings rc = c.measure(t, cruise(t));
    EXPECT_EQ(ra.p_WB, rb.p_WB);
    EXPECT_EQ(ra.v_WB_W, rb.v_WB_W);
    EXPECT_EQ(ra.airspeed, rb.airspeed);
    EXPECT_EQ(ra.yaw, rb.yaw);
    EXPECT_EQ(ra.energy_j, rb.energy_j);
    EXPECT_NE(ra.p_WB, rc.p_WB);
    EXPECT_NE(ra.airspeed, rc.airspeed);
  }
}

TEST(SensorSuiteTest, SwitchingOffOneSensorLeavesTheOthersUnchanged) {
  SensorNoise quiet_airspeed;
  quiet_airspeed.airspeed.sigma = 0.0;
  SensorSuite a(SensorNoise{}, 5), b(quiet_airspeed, 5);
  for (int i = 0; i < 20; ++i) {
    const double t = 0.1 * i;
    const SensorReadings ra = a.measure(t, cruise(t)), rb = b.measure(t, cruise(t));
    EXPECT_EQ(ra.p_WB, rb.p_WB);
    EXPECT_EQ(ra.roll, rb.roll);
    EXPECT_NE(ra.airspeed, rb.airspeed);
  }
}

TEST(SensorSuiteTest, YawIsWrappedAndReadingsStayPhysical) {
  SensorSuite suite(SensorNoise{}, 9);
  SensorTruth truth = cruise(0);
  truth.yaw = kPi - 1e-4;
  truth.airspeed = 0.0;
  truth.energy_j = 0.0;
  bool crossed = false;
  for (int i = 0; i < 1000; ++i) {
    const SensorReadings r = suite.measure(0.1 * i, truth);
    EXPECT_GT(r.yaw, -kPi);
    EXPECT_LE(r.yaw, kPi);
    if (r.yaw < 0) crossed = true;
    EXPECT_GE(r.airspeed, 0.0);
    EXPECT_GE(r.energy_j, 0.0);
  }
  EXPECT_TRUE(crossed);  // noise pushed the heading across +-pi and it came out wrapped
}

TEST(SensorSuiteTest, TimeMustIncrease) {
  SensorSuite suite(SensorNoise{}, 1);
  suite.measure(1.0, cruise(1.0));
  try {
    suite.measure(1.0, cruise(1.0));
    FAIL() << "same time accepted twice";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("SensorSuite"));
    EXPECT_THAT(e.what(), HasSubstr("not after the previous"));
  }
}

TEST(SensorSuiteTest, InvalidNoiseNamesTheParameter) {
  SensorNoise n;
  n.gps.bias_tau = 0.0;
  try {
    SensorSuite suite(n, 1);
    FAIL() << "tau = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("sensors.gps.bias_tau"));
  }
  n = SensorNoise{};
  n.airspeed.sigma = -1.0;
  EXPECT_THROW(SensorSuite(n, 1), std::invalid_argument);
  n = SensorNoise{};
  n.battery.sigma = std::nan("");
  EXPECT_THROW(validate(n), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::sim
