// SPDX-License-Identifier: MIT
#include "skyobs/firmware/trajectory_executor.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace skyobs::firmware {
namespace {

using ::testing::HasSubstr;

constexpr std::int64_t kSecond = 1000000;  // [us]

// A thesis-shaped plan: 20 slices of 1 s (1.4.1.4), turning on radius_k = 40 + 5 k with
// alternating sides, P_in = 30 + k W.
Plan make_plan(std::int64_t id, std::int64_t start, int slices = 20) {
  Plan p;
  p.plan_id = id;
  p.publish_utime = start;
  p.start_utime = start;
  p.slice_duration_us = kSecond;
  p.airspeed = 15.0;
  p.num_slices = slices;
  for (int k = 0; k < slices; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    p.turn_radius[i] = (k % 2 == 0 ? 1.0 : -1.0) * (40.0 + 5.0 * k);
    p.p_in[i] = 30.0 + k;
  }
  return p;
}

class ExecutorTest : public ::testing::Test {
 protected:
  AircraftModel model_{AircraftParams::mako()};
  TrajectoryExecutor exec_{model_, ExecutorConfig{}};
};

TEST_F(ExecutorTest, LoitersLevelBeforeAnyPlan) {
  const ExecutorCommand c = exec_.command_at(0);
  EXPECT_TRUE(c.loiter());
  EXPECT_EQ(c.slice_index, -1);
  EXPECT_EQ(c.command.turn_radius, 50.0);
  EXPECT_EQ(c.command.airspeed, 15.0);
  EXPECT_NEAR(c.command.p_in, model_.level_flight_power(15.0, 50.0), 1e-12);
  EXPECT_NEAR(c.gamma_target, 0.0, 1e-12);  // level: the loiter neither climbs nor sinks
}

TEST_F(ExecutorTest, ExecutesSlicesInOrderThenLoiters) {
  const Plan plan = make_plan(1, 10 * kSecond);
  ASSERT_EQ(exec_.submit(plan, 10 * kSecond), PlanStatus::kAccepted);
  EXPECT_THAT(exec_.last_report().message.data(), HasSubstr("plan 1 accepted: 20 slices"));
  struct Expect {
    std::int64_t t;
    int slice;
  };
  for (const Expect& e :
       {Expect{10 * kSecond, 0}, Expect{11 * kSecond - 1, 0}, Expect{11 * kSecond, 1},
        Expect{17 * kSecond + 400000, 7}, Expect{30 * kSecond - 1, 19}}) {
    const ExecutorCommand c = exec_.command_at(e.t);
    SCOPED_TRACE(e.t);
    EXPECT_EQ(c.plan_id, 1);
    EXPECT_EQ(c.slice_index, e.slice);
    EXPECT_EQ(c.command.turn_radius, plan.turn_radius[static_cast<std::size_t>(e.slice)]);
    EXPECT_EQ(c.command.p_in, plan.p_in[static_cast<std::size_t>(e.slice)]);
    EXPECT_EQ(c.gamma_target, model_.performance(c.command).gamma_target);
  }
  const ExecutorCommand after = exec_.command_at(30 * kSecond);  // the plan ran out
  EXPECT_TRUE(after.loiter());
  EXPECT_EQ(after.command.turn_radius, 50.0);
}

TEST_F(ExecutorTest, FutureplanWaitsAndTheCurrentOneContinues) {
  ASSERT_EQ(exec_.submit(make_plan(1, 0), 0), PlanStatus::kAccepted);
  Plan later = make_plan(2, 8 * kSecond);
  later.publish_utime = 3 * kSecond;
  ASSERT_EQ(exec_.submit(later, 3 * kSecond), PlanStatus::kAccepted);
  EXPECT_EQ(exec_.pending_plans(), 1);
  EXPECT_EQ(exec_.command_at(7 * kSecond).plan_id, 1);
  EXPECT_EQ(exec_.command_at(8 * kSecond).plan_id, 2);
  EXPECT_EQ(exec_.pending_plans(), 0);
}

// Hand-over mid-slice: plan 2 starts at 5.5 s, in the middle of plan 1's slice 5.
TEST_F(ExecutorTest, HandsOverMidSlice) {
  const Plan first = make_plan(1, 0);
  ASSERT_EQ(exec_.submit(first, 0), PlanStatus::kAccepted);
  Plan second = make_plan(2, 5 * kSecond + 500000);
  second.publish_utime = 4 * kSecond + 300000;
  for (auto& r : second.turn_radius) r = kStraight;
  ASSERT_EQ(exec_.submit(second, 4 * kSecond + 300000), PlanStatus::kAccepted);

  ExecutorCommand c = exec_.command_at(5 * kSecond + 499999);
  EXPECT_EQ(c.plan_id, 1);
  EXPECT_EQ(c.slice_index, 5);
  EXPECT_EQ(c.command.turn_radius, first.turn_radius[5]);
  c = exec_.command_at(5 * kSecond + 500000);
  EXPECT_EQ(c.plan_id, 2);
  EXPECT_EQ(c.slice_index, 0);
  EXPECT_EQ(c.command.turn_radius, kStraight);
  // Slices of the new plan count from its own start.
  EXPECT_EQ(exec_.command_at(6 * kSecond + 499999).slice_index, 0);
  EXPECT_EQ(exec_.command_at(6 * kSecond + 500000).slice_index, 1);
  EXPECT_EQ(exec_.command_at(6 * kSecond + 500000).command.p_in, second.p_in[1]);
}

TEST_F(ExecutorTest, PlanStartingNowTakesOverAtOnce) {
  ASSERT_EQ(exec_.submit(make_plan(1, 0), 0), PlanStatus::kAccepted);
  exec_.command_at(3 * kSecond);
  ASSERT_EQ(exec_.submit(make_plan(2, 3 * kSecond), 3 * kSecond), PlanStatus::kAccepted);
  EXPECT_EQ(exec_.current_plan().plan_id, 2);
  EXPECT_EQ(exec_.command_at(3 * kSecond).slice_index, 0);
}

// A plan that starts before a waiting one supersedes it; one that starts after keeps it.
TEST_F(ExecutorTest, NewerPlanSupersedesLaterStartingPendingPlans) {
  ASSERT_EQ(exec_.submit(make_plan(1, 0), 0), PlanStatus::kAccepted);
  Plan a = make_plan(2, 12 * kSecond);
  a.publish_utime = kSecond;
  Plan b = make_plan(3, 10 * kSecond);
  b.publish_utime = 2 * kSecond;
  Plan c = make_plan(4, 15 * kSecond);
  c.publish_utime = 2 * kSecond;
  ASSERT_EQ(exec_.submit(a, kSecond), PlanStatus::kAccepted);
  ASSERT_EQ(exec_.submit(b, 2 * kSecond), PlanStatus::kAccepted);  // drops a
  EXPECT_EQ(exec_.pending_plans(), 1);
  ASSERT_EQ(exec_.submit(c, 2 * kSecond), PlanStatus::kAccepted);  // after b: both wait
  EXPECT_EQ(exec_.pending_plans(), 2);
  EXPECT_EQ(exec_.command_at(9 * kSecond).plan_id, 1);
  EXPECT_EQ(exec_.command_at(12 * kSecond).plan_id, 3);  // a never flies
  EXPECT_EQ(exec_.command_at(15 * kSecond).plan_id, 4);
  // Jumping past several starts at once promotes the latest.
  TrajectoryExecutor other(model_, ExecutorConfig{});
  ASSERT_EQ(other.submit(b, 2 * kSecond), PlanStatus::kAccepted);
  ASSERT_EQ(other.submit(c, 2 * kSecond), PlanStatus::kAccepted);
  EXPECT_EQ(other.command_at(16 * kSecond).plan_id, 4);
}

TEST_F(ExecutorTest, RefusesWhenTheQueueIsFull) {
  for (int i = 0; i < kMaxPendingPlans; ++i) {
    Plan p = make_plan(i + 1, (10 + i) * kSecond);
    p.publish_utime = 0;
    ASSERT_EQ(exec_.submit(p, 0), PlanStatus::kAccepted);
  }
  Plan p = make_plan(100, 30 * kSecond);
  p.publish_utime = 0;
  EXPECT_EQ(exec_.submit(p, 0), PlanStatus::kQueueFull);
}

struct Refusal {
  const char* name;
  std::function<void(Plan&)> spoil;
  PlanStatus status;
  const char* message;
};

// Each refusal leaves plan 5 in force, and the report says why.
TEST_F(ExecutorTest, RefusedPlansChangeNothingAndSayWhy) {
  const std::int64_t now = 4 * kSecond + 200000;  // plan 5's slice 4
  const std::vector<Refusal> refusals = {
      {"duplicate id", [](Plan& p) { p.plan_id = 5; }, PlanStatus::kStale,
       "plan 5 refused: stale, plan 5 was already accepted"},
      {"older id", [](Plan& p) { p.plan_id = 3; }, PlanStatus::kStale, "stale"},
      {"published long ago", [&](Plan& p) { p.publish_utime = now - 3 * kSecond; },
       PlanStatus::kStale, "older than 2000000 us"},
      {"already over",
       [&](Plan& p) {
         p.start_utime = 0;
         p.num_slices = 4;
       },
       PlanStatus::kStale, "it ended at 4000000 us"},
      {"starts in the past", [&](Plan& p) { p.start_utime = now - 1; }, PlanStatus::kStartsInPast,
       "starts at 4199999 us, in the past of 4200000 us"},
      {"radius below minimum", [](Plan& p) { p.turn_radius[3] = -12.0; }, PlanStatus::kBreaksLimits,
       "slice 3 turn radius -12 m below the minimum 16.9"},
      {"zero radius", [](Plan& p) { p.turn_radius[0] = 0.0; }, PlanStatus::kBreaksLimits,
       "slice 0 turn radius 0 m"},
      {"power above max", [](Plan& p) { p.p_in[7] = 250.0; }, PlanStatus::kBreaksLimits,
       "slice 7 P_in 250 W outside [0, 100] W"},
      {"negative power", [](Plan& p) { p.p_in[1] = -1.0; }, PlanStatus::kBreaksLimits, "P_in -1 W"},
      {"airspeed too low", [](Plan& p) { p.airspeed = 10.0; }, PlanStatus::kBreaksLimits,
       "airspeed 10 m/s outside [12, 25] m/s"},
      {"nan radius", [](Plan& p) { p.turn_radius[2] = std::nan(""); }, PlanStatus::kNotFinite,
       "slice 2 has R = nan m"},
      {"nan power", [](Plan& p) { p.p_in[9] = std::nan(""); }, PlanStatus::kNotFinite, "slice 9"},
      {"inf power", [](Plan& p) { p.p_in[9] = std::numeric_limits<double>::infinity(); },
       PlanStatus::kNotFinite, "slice 9"},
      {"nan airspeed", [](Plan& p) { p.airspeed = std::nan(""); }, PlanStatus::kNotFinite,
       "airspeed nan m/s is not finite"},
      {"no slices", [](Plan& p) { p.num_slices = 0; }, PlanStatus::kMalformed,
       "0 slices, expected 1 to 64"},
      {"too many slices", [](Plan& p) { p.num_slices = kMaxPlanSlices + 1; },
       PlanStatus::kMalformed, "65 slices"},
      {"zero slice duration", [](Plan& p) { p.slice_duration_us = 0; }, PlanStatus::kMalformed,
       "slice duration 0 us"},
      {"end overflows",
       [](Plan& p) { p.slice_duration_us = std::numeric_limits<std::int64_t>::max() / 4; },
       PlanStatus::kMalformed, "overflow"},
      {"negative id", [](Plan& p) { p.plan_id = -2; }, PlanStatus::kMalformed,
       "plan_id must be >= 0"},
  };
  const Plan running = make_plan(5, 0);
  ASSERT_EQ(exec_.submit(running, 0), PlanStatus::kAccepted);
  const ExecutorCommand before = exec_.command_at(now);
  ASSERT_EQ(before.plan_id, 5);
  for (const Refusal& r : refusals) {
    SCOPED_TRACE(r.name);
    Plan p = make_plan(6, now);
    r.spoil(p);
    EXPECT_EQ(exec_.submit(p, now), r.status);
    EXPECT_EQ(exec_.last_report().status, r.status);
    EXPECT_THAT(exec_.last_report().message.data(), HasSubstr(r.message));
    EXPECT_EQ(exec_.pending_plans(), 0);
    EXPECT_EQ(exec_.last_accepted_id(), 5);
    const ExecutorCommand c = exec_.command_at(now);
    EXPECT_EQ(c.plan_id, 5);
    EXPECT_EQ(c.slice_index, 4);
    EXPECT_EQ(c.command.turn_radius, before.command.turn_radius);
  }
  // Once refusals are done, a good plan is still accepted.
  EXPECT_EQ(exec_.submit(make_plan(6, now), now), PlanStatus::kAccepted);
  EXPECT_EQ(exec_.command_at(now).plan_id, 6);
}

// Plans at the exact limits (as a planner clamping with the same model produces) and
// straight slices (+inf and -inf) are accepted.
TEST_F(ExecutorTest, AcceptsPlansAtTheLimitsAndStraightSlices) {
  Plan p = make_plan(1, 0, 4);
  p.airspeed = 12.0;
  p.turn_radius = {};
  p.turn_radius[0] = model_.min_turn_radius(12.0);
  p.turn_radius[1] = -model_.min_turn_radius(12.0);
  p.turn_radius[2] = kStraight;
  p.turn_radius[3] = -kStraight;
  p.p_in[0] = 0.0;
  p.p_in[1] = 100.0;
  ASSERT_EQ(exec_.submit(p, 0), PlanStatus::kAccepted) << exec_.last_report().message.data();
  EXPECT_EQ(exec_.command_at(3 * kSecond).command.turn_radius, -kStraight);
  EXPECT_EQ(exec_.command_at(3 * kSecond).gamma_target,
            model_.performance(AircraftCommand{kStraight, p.p_in[3], 12.0}).gamma_target);
}

TEST(ExecutorConfigTest, LoiterRadiusMustBeFlyable) {
  const AircraftModel model(AircraftParams::mako());
  ExecutorConfig c;
  c.loiter_radius = 10.0;
  EXPECT_THAT([&] { TrajectoryExecutor e(model, c); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ExecutorConfig.loiter_radius = 10: expected a finite signed radius "
                            "with |R| >= 16.9")));
  c.loiter_radius = kStraight;
  EXPECT_THROW(TrajectoryExecutor(model, c), std::invalid_argument);
  c.loiter_radius = -60.0;  // right-hand circle
  TrajectoryExecutor right(model, c);
  EXPECT_EQ(right.command_at(0).command.turn_radius, -60.0);
  c.max_plan_age_us = -1;
  EXPECT_THROW(TrajectoryExecutor(model, c), std::invalid_argument);
}

