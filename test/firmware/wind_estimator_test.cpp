// SPDX-License-Identifier: MIT
#include "skyobs/firmware/wind_estimator.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::firmware {
namespace {

constexpr std::int64_t kSensorPeriodUs = 100000;   // 0.1 s sensor flow
constexpr std::int64_t kSamplePeriodUs = 1000000;  // 1 s wind samples

// Flies the Mako in a 60 m level circle through a given wind and reports its sensors, with
// white Gaussian noise of the estimator's default standard deviations (or none).
class SensorScript {
 public:
  SensorScript(std::uint64_t seed, bool noisy, const WindEstimatorConfig& noise = {})
      : model_(AircraftParams::mako()), noise_(noise), noisy_(noisy), rng_(seed) {
    command_ = AircraftCommand{60.0, model_.level_flight_power(15.0, 60.0), 15.0};
    state_.p_WB = Eigen::Vector3d(0, 0, 800);
  }

  // The reading at time k * 0.1 s in wind `wind_W`, then the truth advances one period.
  AirDataSample next(const Eigen::Vector3d& wind_W) {
    AirDataSample s;
    s.utime = utime_;
    s.gps_fix = true;
    const Attitude att = model_.attitude_of(state_, command_);
    s.p_WB = state_.p_WB;
    s.v_WB_W = AircraftModel::air_velocity(state_, command_.airspeed) + wind_W;
    s.airspeed = command_.airspeed;
    s.roll = att.roll;
    s.pitch = att.pitch;
    s.yaw = att.yaw;
    if (noisy_) {
      for (int i = 0; i < 3; ++i) s.v_WB_W[i] += noise_.gps_velocity_std * n_(rng_);
      s.airspeed += noise_.airspeed_std * n_(rng_);
      s.roll += noise_.attitude_std * n_(rng_);
      s.pitch += noise_.attitude_std * n_(rng_);
      s.yaw += noise_.attitude_std * n_(rng_);
    }
    state_ = model_.propagate(state_, command_, 1e-6 * kSensorPeriodUs, wind_W);
    utime_ += kSensorPeriodUs;
    return s;
  }

 private:
  AircraftModel model_;
  WindEstimatorConfig noise_;
  bool noisy_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  AircraftCommand command_;
  AircraftState state_;
  std::int64_t utime_ = 0;
};

struct ErrorStats {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d std = Eigen::Vector3d::Zero();
};

ErrorStats stats(const std::vector<Eigen::Vector3d>& errors) {
  ErrorStats s;
  for (const auto& e : errors) s.mean += e;
  s.mean /= static_cast<double>(errors.size());
  for (const auto& e : errors) s.std += (e - s.mean).cwiseAbs2();
  s.std = (s.std / static_cast<double>(errors.size() - 1)).cwiseSqrt();
  return s;
}

// Runs `seconds` of 10 Hz readings through `est`; collects the 1 Hz sample errors after
// `warmup` seconds. `wind(t)` gives the true wind.
template <class WindFn>
std::vector<Eigen::Vector3d> fly(WindEstimator& est, SensorScript& script, double seconds,
                                 double warmup, WindFn wind) {
  std::vector<Eigen::Vector3d> errors;
  const int steps = static_cast<int>(seconds * 10);
  for (int k = 0; k < steps; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector3d w = wind(t);
    EXPECT_TRUE(est.update(script.next(w)).accepted());
    if (k % 10 == 9 && t >= warmup) {
      const WindEstimate sample = est.sample();
      EXPECT_TRUE(sample.valid);
      errors.push_back(sample.wind_W - w);
    }
  }
  return errors;
}

const Eigen::Vector3d kWind(3.0, -2.0, 0.8);

TEST(WindEstimatorTest, ConstantWindErrorStdIsThatOfTheThesis) {
  WindEstimator est(WindEstimatorConfig{});
  SensorScript script(/*seed=*/42, /*noisy=*/true);
  const auto errors = fly(est, script, 600.0, 10.0, [](double) { return kWind; });
  const ErrorStats s = stats(errors);
  std::cout << "1 Hz sample error std [m/s]: " << s.std.transpose() << "\n";
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_GE(s.std[i], 0.15);
    EXPECT_LE(s.std[i], 0.35);
    EXPECT_LT(std::abs(s.mean[i]), 0.06);  // unbiased: 4 sigma of a 590-sample mean
  }
}

