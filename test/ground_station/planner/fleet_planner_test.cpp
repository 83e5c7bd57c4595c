// SPDX-License-Identifier: MIT
#include "skyobs/planner/fleet_planner.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace skyobs::planner {
namespace {

gp_model_t model(int n) {
  gp_model_t m{};
  m.utime = 100000000;
  for (int c = 0; c < 3; ++c) {
    gp_hyperparameters_t& h = m.hyperparameters[c];
    h.length_scale[0] = h.length_scale[1] = 50.0;
    h.length_scale[2] = 20.0;
    h.length_scale_t = 80.0;
    h.sigma_f = 1.0;
    h.sigma_n = 0.2;
    h.log_marginal_likelihood = NAN;
  }
  for (int k = 0; k < n; ++k) {
    gp_sample_t s{};
    s.utime = 1000000LL * k;
    s.uav_id = k % 3;
    s.p_W[0] = 80.0 * std::cos(0.2 * k);
    s.p_W[1] = 80.0 * std::sin(0.2 * k);
    s.p_W[2] = 800.0 + 0.2 * k;
    s.wind_W[0] = 1.0;
    s.wind_W[1] = 0.0;
    s.wind_W[2] = 2.0 * std::exp(-(s.p_W[0] * s.p_W[0] + s.p_W[1] * s.p_W[1]) / 5000.0);
    m.samples.push_back(s);
  }
  m.num_samples = n;
  return m;
}

aircraft_state_t state(int uav, std::int64_t utime) {
  aircraft_state_t s{};
  s.utime = utime;
  s.uav_id = uav;
  s.p_WB[0] = 30.0 * uav;
  s.p_WB[2] = 800.0;
  s.psi = 0.5 * uav;
  s.airspeed = 15.0;
  s.command.uav_id = uav;
  s.command.turn_radius = INFINITY;
  s.command.p_in = 30.0;
  s.command.airspeed = 15.0;
  return s;
}

FleetPlannerConfig config() {
  FleetPlannerConfig c;
  c.planner.weights = UtilityWeights::all();
  c.planner.goal.lower = Eigen::Vector3d(-200, -200, 990);
  c.planner.goal.upper = Eigen::Vector3d(200, 200, 1010);
  c.planner.num_random = 30;
  c.planner.spsa_iterations = 60;
  c.seed = 5;
  return c;
}

TEST(FleetPlannerTest, PlansEveryUavFromTheMessages) {
  FleetPlanner planner(config());
  EXPECT_FALSE(planner.ready());
  EXPECT_THROW(planner.plan(100000000), std::logic_error);
  planner.set_model(model(90));
  for (int j = 0; j < 3; ++j) planner.set_state(state(j, 99500000));
  ASSERT_TRUE(planner.ready());
  const std::vector<control_plan_t> plans = planner.plan(100000000);
  ASSERT_EQ(plans.size(), 3u);
  const firmware::AircraftModel model(firmware::AircraftParams::mako());
  for (int j = 0; j < 3; ++j) {
    const control_plan_t& p = plans[j];
    EXPECT_EQ(p.uav_id, j);
    EXPECT_EQ(p.plan_id, 0);
    EXPECT_EQ(p.start_utime, 100000000);
    EXPECT_EQ(p.slice_duration_us, 1000000);
    ASSERT_EQ(p.num_slices, 20);
    ASSERT_EQ(p.turn_radius.size(), 20u);
    ASSERT_EQ(p.p_in.size(), 20u);
    for (int i = 0; i < 20; ++i) {
      firmware::AircraftCommand u;
      u.turn_radius = p.turn_radius[i];
      u.p_in = p.p_in[i];
      u.airspeed = p.airspeed;
      EXPECT_TRUE(model.within_limits(u)) << j << " " << i;
      EXPECT_NE(u.turn_radius, 0.0);
    }
    EXPECT_EQ(p.utility, planner.last_result()->utility.total);
    EXPECT_GE(p.utility_information, 0.0);
    EXPECT_LE(p.utility_information, 1.0);
  }
  EXPECT_EQ(planner.plan(100000000)[0].plan_id, 1);
}

// A UAV never heard of (a live vehicle not on the air yet) holds back no other's plan: the
// fleet planned is the UAVs with a state, and the silent one gets an empty plan.
TEST(FleetPlannerTest, PlansTheUavsHeardOfAndLeavesTheOthersEmpty) {
  FleetPlanner planner(config());
  planner.set_model(model(90));
  EXPECT_FALSE(planner.ready());  // no state yet
  planner.set_state(state(0, 99500000));
  planner.set_state(state(2, 99500000));
  ASSERT_TRUE(planner.ready());
  const std::vector<control_plan_t> plans = planner.plan(100000000);
  ASSERT_EQ(plans.size(), 3u);
  for (int j : {0, 2}) {
    EXPECT_EQ(plans[j].plan_id, 0);
    EXPECT_EQ(plans[j].num_slices, 20);
  }
  EXPECT_EQ(plans[1].uav_id, 1);
  EXPECT_EQ(plans[1].plan_id, -1);
  EXPECT_EQ(plans[1].num_slices, 0);
  EXPECT_TRUE(plans[1].turn_radius.empty());
  planner.set_state(state(1, 99700000));
  EXPECT_EQ(planner.plan(100000000)[1].num_slices, 20);  // heard: planned with the others
}

TEST(FleetPlannerTest, SameMessagesSamePlans) {
  auto run = [] {
    FleetPlanner planner(config());
    planner.set_model(model(60));
    for (int j = 0; j < 3; ++j) planner.set_state(state(j, 99000000 + 100000 * j));
    return planner.plan(100000000);
  };
  const auto a = run();
  const auto b = run();
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(a[j].turn_radius, b[j].turn_radius);
    EXPECT_EQ(a[j].p_in, b[j].p_in);
  }
}

TEST(FleetPlannerTest, BadMessagesThrow) {
  FleetPlanner planner(config());
  EXPECT_THROW(planner.set_state(state(3, 0)), std::invalid_argument);
  aircraft_state_t zero_radius = state(0, 0);
  zero_radius.command.turn_radius = 0.0;
  EXPECT_THROW(planner.set_state(zero_radius), std::invalid_argument);
  gp_model_t bad = model(10);
  bad.hyperparameters[1].sigma_n = -1.0;
  EXPECT_THROW(planner.set_model(bad), std::invalid_argument);
  planner.set_model(model(10));
  for (int j = 0; j < 3; ++j) planner.set_state(state(j, 200000000));
  EXPECT_THROW(planner.plan(100000000), std::invalid_argument);  // states from the future
  FleetPlannerConfig c = config();
  c.num_uavs = 0;
  EXPECT_THROW(FleetPlanner{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::planner