// --- Path-following mode -------------------------------------------------------------

// 1 km east at 150 m, a left U-turn of 40 m, 1 km west.
std::vector<PathSegment> u_turn_path() {
  std::vector<PathSegment> p(3);
  p[0].p_W = Eigen::Vector3d(0.0, 0.0, 150.0);
  p[0].length = 1000.0;
  p[1].p_W = Eigen::Vector3d(1000.0, 0.0, 150.0);
  p[1].turn_radius = 40.0;
  p[1].length = 3.14159265358979323846 * 40.0;
  p[2].p_W = Eigen::Vector3d(1000.0, 80.0, 150.0);
  p[2].psi = 3.14159265358979323846;
  p[2].length = 1000.0;
  return p;
}

PathPlan make_path_plan(std::int64_t id, std::int64_t publish, const std::vector<PathSegment>& s) {
  PathPlan p;
  p.path_id = id;
  p.publish_utime = publish;
  p.airspeed = 15.0;
  p.segments = s.data();
  p.num_segments = static_cast<int>(s.size());
  return p;
}

NavigationState nav_at(double x, double y, double psi) {
  NavigationState nav;
  nav.p_WB = Eigen::Vector3d(x, y, 150.0);
  nav.v_WB_W = Eigen::Vector3d(15.0 * std::cos(psi), 15.0 * std::sin(psi), 0.0);
  nav.psi = psi;
  return nav;
}