// With a true random-walk wind of the filter's own intensity, the reported variance is
// consistent: the normalised estimation error squared averages 3 (one per component).
TEST(WindEstimatorTest, ReportedVarianceIsConsistentForARandomWalkWind) {
  const WindEstimatorConfig config;
  WindEstimator est(config);
  SensorScript script(7, true);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d wind = kWind;
  double nees = 0.0;
  int count = 0;
  for (int k = 0; k < 6000; ++k) {
    ASSERT_TRUE(est.update(script.next(wind)).accepted());
    if (k >= 100 && k % 10 == 9) {
      const WindEstimate e = est.sample();
      nees += ((e.wind_W - wind).cwiseAbs2().cwiseQuotient(e.wind_var)).sum();
      ++count;
    }
    for (int i = 0; i < 3; ++i) wind[i] += config.wind_random_walk * std::sqrt(0.1) * n(rng);
  }
  nees /= count;
  std::cout << "mean NEES: " << nees << " (3 expected)\n";
  EXPECT_GT(nees, 2.4);
  EXPECT_LT(nees, 3.6);
}

TEST(WindEstimatorTest, TracksAWindStepWithinFiveSeconds) {
  WindEstimator est(WindEstimatorConfig{});
  SensorScript script(3, true);
  const Eigen::Vector3d before(2.0, 1.0, 0.0), after(-2.0, 4.0, 2.0);
  const double t_step = 60.0;
  int tracked = 0;
  double first_error = 0.0;
  for (int k = 0; k < 1200; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector3d w = t < t_step - 1e-9 ? before : after;
    ASSERT_TRUE(est.update(script.next(w)).accepted());
    const WindEstimate e = est.current();
    if (k == static_cast<int>(t_step * 10)) first_error = (e.wind_W - w).cwiseAbs().maxCoeff();
    const bool settled = t >= 10.0 && (t < t_step || t >= t_step + 5.0);
    if (settled && k % 10 == 9) {
      EXPECT_LT((e.wind_W - w).cwiseAbs().maxCoeff(), 1.2) << "t=" << t;
      ++tracked;
    }
  }
  EXPECT_GT(first_error, 2.0);  // the step is real: just after it the estimate lags
  EXPECT_EQ(tracked, 50 + 55);
}

TEST(WindEstimatorTest, NoiseFreeTriangleIsTheTrueWind) {
  SensorScript script(1, /*noisy=*/false);
  for (int k = 0; k < 200; ++k) {
    const AirDataSample s = script.next(kWind);
    EXPECT_NEAR((WindEstimator::wind_triangle(s) - kWind).norm(), 0.0, 1e-12);
  }
}

// The linearised covariance R_w against a Monte Carlo of the triangle.
TEST(WindEstimatorTest, TriangleCovarianceMatchesMonteCarlo) {
  const WindEstimatorConfig config;
  const WindEstimator est(config);
  AirDataSample s;
  s.v_WB_W = Eigen::Vector3d(10, 8, 1);
  s.airspeed = 15.0;
  s.pitch = -0.1;
  s.yaw = 0.7;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix3d mc = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d mean = WindEstimator::wind_triangle(s);
  const int trials = 200000;
  for (int i = 0; i < trials; ++i) {
    AirDataSample p = s;
    for (int j = 0; j < 3; ++j) p.v_WB_W[j] += config.gps_velocity_std * n(rng);
    p.airspeed += config.airspeed_std * n(rng);
    p.pitch += config.attitude_std * n(rng);
    p.yaw += config.attitude_std * n(rng);
    const Eigen::Vector3d d = WindEstimator::wind_triangle(p) - mean;
    mc += d * d.transpose();
  }
  mc /= trials;
  const Eigen::Matrix3d r = est.triangle_covariance(s);
  EXPECT_LT((mc - r).cwiseAbs().maxCoeff(), 0.01) << "MC\n" << mc << "\nlinear\n" << r;
}

TEST(WindEstimatorTest, IdealModeIsTruthPlusThesisNoise) {
  WindEstimatorConfig config;
  config.mode = WindEstimatorConfig::Mode::kIdeal;
  config.seed = 11;
  WindEstimator est(config);
  SensorScript script(1, /*noisy=*/false);
  const auto errors = fly(est, script, 3000.0, 0.0, [](double) { return kWind; });
  const ErrorStats s = stats(errors);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.std[i], 0.25, 0.02) << i;  // 3000 samples: std error of the std ~0.003
    EXPECT_LT(std::abs(s.mean[i]), 0.02) << i;
  }
  EXPECT_EQ(est.sample().wind_var, Eigen::Vector3d::Constant(0.0625));

  // Seeded: the same seed draws the same samples, another seed others.
  auto first_samples = [&](std::uint64_t seed) {
    WindEstimatorConfig c = config;
    c.seed = seed;
    WindEstimator e(c);
    SensorScript sc(1, false);
    e.update(sc.next(kWind));
    return e.sample().wind_W;
  };
  EXPECT_EQ(first_samples(11), first_samples(11));
  EXPECT_NE(first_samples(11), first_samples(12));
}

