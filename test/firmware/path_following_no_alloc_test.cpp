// SPDX-License-Identifier: MIT
// The path-following mode allocates nothing after start-up and cannot throw (the firmware's
// event path, docs/conventions.md "Errors"): every global operator new is counted while it
// flies.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <vector>

#include "skyobs/firmware/trajectory_executor.hpp"
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using test::g_allocations;
using test::g_counting;

static_assert(noexcept(std::declval<PathFollower&>().set_path(nullptr, 0, 15.0)));
static_assert(
    noexcept(std::declval<PathFollower&>().update(std::declval<const NavigationState&>())));
static_assert(
    noexcept(std::declval<TrajectoryExecutor&>().submit_path(std::declval<const PathPlan&>(), 0)));
static_assert(noexcept(
    std::declval<TrajectoryExecutor&>().command_at(0, std::declval<const NavigationState&>())));

using skyobs::math::kPi;

// A boustrophedon of `legs` legs of 300 m, 80 m apart, joined by 40 m U-turns.
std::vector<PathSegment> boustrophedon(int legs) {
  std::vector<PathSegment> p;
  for (int i = 0; i < legs; ++i) {
    const bool east = i % 2 == 0;
    PathSegment leg;
    leg.p_W = Eigen::Vector3d(east ? 0.0 : 300.0, 80.0 * i, 150.0);
    leg.psi = east ? 0.0 : kPi;
    leg.length = 300.0;
    p.push_back(leg);
    if (i + 1 == legs) break;
    PathSegment turn;
    turn.p_W = Eigen::Vector3d(east ? 300.0 : 0.0, 80.0 * i, 150.0);
    turn.psi = leg.psi;
    turn.turn_radius = east ? 40.0 : -40.0;
    turn.length = kPi * 40.0;
    p.push_back(turn);
  }
  return p;
}

TEST(PathFollowingNoAllocTest, SubmittingAndFollowingPathsAllocatesNothing) {
  const AircraftModel model(AircraftParams::mako());
  TrajectoryExecutor exec(model, ExecutorConfig{});  // start-up: reserves the segments
  const std::vector<PathSegment> first = boustrophedon(5);
  std::vector<PathSegment> second = boustrophedon(3);
  std::vector<PathSegment> broken = second;
  broken[1].length = -1.0;
  AircraftState x;
  x.p_WB = Eigen::Vector3d(0.0, -15.0, 140.0);
  const Eigen::Vector3d wind(1.0, 2.0, 0.0);

  g_allocations = 0;
  g_counting = true;
  PathPlan plan;
  plan.path_id = 1;
  plan.segments = first.data();
  plan.num_segments = static_cast<int>(first.size());
  const PathStatus accepted = exec.submit_path(plan, 0);
  int segments_seen = 0;
  int refused = 0;
  for (int k = 0; k < 3000; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * 100000;
    if (k == 1500) {  // a refused path, then a new one from where the aircraft is
      PathPlan bad = plan;
      bad.path_id = 2;
      bad.publish_utime = t;
      bad.segments = broken.data();
      refused += exec.submit_path(bad, t) != PathStatus::kAccepted;
      PathPlan next = bad;
      next.path_id = 3;
      next.segments = second.data();
      next.num_segments = static_cast<int>(second.size());
      refused += exec.submit_path(next, t) != PathStatus::kAccepted;
    }
    NavigationState nav;
    nav.p_WB = x.p_WB;
    nav.v_WB_W = AircraftModel::air_velocity(x, 15.0) + wind;
    nav.psi = x.psi;
    const ExecutorCommand c = exec.command_at(t, nav);
    segments_seen = std::max(segments_seen, c.segment_index + 1);
    x = model.propagate(x, c.command, 0.1, wind);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The loop did follow the paths: all of the first one before the switch.
  EXPECT_EQ(accepted, PathStatus::kAccepted);
  EXPECT_EQ(refused, 1);
  EXPECT_EQ(segments_seen, static_cast<int>(first.size()));
}

}  // namespace
}  // namespace skyobs::firmware