TEST_F(ExecutorTest, FollowsAnAcceptedPathInClosedLoop) {
  const auto path = u_turn_path();
  ASSERT_EQ(exec_.submit_path(make_path_plan(3, 0, path), 0), PathStatus::kAccepted);
  EXPECT_THAT(exec_.last_path_report().message.data(),
              HasSubstr("path 3 accepted: 3 segments, 2125.7 m at 15 m/s"));
  EXPECT_TRUE(exec_.following_path());
  // Before the first state estimate: straight and level at the path's airspeed.
  ExecutorCommand c = exec_.command_at(0);
  EXPECT_TRUE(c.following_path());
  EXPECT_FALSE(c.loiter());
  EXPECT_EQ(c.plan_id, 3);
  EXPECT_EQ(c.slice_index, -1);
  EXPECT_EQ(c.command.turn_radius, kStraight);
  // 10 m right of the first leg: the guidance turns left, towards it.
  c = exec_.command_at(kSecond, nav_at(100.0, -10.0, 0.0));
  EXPECT_EQ(c.segment_index, 0);
  EXPECT_NEAR(c.cross_track, -10.0, 1e-12);
  EXPECT_GT(c.command.turn_radius, 0.0);
  EXPECT_TRUE(model_.within_limits(c.command));
  EXPECT_EQ(c.gamma_target, model_.performance(c.command).gamma_target);
  // Without a state estimate the last guidance command holds.
  const ExecutorCommand held = exec_.command_at(kSecond + 50000);
  EXPECT_EQ(held.command.turn_radius, c.command.turn_radius);
  EXPECT_EQ(held.segment_index, 0);
  // Past the end of the first leg: the U-turn, then the return leg.
  EXPECT_EQ(exec_.command_at(70 * kSecond, nav_at(1001.0, 0.0, 0.0)).segment_index, 1);
  EXPECT_EQ(exec_.command_at(80 * kSecond, nav_at(999.0, 80.0, 3.14159)).segment_index, 2);
  EXPECT_EQ(exec_.path_follower().last_guidance().segment_index, 2);
  // Past the end of the path: the safe loiter.
  const ExecutorCommand after = exec_.command_at(150 * kSecond, nav_at(-5.0, 80.0, 3.14159));
  EXPECT_TRUE(after.loiter());
  EXPECT_FALSE(after.following_path());
  EXPECT_FALSE(exec_.following_path());
  EXPECT_EQ(after.command.turn_radius, 50.0);
}