TEST(WindEstimatorTest, InvalidBeforeTheFirstReading) {
  WindEstimator est(WindEstimatorConfig{});
  EXPECT_FALSE(est.sample().valid);
  SensorScript script(1, true);
  est.update(script.next(kWind));
  EXPECT_TRUE(est.sample().valid);
}

struct BadInput {
  const char* name;
  void (*spoil)(AirDataSample&);
  WindInputStatus status;
  const char* field;
};

TEST(WindEstimatorTest, RejectsBadReadingsWithoutCorruptingTheFilter) {
  const std::vector<BadInput> bad = {
      {"no fix", [](AirDataSample& s) { s.gps_fix = false; }, WindInputStatus::kNoGpsFix,
       "gps_fix"},
      {"nan airspeed", [](AirDataSample& s) { s.airspeed = std::nan(""); },
       WindInputStatus::kNotFinite, "airspeed"},
      {"nan yaw", [](AirDataSample& s) { s.yaw = std::nan(""); }, WindInputStatus::kNotFinite,
       "yaw"},
      {"inf velocity",
       [](AirDataSample& s) { s.v_WB_W.y() = std::numeric_limits<double>::infinity(); },
       WindInputStatus::kNotFinite, "v_WB_W"},
      {"nan position", [](AirDataSample& s) { s.p_WB.z() = std::nan(""); },
       WindInputStatus::kNotFinite, "p_WB"},
      {"airspeed 80", [](AirDataSample& s) { s.airspeed = 80.0; }, WindInputStatus::kOutOfRange,
       "airspeed"},
      {"airspeed 0", [](AirDataSample& s) { s.airspeed = 0.0; }, WindInputStatus::kOutOfRange,
       "airspeed"},
      {"ground speed 200", [](AirDataSample& s) { s.v_WB_W.x() = 200.0; },
       WindInputStatus::kOutOfRange, "v_WB_W"},
      {"pitch 1.5", [](AirDataSample& s) { s.pitch = 1.5; }, WindInputStatus::kOutOfRange, "pitch"},
      {"roll -2", [](AirDataSample& s) { s.roll = -2.0; }, WindInputStatus::kOutOfRange, "roll"},
      {"old time", [](AirDataSample& s) { s.utime -= 2 * kSensorPeriodUs; },
       WindInputStatus::kTimeNotIncreasing, "utime"},
  };
  WindEstimator clean(WindEstimatorConfig{}), spoiled(WindEstimatorConfig{});
  SensorScript script(21, true);
  for (int k = 0; k < 300; ++k) {
    const AirDataSample s = script.next(kWind);
    ASSERT_TRUE(clean.update(s).accepted());
    ASSERT_TRUE(spoiled.update(s).accepted());
    if (k >= 10 && k % 10 == 0) {
      const BadInput& b = bad[static_cast<std::size_t>(k / 10) % bad.size()];
      AirDataSample worse = s;
      worse.utime += kSensorPeriodUs / 2;  // between two good readings
      b.spoil(worse);
      const WindEstimate before = spoiled.current();
      const WindInputResult r = spoiled.update(worse);
      EXPECT_EQ(r.status, b.status) << b.name;
      EXPECT_STREQ(r.field, b.field) << b.name;
      EXPECT_EQ(spoiled.last_rejection().status, b.status) << b.name;
      EXPECT_EQ(spoiled.current().wind_W, before.wind_W) << b.name;
      EXPECT_EQ(spoiled.current().wind_var, before.wind_var) << b.name;
      EXPECT_EQ(spoiled.current().utime, before.utime) << b.name;
    }
  }
  EXPECT_EQ(spoiled.rejected(), 29u);
  EXPECT_EQ(spoiled.accepted(), clean.accepted());
  // Bit for bit the filter that never saw the bad readings.
  EXPECT_EQ(spoiled.current().wind_W, clean.current().wind_W);
  EXPECT_EQ(spoiled.current().wind_var, clean.current().wind_var);
  EXPECT_STREQ(to_string(WindInputStatus::kNotFinite), "not finite");
}

TEST(WindEstimatorTest, ConfigErrorsNameTheField) {
  WindEstimatorConfig c;
  c.wind_random_walk = 0.0;
  EXPECT_THAT([&] { WindEstimator e(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("WindEstimatorConfig.wind_random_walk = 0: expected")));
  c = WindEstimatorConfig{};
  c.max_airspeed = 2.0;
  EXPECT_THAT([&] { WindEstimator e(c); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                               ::testing::HasSubstr("max_airspeed = 2")));
  c = WindEstimatorConfig{};
  c.gps_velocity_std = std::nan("");
  EXPECT_THROW(WindEstimator{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::firmware
