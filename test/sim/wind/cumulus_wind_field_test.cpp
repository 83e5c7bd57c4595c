// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/cumulus_wind_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "skyobs/sim/random/rng.hpp"

namespace skyobs::sim {
namespace {

using ::testing::HasSubstr;

// Tolerance tiers.
constexpr double kExact = 0.0;
constexpr double kRelativeDivergence = 1e-6;    // |div| / sum of |d u_i / d x_i|, h = 1 mm
constexpr double kFiniteDifferenceStep = 1e-3;  // [m]

// One mature thermal at the origin, no turbulence, no wind: the closed forms are visible.
CumulusConfig single_thermal_config() {
  CumulusConfig c;
  c.seed = 5;
  ThermalParams th;
  th.x = 0.0;
  th.y = 0.0;
  th.radius = 200.0;
  th.peak_w = 4.0;
  th.z_center = 1000.0;
  th.half_height = 300.0;
  th.rise_speed = 0.0;
  th.t_birth = -1000.0;
  th.growth_time = 100.0;
  th.mature_time = 5000.0;
  th.decay_time = 100.0;
  c.use_explicit_thermals = true;
  c.thermals = {th};
  c.turbulence.sigma = 0.0;
  return c;
}

struct Divergence {
  double div;        // [1/s]
  double magnitude;  // [1/s] |du/dx| + |dv/dy| + |dw/dz|
};

Divergence divergence(const WindField& f, const Eigen::Vector3d& p, double t) {
  const double h = kFiniteDifferenceStep;
  double div = 0.0;
  double magnitude = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
    const double d = (f.wind(p + e, t)[i] - f.wind(p - e, t)[i]) / (2.0 * h);
    div += d;
    magnitude += std::abs(d);
  }
  return {div, magnitude};
}

TEST(CumulusWindFieldTest, DefaultFieldIsDivergenceFreeEverywhere) {
  CumulusConfig c;
  c.seed = 11;
  c.mean_wind = Eigen::Vector2d(3.0, -1.5);
  const CumulusWindField field(c);
  Rng rng(99);
  double worst = 0.0;
  double typical = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(rng.uniform(-600, 600), rng.uniform(-600, 600), rng.uniform(500, 1500));
    const double t = rng.uniform(-100, 600);
    const Divergence d = divergence(field, p, t);
    worst = std::max(worst, std::abs(d.div) / d.magnitude);
    typical += d.magnitude / 2000;
  }
  EXPECT_LT(worst, kRelativeDivergence);
  // The check has teeth: the individual terms are far from zero.
  EXPECT_GT(typical, 0.01);
}

TEST(CumulusWindFieldTest, ThermalAloneIsDivergenceFreeAndTheCheckDetectsAVerticalOnlyField) {
  const CumulusWindField field(single_thermal_config());
  // The same w without its continuity-consistent horizontal flow must fail the check.
  class VerticalOnly final : public WindField {
   public:
    explicit VerticalOnly(const CumulusWindField& f) : f_(f) {}
    Eigen::Vector3d wind(const Eigen::Vector3d& p, double t) const override {
      return Eigen::Vector3d(0, 0, f_.wind(p, t).z());
    }

   private:
    const CumulusWindField& f_;
  } vertical_only(field);
  for (const double r : {0.0, 50.0, 150.0, 210.0, 260.0}) {
    for (const double z : {700.0, 850.0, 1000.0, 1200.0}) {
      const Eigen::Vector3d p(r * 0.6, r * 0.8, z);
      const Divergence d = divergence(field, p, 0.0);
      EXPECT_LT(std::abs(d.div), 1e-9) << "r=" << r << " z=" << z;
      if (z != 1000.0 && r < 250.0) {  // dw/dz = 0 at the bubble centre height
        EXPECT_GT(std::abs(divergence(vertical_only, p, 0.0).div), 1e-4) << "r=" << r;
      }
    }
  }
}