TEST_F(ExecutorTest, APathReplacesPlansAndALaterPlanReplacesThePath) {
  ASSERT_EQ(exec_.submit(make_plan(1, 0), 0), PlanStatus::kAccepted);
  Plan waiting = make_plan(2, 15 * kSecond);
  waiting.publish_utime = kSecond;
  ASSERT_EQ(exec_.submit(waiting, kSecond), PlanStatus::kAccepted);
  const auto path = u_turn_path();
  ASSERT_EQ(exec_.submit_path(make_path_plan(0, 2 * kSecond, path), 2 * kSecond),
            PathStatus::kAccepted);
  EXPECT_EQ(exec_.pending_plans(), 0);
  EXPECT_EQ(exec_.current_plan().plan_id, -1);
  EXPECT_EQ(exec_.command_at(3 * kSecond, nav_at(45.0, 0.0, 0.0)).plan_id, 0);
  EXPECT_TRUE(
      exec_.command_at(16 * kSecond, nav_at(210.0, 0.0, 0.0)).following_path());  // 2 dropped
  // A plan accepted after the path takes over at its start, as any hand-over.
  Plan next = make_plan(7, 20 * kSecond);
  next.publish_utime = 18 * kSecond;
  ASSERT_EQ(exec_.submit(next, 18 * kSecond), PlanStatus::kAccepted);
  EXPECT_TRUE(exec_.command_at(19 * kSecond, nav_at(270.0, 0.0, 0.0)).following_path());
  const ExecutorCommand c = exec_.command_at(20 * kSecond, nav_at(285.0, 0.0, 0.0));
  EXPECT_EQ(c.plan_id, 7);
  EXPECT_EQ(c.slice_index, 0);
  EXPECT_FALSE(c.following_path());
  EXPECT_FALSE(exec_.following_path());
}

