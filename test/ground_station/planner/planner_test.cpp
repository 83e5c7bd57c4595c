// SPDX-License-Identifier: MIT
#include "skyobs/planner/planner.hpp"

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "test_models.hpp"

namespace skyobs::planner {
namespace {

using firmware::AircraftModel;
using firmware::AircraftParams;

std::vector<UavStart> same_start(int n, const Eigen::Vector3d& p_W, double psi,
                                 const SliceControl& command) {
  UavStart s;
  s.state.p_WB = p_W;
  s.state.psi = psi;
  s.command = command;
  return std::vector<UavStart>(n, s);
}

double min_pairwise_distance(const PlanResult& plan, int slice) {
  double d = INFINITY;
  const auto& x = plan.trajectory.states;
  for (std::size_t a = 0; a < x.size(); ++a) {
    for (std::size_t b = a + 1; b < x.size(); ++b) {
      d = std::min(d, (x[a][slice].p_WB - x[b][slice].p_WB).norm());
    }
  }
  return d;
}

// Thesis fig. 1.5 b: a synthetic utility map and current field in 2D; three UAVs started
// together spread out rather than visit the same places, and beat the best plan of one
// UAV flown by all three.
TEST(PlannerTest, ThreeUavsSpreadOutOverAUtilityMap) {
  const AircraftModel model(AircraftParams::mako());
  testing::SyntheticWind current;
  current.uniform = Eigen::Vector3d(3.0, 1.0, 0.0);
  testing::CoverageMap map;
  PlannerOptions options;
  options.weights = {0.0, 1.0, 0.0};
  options.goal.lower = options.goal.upper = Eigen::Vector3d::Zero();
  options.seed = 2;
  const double level = model.level_flight_power(15.0, firmware::kStraight);
  Planner fleet(model, current, &map, options);
  const PlanResult plan = fleet.plan(same_start(3, {0, 0, 800}, 0.3, {0.0, level}), 0.0);
  EXPECT_GT(min_pairwise_distance(plan, 20), 3 * map.rho);

  // The same search for one UAV, its plan replicated for the fleet.
  Planner single(model, current, &map, options);
  const PlanResult alone = single.plan(same_start(1, {0, 0, 800}, 0.3, {0.0, level}), 0.0);
  Eigen::VectorXd replicated(3 * alone.controls.size());
  replicated << alone.controls, alone.controls, alone.controls;
  const FeasibleSet set(fleet.limits(), options.num_slices,
                        std::vector<SliceControl>(3, SliceControl{0.0, level}));
  const UtilityTerms together =
      fleet.utility().evaluate(set, same_start(3, {0, 0, 800}, 0.3, {0.0, level}), 0.0, replicated);
  EXPECT_GT(plan.utility.information, together.information + 0.3);
  EXPECT_GE(plan.utility.total, plan.random_search_utility.total);
}

// Energy and goal only, started in an updraft below the box: the plan circles in the
// updraft and climbs, for less energy than the cheapest straight climb to the same height.
TEST(PlannerTest, CirclesInAnUpdraftAndClimbsForLessEnergyThanAStraightClimb) {
  const AircraftModel model(AircraftParams::mako());
  testing::SyntheticWind thermal;
  thermal.updraft = 3.0;
  thermal.radius = 50.0;
  PlannerOptions options;
  options.weights = UtilityWeights::no_information();
  // 40 m above: once there, climbing further earns nothing and energy decides.
  options.goal.lower = Eigen::Vector3d(-5000, -5000, 840);
  options.goal.upper = Eigen::Vector3d(5000, 5000, 860);
  options.seed = 4;
  const double level = model.level_flight_power(15.0, firmware::kStraight);
  const std::vector<UavStart> start = same_start(1, {0, 0, 800}, 0.0, {0.0, level});
  Planner planner(model, thermal, nullptr, options);
  const PlanResult plan = planner.plan(start, 0.0);

  const auto& x = plan.trajectory.states[0];
  double turned = 0.0, farthest = 0.0;
  for (int k = 1; k <= 20; ++k) {
    turned += std::abs(firmware::wrap_heading(x[k].psi - x[k - 1].psi));
    farthest = std::max(farthest, x[k].p_WB.head<2>().norm());
  }
  EXPECT_GT(turned, 2.0 * M_PI);              // at least one full circle
  EXPECT_LT(farthest, 2.0 * thermal.radius);  // a straight line would be 300 m away
  const double climb = x[20].p_WB.z() - x[0].p_WB.z();
  EXPECT_GT(climb, 30.0);
  const double energy = x[0].energy_j - x[20].energy_j;

  // The cheapest constant-power straight flight that climbs as much in the same field
  // (bisection on P_in; monotone). If full power cannot, a straight climb cannot at all.
  auto straight_climb = [&](double p_in) {
    PlannerOptions o = options;
    o.num_random = 0;
    o.spsa_iterations = 0;
    Planner hold(model, thermal, nullptr, o);
    const PlanResult r = hold.plan(same_start(1, {0, 0, 800}, 0.0, {0.0, p_in}), 0.0);
    return r.trajectory.states[0][20].p_WB.z() - 800.0;
  };
  const double p_max = model.params().max_input_power;
  ASSERT_GE(straight_climb(p_max), climb);  // else the comparison below is void
  double lo = 0.0, hi = p_max;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (straight_climb(mid) >= climb ? hi : lo) = mid;
  }
  const double straight_energy = hi * 20.0;
  std::cout << "updraft plan: climbs " << climb << " m, turns " << turned << " rad, for " << energy
            << " J; straight climb: " << straight_energy << " J\n";
  EXPECT_LT(energy, 0.5 * straight_energy);
}

TEST(PlannerTest, SameSeedSamePlanBitForBit) {
  const AircraftModel model(AircraftParams::mako());
  testing::SyntheticWind wind;
  wind.uniform = Eigen::Vector3d(2, 0, 0);
  wind.updraft = 2.0;
  testing::CoverageMap map;
  PlannerOptions options;
  options.weights = UtilityWeights::all();
  options.goal.lower = Eigen::Vector3d(-200, -200, 990);
  options.goal.upper = Eigen::Vector3d(200, 200, 1010);
  options.num_random = 50;
  options.spsa_iterations = 100;
  options.seed = 17;
  std::vector<UavStart> starts = same_start(3, {0, 0, 800}, 0.0, {0.01, 40.0});
  starts[1].state.p_WB.x() = 50.0;
  starts[2].state.psi = 2.0;
  Planner a(model, wind, &map, options);
  Planner b(model, wind, &map, options);
  const PlanResult pa = a.plan(starts, 10.0);
  const PlanResult pb = b.plan(starts, 10.0);
  EXPECT_TRUE(pa.controls == pb.controls);
  EXPECT_EQ(pa.utility.total, pb.utility.total);
  EXPECT_EQ(pa.evaluations, 1 + 50 + 8 + 200 + 1);
  // Planning twice with one planner gives the same plan too (no state carried over).
  EXPECT_TRUE(a.plan(starts, 10.0).controls == pa.controls);
  options.seed = 18;
  Planner c(model, wind, &map, options);
  EXPECT_FALSE(c.plan(starts, 10.0).controls == pa.controls);
  // The plan is feasible and its commands are within the aircraft's limits.
  const FeasibleSet set(a.limits(), 20, {{0.01, 40.0}, {0.01, 40.0}, {0.01, 40.0}});
  EXPECT_TRUE(set.contains(pa.controls));
  for (const auto& uav : pa.commands) {
    ASSERT_EQ(uav.size(), 20u);
    for (const auto& u : uav) EXPECT_TRUE(model.within_limits(u));
  }
}

TEST(PlannerTest, BadInputThrows) {
  const AircraftModel model(AircraftParams::mako());
  testing::SyntheticWind wind;
  PlannerOptions options;
  options.weights = UtilityWeights::no_information();
  options.goal.lower = options.goal.upper = Eigen::Vector3d::Zero();
  Planner p(model, wind, nullptr, options);
  EXPECT_THROW(p.plan({}, 0.0), std::invalid_argument);
  auto starts = same_start(1, {NAN, 0, 0}, 0.0, {0.0, 0.0});
  EXPECT_THROW(p.plan(starts, 0.0), std::invalid_argument);
  options.c_fraction = 0.0;
  EXPECT_THROW(Planner(model, wind, nullptr, options), std::invalid_argument);
  options = PlannerOptions{};  // All weights, no information model
  EXPECT_THROW(Planner(model, wind, nullptr, options), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::planner