TEST(CumulusWindFieldTest, SingleThermalReachesItsDocumentedBoundsAndNeverExceedsThem) {
  const CumulusWindField field(single_thermal_config());
  const CumulusWindField::Bounds b = field.thermal_bounds();
  EXPECT_DOUBLE_EQ(b.w_max, 4.0);
  EXPECT_NEAR(b.w_min, -4.0 * 2.0 * std::exp(-1.5), 1e-12);  // -n e^-(1+1/n) W, n = 2
  double w_min = 0, w_max = 0, h_max = 0;
  for (double x = -600; x <= 600; x += 2.0) {
    for (double z = 400; z <= 1600; z += 5.0) {
      const Eigen::Vector3d wind = field.wind(Eigen::Vector3d(x, 0.0, z), 0.0);
      w_min = std::min(w_min, wind.z());
      w_max = std::max(w_max, wind.z());
      h_max = std::max(h_max, wind.head<2>().norm());
    }
  }
  EXPECT_LE(w_max, b.w_max);
  EXPECT_GE(w_min, b.w_min);
  EXPECT_LE(h_max, b.horizontal_max);
  EXPECT_GT(w_max, 0.999 * b.w_max);
  EXPECT_LT(w_min, 0.99 * b.w_min);
  EXPECT_GT(h_max, 0.99 * b.horizontal_max);
}

TEST(CumulusWindFieldTest, VortexRingShapeUpdraftCoreInflowBelowOutflowAboveDowndraftAtEdge) {
  const CumulusWindField field(single_thermal_config());
  const auto at = [&](double x, double z) { return field.wind(Eigen::Vector3d(x, 0, z), 0.0); };
  EXPECT_DOUBLE_EQ(at(0, 1000).z(), 4.0);      // peak on the axis at the centre
  EXPECT_EQ(at(0, 900).x(), kExact);           // no horizontal wind on the axis
  EXPECT_LT(at(100, 800).x(), -0.1);           // inflow below the centre
  EXPECT_GT(at(100, 1200).x(), 0.1);           // outflow above
  EXPECT_NEAR(at(100, 1000).x(), 0.0, 1e-12);  // none at the centre height
  // Downdraft ring at the edge: w < 0 between s = 2^-1/4 = 0.84 and ~1.5.
  EXPECT_GT(at(0.83 * 200, 1000).z(), 0.0);
  EXPECT_LT(at(0.85 * 200, 1000).z(), 0.0);
  EXPECT_LT(at(1.107 * 200, 1000).z(), -1.7);
  EXPECT_NEAR(at(800, 1000).norm(), 0.0, 1e-9);  // calm far from the cloud
}

TEST(CumulusWindFieldTest, LifeCycleGrowsMaturesDecaysContinuously) {
  CumulusConfig c = single_thermal_config();
  ThermalParams& th = c.thermals[0];
  th.t_birth = 0;
  th.growth_time = 100;
  th.mature_time = 200;
  th.decay_time = 50;
  th.rise_speed = 1.0;
  const CumulusWindField field(c);
  EXPECT_EQ(field.strength(0, -1.0), 0.0);
  EXPECT_EQ(field.strength(0, 0.0), 0.0);
  EXPECT_NEAR(field.strength(0, 50.0), 0.5, 1e-12);
  EXPECT_EQ(field.strength(0, 100.0), 1.0);
  EXPECT_EQ(field.strength(0, 300.0), 1.0);
  EXPECT_NEAR(field.strength(0, 325.0), 0.5, 1e-12);
  EXPECT_EQ(field.strength(0, 350.0), 0.0);
  EXPECT_EQ(field.strength(0, 1e6), 0.0);
  for (double t = 0; t < 400; t += 0.5) {
    EXPECT_NEAR(field.strength(0, t + 0.01), field.strength(0, t), 0.01 * 3.15 / 50) << t;
  }
  // The bubble rises: at t = 200 its centre is at 1200 m.
  EXPECT_DOUBLE_EQ(field.wind(Eigen::Vector3d(0, 0, 1200), 200).z(), 4.0);
  EXPECT_THROW(field.strength(1, 0.0), std::out_of_range);
}

