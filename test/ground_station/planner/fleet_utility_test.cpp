// SPDX-License-Identifier: MIT
#include "skyobs/planner/fleet_utility.hpp"

#include <gtest/gtest.h>

#include "test_models.hpp"

namespace skyobs::planner {
namespace {

using firmware::AircraftModel;
using firmware::AircraftParams;

constexpr double kTight = 1e-12;  // rounding only

struct Fixture {
  AircraftModel model{AircraftParams::mako()};
  testing::SyntheticWind wind;
  testing::CoverageMap coverage;
  ControlLimits limits = ControlLimits::from_aircraft(model, 15.0);
  std::vector<UavStart> starts;
  FleetUtility::Options options;
  Fixture() {
    options.goal.lower = Eigen::Vector3d(-200, -200, 990);
    options.goal.upper = Eigen::Vector3d(200, 200, 1010);
    for (int j = 0; j < 3; ++j) {
      UavStart s;
      s.state.p_WB = Eigen::Vector3d(30.0 * j, 0, 800);
      s.state.psi = j;
      s.command = SliceControl{0.0, 30.0};
      starts.push_back(s);
    }
  }
  FeasibleSet set() const {
    std::vector<SliceControl> u0;
    for (const auto& s : starts) u0.push_back(s.command);
    return FeasibleSet(limits, 20, u0);
  }
};

TEST(GoalBoxTest, DistanceIsZeroInsideAndEuclideanOutside) {
  GoalBox b{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 2)};
  EXPECT_EQ(b.distance(Eigen::Vector3d(5, 5, 1)), 0.0);
  EXPECT_DOUBLE_EQ(b.distance(Eigen::Vector3d(5, 5, -3)), 3.0);
  EXPECT_DOUBLE_EQ(b.distance(Eigen::Vector3d(13, 14, 1)), 5.0);
  GoalBox bad{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1)};
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(FleetUtilityTest, RolloutFollowsTheAircraftModelInThePredictedWind) {
  Fixture f;
  f.wind.uniform = Eigen::Vector3d(2, -1, 0.5);
  const FeasibleSet set = f.set();
  Rng rng(1);
  const Eigen::VectorXd u = set.random_sequence(&rng);
  FleetTrajectory traj;
  rollout(f.model, f.wind, 15.0, 1.0, set, f.starts, 100.0, u, &traj);
  ASSERT_EQ(traj.samples.rows(), 60);
  firmware::AircraftState x = f.starts[1].state;
  for (int i = 0; i < 20; ++i) {
    x = f.model.propagate(x, to_command(set.control(u, 1, i), 15.0), 1.0, f.wind.uniform);
  }
  EXPECT_EQ(traj.states[1][20].p_WB, x.p_WB);
  EXPECT_EQ(traj.samples.row(20 + 19).head<3>().transpose(), x.p_WB);
  EXPECT_EQ(traj.samples(20, 3), 101.0);  // first sample of UAV 1 at t0 + dt
}

TEST(FleetUtilityTest, EnergyUtilityIsOneGlidingAndZeroAtFullPower) {
  Fixture f;
  f.options.weights = {1.0, 0.0, 0.0};
  for (auto& s : f.starts) s.command.p_in = 0.0;
  const FleetUtility utility(f.model, f.wind, nullptr, f.options);
  const FeasibleSet set = f.set();
  Eigen::VectorXd u = set.hold();
  EXPECT_NEAR(utility.evaluate(set, f.starts, 0.0, u).energy, 1.0, kTight);
  for (int k = 1; k < u.size(); k += 2) u[k] = f.model.params().max_input_power;
  set.project(&u);  // ramps up from 0 at one step per slice
  const double ramp = utility.evaluate(set, f.starts, 0.0, u).energy;
  // 25, 50, 75 W, then 100 W for 17 slices: 1 - (150 + 1700) / 2000.
  EXPECT_NEAR(ramp, 1.0 - 1850.0 / 2000.0, kTight);
}

TEST(FleetUtilityTest, GoalUtilityRewardsApproachingTheBox) {
  Fixture f;
  f.options.weights = {0.0, 0.0, 1.0};
  // Wide enough that the UAVs stay above or below it: d_b is the height difference.
  f.options.goal.lower = Eigen::Vector3d(-1e4, -1e4, 990);
  f.options.goal.upper = Eigen::Vector3d(1e4, 1e4, 1010);
  for (auto& s : f.starts) s.command = SliceControl{0.0, 100.0};
  const FleetUtility utility(f.model, f.wind, nullptr, f.options);
  const FeasibleSet set = f.set();
  // A straight climb at full power from below the box approaches at about V_zmax: U_G
  // near 1 (less the pull-up), and the thesis' printed sign would have made it -1.
  const UtilityTerms climb = utility.evaluate(set, f.starts, 0.0, set.hold());
  EXPECT_GT(climb.goal, 0.9);
  EXPECT_LE(climb.goal, 1.0);
  // Gliding down from below the box moves away from it.
  for (auto& s : f.starts) s.command = SliceControl{0.0, 0.0};
  const FeasibleSet glide_set = f.set();
  EXPECT_LT(utility.evaluate(glide_set, f.starts, 0.0, glide_set.hold()).goal, 0.0);
  // Inside the box in level flight: d_b stays 0, so does U_G.
  const double level = f.model.level_flight_power(15.0, firmware::kStraight);
  for (auto& s : f.starts) {
    s.state.p_WB.z() = 1000.0;
    s.command = SliceControl{0.0, level};
  }
  const FeasibleSet level_set = f.set();
  EXPECT_EQ(utility.evaluate(level_set, f.starts, 0.0, level_set.hold()).goal, 0.0);
}

TEST(FleetUtilityTest, EveryUtilityStaysInItsRange) {
  Fixture f;
  f.wind.uniform = Eigen::Vector3d(6, 0, 0);
  f.wind.updraft = 5.0;
  // The box is far to the east at the UAVs' height: a horizontal approach, with a tail
  // wind, exceeds V_zmax Delta T and must be clipped.
  f.options.goal.lower = Eigen::Vector3d(2000, -50, 780);
  f.options.goal.upper = Eigen::Vector3d(2100, 50, 820);
  for (const UtilityWeights& w :
       {UtilityWeights::all(), UtilityWeights::no_information(), UtilityWeights::no_energy()}) {
    f.options.weights = w;
    const FleetUtility utility(f.model, f.wind, &f.coverage, f.options);
    const FeasibleSet set = f.set();
    Rng rng(11);
    double max_goal = -2.0;
    for (int trial = 0; trial < 200; ++trial) {
      const UtilityTerms t = utility.evaluate(set, f.starts, 0.0, set.random_sequence(&rng));
      ASSERT_GE(t.energy, 0.0);
      ASSERT_LE(t.energy, 1.0);
      ASSERT_GE(t.information, 0.0);
      ASSERT_LE(t.information, 1.0);
      ASSERT_GE(t.goal, -1.0);
      ASSERT_LE(t.goal, 1.0);
      ASSERT_GE(t.total, -w.goal - kTight);
      ASSERT_LE(t.total, w.energy + w.information + w.goal + kTight);
      ASSERT_NEAR(t.total, w.energy * t.energy + w.information * t.information + w.goal * t.goal,
                  kTight);
      max_goal = std::max(max_goal, t.goal);
    }
    EXPECT_EQ(max_goal, 1.0);  // the clip was reached
  }
}

TEST(FleetUtilityTest, ScenarioWeightsAreThoseOfTheThesis) {
  EXPECT_DOUBLE_EQ(UtilityWeights::all().energy, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(UtilityWeights::no_information().information, 0.0);
  EXPECT_DOUBLE_EQ(UtilityWeights::no_information().goal, 0.5);
  EXPECT_DOUBLE_EQ(UtilityWeights::no_energy().energy, 0.0);
  EXPECT_DOUBLE_EQ(UtilityWeights::no_energy().information, 0.5);
}

TEST(FleetUtilityTest, MissingInformationModelOrBadWeightsThrow) {
  Fixture f;
  f.options.weights = UtilityWeights::all();
  EXPECT_THROW(FleetUtility(f.model, f.wind, nullptr, f.options), std::invalid_argument);
  f.options.weights = {-1.0, 0.0, 1.0};
  EXPECT_THROW(FleetUtility(f.model, f.wind, nullptr, f.options), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::planner
