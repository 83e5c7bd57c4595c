// SPDX-License-Identifier: MIT
#include "skyobs/planner/gp_models.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "skyobs/gp/information_metrics.hpp"
#include "skyobs/planner/planner.hpp"

namespace skyobs::planner {
namespace {

using firmware::AircraftModel;
using firmware::AircraftParams;

constexpr double kPrediction = 1e-4;  // [m/s] against predict (GpWindModel is single precision)

gp::Hyperparameters hyper() {
  gp::Hyperparameters h;
  h.length_scales << 40.0, 40.0, 20.0, 60.0;
  h.sigma_f = 1.0;
  h.sigma_n = 0.2;
  return h;
}

// A GP with samples of f(p, t) along a circle of radius 60 m around `centre`.
gp::GaussianProcess circle_gp(int n, const Eigen::Vector2d& centre, double phase) {
  gp::GaussianProcess g(hyper());
  for (int k = 0; k < n; ++k) {
    const double a = phase + 0.25 * k;
    const gp::Input x(centre.x() + 60 * std::cos(a), centre.y() + 60 * std::sin(a), 800 + 0.5 * k,
                      k);
    g.add_sample(x, std::sin(0.03 * x[0]) + 0.5 * std::cos(0.02 * x[1]));
  }
  return g;
}

GpInformationModel::Options info_options(int conditioning) {
  GpInformationModel::Options o;
  o.max_climb_rate = 3.0;
  o.max_conditioning_samples = conditioning;
  return o;
}

TEST(GpWindModelTest, MatchesThePosteriorMeanOfEachGp) {
  const gp::GaussianProcess gx = circle_gp(80, {0, 0}, 0.0);
  const gp::GaussianProcess gy = circle_gp(60, {30, 0}, 1.0);
  const gp::GaussianProcess gz = circle_gp(70, {0, 30}, 2.0);
  const GpWindModel wind(gx, gy, gz);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(-80 + 8.0 * i, 40 - 3.0 * i, 790 + i);
    const double t = 3.0 * i;
    const Eigen::Vector3d v = wind.mean_wind(p, t);
    const gp::Input x(p.x(), p.y(), p.z(), t);
    EXPECT_NEAR(v.x(), gx.predict(x).mean, kPrediction);
    EXPECT_NEAR(v.y(), gy.predict(x).mean, kPrediction);
    EXPECT_NEAR(v.z(), gz.predict(x).mean, kPrediction);
    // The per-time cache gives the same bits on a second call.
    EXPECT_EQ(wind.mean_wind(p, t), v);
  }
  const gp::GaussianProcess empty(hyper());
  EXPECT_EQ(GpWindModel(empty, empty, empty).mean_wind({1, 2, 3}, 4), Eigen::Vector3d::Zero());
}

SamplePoints line(const Eigen::Vector3d& p0, const Eigen::Vector3d& v, double t0, int m) {
  SamplePoints X(m, 4);
  for (int k = 0; k < m; ++k) X.row(k) << (p0 + v * (k + 1)).transpose(), t0 + k + 1;
  return X;
}

TEST(GpInformationModelTest, IsExactWhenConditionedOnAllSamples) {
  const gp::GaussianProcess g = circle_gp(50, {0, 0}, 0.0);
  GpInformationModel info({&g}, info_options(100));
  const SamplePoints X = line({-50, 0, 800}, {15, 0, 0}, 50, 20);
  const gp::InformationNormalizer normalizer(hyper(), {15.0, 1.0, 20, 3.0});
  const double expected =
      normalizer.utility(gp::t_optimality(g.conditional_covariance(X), hyper().sigma_n));
  EXPECT_NEAR(info.utility(X, 1), expected, 1e-9);
  info.prepare(X.topRows(1), 300.0);
  EXPECT_EQ(info.conditioning_size(0), 50);
  EXPECT_NEAR(info.utility(X, 1), expected, 1e-9);
}

TEST(GpInformationModelTest, SampledPlacesAreWorthLessAndTheRangeIsKept) {
  const gp::GaussianProcess g = circle_gp(120, {0, 0}, 0.0);
  GpInformationModel info({&g, &g}, info_options(60));
  const SamplePoints starts = (SamplePoints(1, 4) << 0, 0, 800, 120).finished();
  info.prepare(starts, 100.0);
  EXPECT_EQ(info.conditioning_size(0), 60);
  // Along the sampled circle versus far from every sample.
  SamplePoints visited(20, 4), fresh(20, 4);
  for (int k = 0; k < 20; ++k) {
    const double a = 0.25 * (100 + k);
    visited.row(k) << 60 * std::cos(a), 60 * std::sin(a), 850, 121 + k;
  }
  fresh = line({1000, 1000, 800}, {15, 0, 0}, 120, 20);
  const double u_visited = info.utility(visited, 1);
  const double u_fresh = info.utility(fresh, 1);
  EXPECT_GE(u_visited, 0.0);
  EXPECT_LE(u_fresh, 1.0);
  EXPECT_LT(u_visited + 0.2, u_fresh);
  // Two UAVs sampling the very same points bring less than two apart.
  SamplePoints twice(40, 4), apart(40, 4);
  twice << fresh, fresh;
  apart << fresh, line({1000, 1300, 800}, {15, 0, 0}, 120, 20);
  EXPECT_LT(info.utility(twice, 2) + 0.2, info.utility(apart, 2));
  EXPECT_THROW(info.utility(fresh, 3), std::invalid_argument);
}

TEST(GpInformationModelTest, SubsetKeepsTheSamplesNearestTheFleet) {
  // 100 samples near the fleet and 100 far away: conditioning on 100 keeps the near ones
  // and gives (to rounding) the exact value.
  gp::GaussianProcess g = circle_gp(100, {0, 0}, 0.0);
  for (int k = 0; k < 100; ++k) g.add_sample(gp::Input(5000 + k, 5000, 800, 50 + k), 0.3);
  GpInformationModel subset({&g}, info_options(100));
  const SamplePoints starts = (SamplePoints(1, 4) << 0, 0, 800, 100).finished();
  subset.prepare(starts, 300.0);
  const SamplePoints X = line({-50, 0, 800}, {15, 0, 0}, 100, 20);
  const gp::InformationNormalizer normalizer(hyper(), {15.0, 1.0, 20, 3.0});
  const double exact =
      normalizer.utility(gp::t_optimality(g.conditional_covariance(X), hyper().sigma_n));
  EXPECT_NEAR(subset.utility(X, 1), exact, 1e-9);
  // Without prepare the newest (far) samples were kept: the value is then wrong.
  GpInformationModel newest({&g}, info_options(100));
  EXPECT_GT(std::abs(newest.utility(X, 1) - exact), 1e-3);
}

// With the real GP (empty: the start of a mission) as the information model, three UAVs
// started together spread out: the joint T-optimality penalises correlated samples.
TEST(GpInformationModelTest, PlannerSpreadsTheFleetOnAnEmptyModel) {
  const AircraftModel model(AircraftParams::mako());
  const gp::GaussianProcess empty(hyper());
  const GpWindModel wind(empty, empty, empty);
  GpInformationModel info({&empty, &empty, &empty}, info_options(100));
  PlannerOptions options;
  options.weights = {0.0, 1.0, 0.0};
  options.goal.lower = options.goal.upper = Eigen::Vector3d::Zero();
  options.num_random = 100;
  options.spsa_iterations = 200;
  options.seed = 3;
  UavStart s;
  s.state.p_WB = Eigen::Vector3d(0, 0, 800);
  s.command = SliceControl{0.0, 30.0};
  Planner planner(model, wind, &info, options);
  const PlanResult plan = planner.plan({s, s, s}, 0.0);
  const auto& x = plan.trajectory.states;
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      EXPECT_GT((x[a][20].p_WB - x[b][20].p_WB).norm(), hyper().length_scales[0]) << a << " " << b;
    }
  }
  EXPECT_GT(plan.utility.information, 0.5);
  EXPECT_LE(plan.utility.information, 1.0);
}

}  // namespace
}  // namespace skyobs::planner
