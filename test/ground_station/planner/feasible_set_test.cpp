// SPDX-License-Identifier: MIT
#include "skyobs/planner/feasible_set.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace skyobs::planner {
namespace {

using firmware::AircraftModel;
using firmware::AircraftParams;

ControlLimits mako_limits() {
  return ControlLimits::from_aircraft(AircraftModel(AircraftParams::mako()), 15.0);
}

TEST(FeasibleSetTest, LimitsFollowTheAircraft) {
  const AircraftModel model(AircraftParams::mako());
  const ControlLimits limits = ControlLimits::from_aircraft(model, 15.0, 0.25);
  EXPECT_DOUBLE_EQ(limits.max_curvature, 1.0 / model.min_turn_radius(15.0));
  EXPECT_DOUBLE_EQ(limits.max_p_in, model.params().max_input_power);
  EXPECT_DOUBLE_EQ(limits.max_curvature_step, 0.5 * limits.max_curvature);
  // Every command of the box is within the aircraft's limits (R >= R_min, P in range).
  for (double kappa : {-limits.max_curvature, -1e-9, 0.0, 1e-9, limits.max_curvature}) {
    for (double p : {limits.min_p_in, limits.max_p_in}) {
      EXPECT_TRUE(model.within_limits(to_command(SliceControl{kappa, p}, 15.0)))
          << kappa << " " << p;
    }
  }
  EXPECT_THROW(ControlLimits::from_aircraft(model, 40.0), std::invalid_argument);
  EXPECT_THROW(ControlLimits::from_aircraft(model, 15.0, 0.0), std::invalid_argument);
}

TEST(FeasibleSetTest, CurvatureIsContinuousThroughStraightFlight) {
  EXPECT_TRUE(std::isinf(to_command(SliceControl{0.0, 10.0}, 15.0).turn_radius));
  EXPECT_DOUBLE_EQ(to_command(SliceControl{0.02, 10.0}, 15.0).turn_radius, 50.0);
  EXPECT_DOUBLE_EQ(to_command(SliceControl{-0.02, 10.0}, 15.0).turn_radius, -50.0);
  EXPECT_EQ(from_command(to_command(SliceControl{-0.02, 10.0}, 15.0)).curvature, -0.02);
  EXPECT_EQ(from_command(firmware::AircraftCommand{}).curvature, 0.0);
  // A tiny curvature of either sign flies (almost) the straight line: the rollout is
  // continuous in kappa across 0.
  const AircraftModel model(AircraftParams::mako());
  firmware::AircraftState x;
  const auto straight = model.propagate(x, to_command(SliceControl{0.0, 30.0}, 15.0), 1.0);
  for (double kappa : {-1e-12, 1e-12}) {
    const auto near = model.propagate(x, to_command(SliceControl{kappa, 30.0}, 15.0), 1.0);
    EXPECT_NEAR((near.p_WB - straight.p_WB).norm(), 0.0, 1e-9);
  }
}

TEST(FeasibleSetTest, ProjectionAlwaysKeepsTheConstraints) {
  const ControlLimits limits = mako_limits();
  const FeasibleSet set(limits, 20, {{0.0, 30.0}, {limits.max_curvature, 100.0}, {-0.01, 0.0}});
  Rng rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::VectorXd u(set.dimension());
    for (int k = 0; k < u.size(); ++k) {
      // Up to three times the box, either side, and the odd NaN.
      u[k] = rng.uniform(-3.0, 3.0) * set.upper()[k];
      if (rng.uniform() < 0.01) u[k] = std::numeric_limits<double>::quiet_NaN();
    }
    set.project(&u);
    ASSERT_TRUE(set.contains(u)) << "trial " << trial;
    // Idempotent: a feasible vector is left unchanged.
    Eigen::VectorXd again = u;
    set.project(&again);
    ASSERT_TRUE(again == u) << "trial " << trial;
  }
  EXPECT_TRUE(set.contains(set.hold()));
  for (int trial = 0; trial < 100; ++trial) EXPECT_TRUE(set.contains(set.random_sequence(&rng)));
  Eigen::VectorXd wrong(3);
  EXPECT_THROW(set.project(&wrong), std::invalid_argument);
}

TEST(FeasibleSetTest, RateLimitIsEnforcedFromTheCurrentCommand) {
  const ControlLimits limits = mako_limits();
  const FeasibleSet set(limits, 3, {{0.0, 0.0}});
  Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
  u[0] = limits.max_curvature;  // straight to the tightest turn at once: too fast
  u[1] = 100.0;
  set.project(&u);
  EXPECT_DOUBLE_EQ(u[0], limits.max_curvature_step);
  EXPECT_DOUBLE_EQ(u[1], limits.max_p_in_step);
  // The next slices asked for 0 and get it, one step at a time at most.
  EXPECT_DOUBLE_EQ(u[2], 0.0);
  EXPECT_DOUBLE_EQ(u[3], 0.0);
}

TEST(FeasibleSetTest, OutOfBoxInitialCommandIsClampedAndBadInputThrows) {
  const ControlLimits limits = mako_limits();
  const FeasibleSet set(limits, 2, {{1.0, 500.0}});
  EXPECT_DOUBLE_EQ(set.initial()[0].curvature, limits.max_curvature);
  EXPECT_DOUBLE_EQ(set.initial()[0].p_in, limits.max_p_in);
  EXPECT_THROW(FeasibleSet(limits, 0, {{0.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(FeasibleSet(limits, 2, {}), std::invalid_argument);
  ControlLimits bad = limits;
  bad.max_p_in_step = -1.0;
  EXPECT_THROW(FeasibleSet(bad, 2, {{0.0, 0.0}}), std::invalid_argument);
}

TEST(FeasibleSetTest, RngIsReproducibleAndInRange) {
  Rng a(42), b(42);
  double signs = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform();
    EXPECT_EQ(u, b.uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    signs += a.sign();
    b.sign();
  }
  EXPECT_LT(std::abs(signs), 150.0);  // 1000 fair signs: |sum| < 4.7 sigma
}

}  // namespace
}  // namespace skyobs::planner