TEST(CumulusWindFieldTest, DefaultsGiveVerticalWindOfMinusThreeToFiveAroundCloudBase) {
  double w_min = 1e9, w_max = -1e9;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    CumulusConfig c;
    c.seed = seed;
    const CumulusWindField field(c);
    const CumulusWindField::Bounds b = field.thermal_bounds();
    Rng rng(seed);
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d p(rng.uniform(-600, 600), rng.uniform(-600, 600),
                              rng.uniform(700, 1100));
      const double t = rng.uniform(0, 300);
      const Eigen::Vector3d thermal = field.thermal_wind(p, t);
      ASSERT_LE(thermal.z(), b.w_max);
      ASSERT_GE(thermal.z(), b.w_min);
      ASSERT_LE(thermal.head<2>().norm(), b.horizontal_max);
      const double w = field.wind(p, t).z();
      w_min = std::min(w_min, w);
      w_max = std::max(w_max, w);
    }
  }
  EXPECT_GT(w_max, 4.0);
  EXPECT_LT(w_max, 6.0);
  EXPECT_LT(w_min, -2.0);
  EXPECT_GT(w_min, -4.0);
}

TEST(CumulusWindFieldTest, SameSeedSameFieldOtherSeedOtherField) {
  CumulusConfig c;
  c.seed = 42;
  const CumulusWindField a(c), b(c);
  c.seed = 43;
  const CumulusWindField other(c);
  int differ = 0;
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(600, 1400));
    const double t = rng.uniform(0, 300);
    EXPECT_EQ(a.wind(p, t), b.wind(p, t));  // bit for bit
    if ((a.wind(p, t) - other.wind(p, t)).norm() > 1e-3) ++differ;
  }
  EXPECT_GT(differ, 190);
  ASSERT_EQ(a.thermals().size(), 3u);
  EXPECT_EQ(a.thermals()[1].x, b.thermals()[1].x);
  EXPECT_NE(a.thermals()[1].x, other.thermals()[1].x);
}

TEST(CumulusWindFieldTest, ChangingTurbulenceDoesNotMoveTheThermals) {
  CumulusConfig c;
  c.seed = 8;
  const CumulusWindField a(c);
  c.turbulence.num_shells = 5;
  const CumulusWindField b(c);
  for (std::size_t i = 0; i < a.thermals().size(); ++i) {
    EXPECT_EQ(a.thermals()[i].x, b.thermals()[i].x);
    EXPECT_EQ(a.thermals()[i].peak_w, b.thermals()[i].peak_w);
  }
}

TEST(CumulusWindFieldTest, RandomThermalsRespectTheirRanges) {
  CumulusConfig c;
  c.seed = 3;
  c.random_thermals.count = 6;
  c.random_thermals.spread_radius = 1000;
  c.random_thermals.min_spacing = 300;
  c.random_thermals.center = Eigen::Vector2d(500, -200);
  const CumulusWindField field(c);
  const auto& th = field.thermals();
  ASSERT_EQ(th.size(), 6u);
  EXPECT_EQ(th[0].x, 500.0);  // first_at_center: the main updraft on the centre
  EXPECT_EQ(th[0].y, -200.0);
  c.random_thermals.first_at_center = false;
  EXPECT_NE(CumulusWindField(c).thermals()[0].x, 500.0);
  c.random_thermals.first_at_center = true;
  for (std::size_t i = 0; i < th.size(); ++i) {
    EXPECT_LE(std::hypot(th[i].x - 500, th[i].y + 200), 1000.0);
    EXPECT_GE(th[i].radius, c.random_thermals.radius.min);
    EXPECT_LE(th[i].radius, c.random_thermals.radius.max);
    EXPECT_GE(th[i].t_birth, c.random_thermals.t_birth.min);
    EXPECT_LE(th[i].t_birth, c.random_thermals.t_birth.max);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GE(std::hypot(th[i].x - th[j].x, th[i].y - th[j].y), 300.0);
    }
  }
  c.random_thermals.spread_radius = 100;
  try {
    CumulusWindField impossible(c);
    FAIL() << "six thermals 300 m apart fitted in a 100 m disk";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("wind_field.random_thermals"));
    EXPECT_THAT(e.what(), HasSubstr("min_spacing"));
  }
}