TEST_F(ExecutorTest, RefusedPathsChangeNothingAndSayWhy) {
  const auto path = u_turn_path();
  ASSERT_EQ(exec_.submit_path(make_path_plan(4, 0, path), 0), PathStatus::kAccepted);
  exec_.command_at(kSecond, nav_at(15.0, 0.0, 0.0));
  auto broken = path;
  broken[2].p_W.y() = 90.0;
  const std::int64_t now = 3 * kSecond;
  struct PathRefusal {
    PathPlan plan;
    PathStatus status;
    const char* message;
  };
  const std::vector<PathRefusal> refusals = {
      {make_path_plan(-1, now, path), PathStatus::kMalformed,
       "path -1 refused: path_id must be >= 0"},
      {make_path_plan(4, now, path), PathStatus::kStale,
       "path 4 refused: stale, path 4 was already accepted"},
      {make_path_plan(5, 0, path), PathStatus::kStale, "older than 2000000 us"},
      {make_path_plan(5, now, broken), PathStatus::kDiscontinuous,
       "path 5 refused: segment 2 starts 10 m"},
  };
  for (const PathRefusal& r : refusals) {
    SCOPED_TRACE(r.message);
    EXPECT_EQ(exec_.submit_path(r.plan, now), r.status);
    EXPECT_EQ(exec_.last_path_report().status, r.status);
    EXPECT_THAT(exec_.last_path_report().message.data(), HasSubstr(r.message));
    const ExecutorCommand c = exec_.command_at(now, nav_at(45.0, 0.0, 0.0));
    EXPECT_EQ(c.plan_id, 4);
    EXPECT_EQ(c.segment_index, 0);
  }
}

TEST(ExecutorConfigTest, PathFollowingSettingsAreChecked) {
  const AircraftModel model(AircraftParams::mako());
  ExecutorConfig c;
  c.path_following.l1_distance = -1.0;
  EXPECT_THAT([&] { TrajectoryExecutor e(model, c); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("PathFollowerConfig.l1_distance = -1")));
  c = ExecutorConfig{};
  c.max_path_segments = 0;
  EXPECT_THROW(TrajectoryExecutor(model, c), std::invalid_argument);
  c.max_path_segments = 2;
  TrajectoryExecutor small(model, c);
  const auto path = u_turn_path();
  EXPECT_EQ(small.submit_path(make_path_plan(0, 0, path), 0), PathStatus::kTooLong);
}

}  // namespace
}  // namespace skyobs::firmware