TEST(CumulusWindFieldTest, TurbulenceHasTheRequestedVarianceAndNoMean) {
  CumulusConfig c;
  c.seed = 21;
  c.use_explicit_thermals = true;  // and none: turbulence only
  c.turbulence.sigma = 0.5;
  c.turbulence.max_wavelength = 400;  // so that a 4 km box holds many long waves
  const CumulusWindField field(c);
  Rng rng(2);
  const int n = 40000;
  double sum_sq = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(rng.uniform(-2000, 2000), rng.uniform(-2000, 2000),
                            rng.uniform(0, 4000));
    const Eigen::Vector3d u = field.wind(p, 0.0);
    sum_sq += u.squaredNorm();
    mean += u / n;
  }
  EXPECT_NEAR(sum_sq / n, 3.0 * 0.25, 0.05 * 0.75);
  EXPECT_LT(mean.norm(), 0.03);
}

TEST(CumulusWindFieldTest, MeanWindAdvectsThermalsAndFrozenTurbulence) {
  CumulusConfig c = single_thermal_config();
  c.mean_wind = Eigen::Vector2d(4.0, -2.0);
  c.turbulence.sigma = 0.3;
  c.turbulence.correlation_time = std::numeric_limits<double>::infinity();
  const CumulusWindField field(c);
  const Eigen::Vector3d drift(4.0 * 50, -2.0 * 50, 0.0);  // after 50 s
  // The thermal axis drifts: the peak is at the drifted centre.
  EXPECT_DOUBLE_EQ(field.thermal_wind(Eigen::Vector3d(0, 0, 1000) + drift, 50).z(), 4.0);
  // Frozen turbulence is carried unchanged.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(10, 20, 900), Eigen::Vector3d(-300, 5, 1300)}) {
    EXPECT_NEAR((field.turbulence(p + drift, 50) - field.turbulence(p, 0)).norm(), 0.0, 1e-12);
  }
  // Total wind = mean + thermal + turbulence.
  const Eigen::Vector3d p(30, 40, 950);
  EXPECT_NEAR((field.wind(p, 7) -
               (Eigen::Vector3d(4, -2, 0) + field.thermal_wind(p, 7) + field.turbulence(p, 7)))
                  .norm(),
              0.0, 1e-12);
}

TEST(CumulusWindFieldTest, TurbulenceDecorrelatesOverItsCorrelationTime) {
  CumulusConfig c;
  c.seed = 4;
  c.use_explicit_thermals = true;  // and none: turbulence only
  c.turbulence.correlation_time = 60.0;
  const CumulusWindField field(c);
  Rng rng(3);
  double c0 = 0, c_short = 0, c_long = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d p(rng.uniform(-2000, 2000), rng.uniform(-2000, 2000),
                            rng.uniform(0, 2000));
    const Eigen::Vector3d u0 = field.turbulence(p, 0.0);
    c0 += u0.squaredNorm();
    c_short += u0.dot(field.turbulence(p, 6.0));
    c_long += u0.dot(field.turbulence(p, 300.0));
  }
  EXPECT_GT(c_short / c0, 0.9);           // exp(-0.1^2 / 2) = 0.995 in expectation
  EXPECT_LT(std::abs(c_long / c0), 0.3);  // exp(-25 / 2) ~ 0
}

}  // namespace
}  // namespace skyobs::sim
