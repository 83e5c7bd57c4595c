// SPDX-License-Identifier: MIT
// L1 path following (Park, Deyst & How 2004) on Dubins paths, flown in closed loop on the
// Mako model's closed-form propagation.
#include "skyobs/firmware/path_follower.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>
#include "skyobs/math/constants.hpp"

namespace skyobs::firmware {
namespace {

using ::testing::HasSubstr;

using skyobs::math::kPi;
constexpr double kV = 15.0;     // [m/s] cruise, thesis 3.5.1
constexpr double kDt = 0.1;     // [s] command period of the firmware
constexpr double kAlt = 150.0;  // [m]

PathSegment straight(double x, double y, double psi, double length) {
  PathSegment s;
  s.p_W = Eigen::Vector3d(x, y, kAlt);
  s.psi = psi;
  s.length = length;
  return s;
}

// The segment continuing `prev` with signed radius r (kStraight for a line) over `length`.
PathSegment after(const PathSegment& prev, double r, double length) {
  PathSegment s;
  const Eigen::Vector2d end = prev.point_at(prev.length);
  s.p_W = Eigen::Vector3d(end.x(), end.y(), kAlt);
  s.psi = prev.heading_at(prev.length);
  s.turn_radius = r;
  s.length = length;
  return s;
}

struct Step {
  PathGuidance guidance;
  AircraftState state;  // before the command
};

// Flies `duration` seconds: guidance every kDt from the true state, in a constant wind.
std::vector<Step> fly_closed_loop(const AircraftModel& model, PathFollower& follower,
                                  AircraftState x, double duration,
                                  const Eigen::Vector3d& wind = Eigen::Vector3d::Zero()) {
  std::vector<Step> steps;
  const int n = static_cast<int>(std::lround(duration / kDt));
  for (int k = 0; k < n; ++k) {
    NavigationState nav;
    nav.p_WB = x.p_WB;
    nav.v_WB_W = AircraftModel::air_velocity(x, kV) + wind;
    nav.psi = x.psi;
    const PathGuidance g = follower.update(nav);
    steps.push_back({g, x});
    x = model.propagate(x, g.command, kDt, wind);
  }
  return steps;
}

AircraftState start_at(double x, double y, double psi, double z = kAlt) {
  AircraftState s;
  s.p_WB = Eigen::Vector3d(x, y, z);
  s.psi = psi;
  return s;
}

double max_abs_cross_track_after(const std::vector<Step>& steps, double t) {
  double m = 0.0;
  for (std::size_t k = static_cast<std::size_t>(std::lround(t / kDt)); k < steps.size(); ++k) {
    m = std::max(m, std::abs(steps[k].guidance.cross_track));
  }
  return m;
}

class PathFollowerTest : public ::testing::Test {
 protected:
  AircraftModel model_{AircraftParams::mako()};
  PathFollower follower_{model_, PathFollowerConfig{}, 64};
};

TEST(PathSegmentTest, PointsAndHeadingsOfLinesAndArcs) {
  const PathSegment line = straight(1.0, 2.0, kPi / 2, 10.0);
  EXPECT_LT((line.point_at(10.0) - Eigen::Vector2d(1.0, 12.0)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(line.heading_at(5.0), kPi / 2);
  // A left quarter circle of radius 40 from the origin heading east ends at (40, 40) north.
  PathSegment left = straight(0.0, 0.0, 0.0, 0.5 * kPi * 40.0);
  left.turn_radius = 40.0;
  EXPECT_LT((left.point_at(left.length) - Eigen::Vector2d(40.0, 40.0)).norm(), 1e-12);
  EXPECT_NEAR(left.heading_at(left.length), kPi / 2, 1e-12);
  // The same to the right ends at (40, -40) heading south; continued, the circle closes.
  PathSegment right = left;
  right.turn_radius = -40.0;
  EXPECT_LT((right.point_at(right.length) - Eigen::Vector2d(40.0, -40.0)).norm(), 1e-12);
  EXPECT_NEAR(right.heading_at(right.length), -kPi / 2, 1e-12);
  EXPECT_LT(right.point_at(2.0 * kPi * 40.0).norm(), 1e-12);
}

TEST_F(PathFollowerTest, ConvergesOntoAStraightLegFromAnOffset) {
  const PathSegment leg = straight(0.0, 0.0, 0.0, 3000.0);
  ASSERT_EQ(follower_.set_path(&leg, 1, kV), PathStatus::kAccepted);
  // 20 m left of the leg, parallel to it (within L1 = 30 m).
  const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, 20.0, 0.0), 60.0);
  EXPECT_NEAR(steps.front().guidance.cross_track, 20.0, 1e-12);
  EXPECT_LT(steps.front().guidance.command.turn_radius, 0.0);  // turns right, to the leg
  // Second order, omega = sqrt(2) V / L1 = 0.85 rad/s, zeta = 0.71: 4 % overshoot.
  double min_e = 0.0;
  for (const Step& s : steps) min_e = std::min(min_e, s.guidance.cross_track);
  EXPECT_GT(min_e, -0.1 * 20.0);
  EXPECT_LT(std::abs(steps[100].guidance.cross_track), 0.2 * 20.0);  // after 10 s
  EXPECT_LT(max_abs_cross_track_after(steps, 30.0), 0.05);
  EXPECT_EQ(steps.back().guidance.segment_index, 0);
  EXPECT_NEAR(steps.back().guidance.path_distance, steps.back().state.p_WB.x(), 1e-9);
}

TEST_F(PathFollowerTest, InterceptsALegFartherThanL1AndHeadingAway) {
  const PathSegment leg = straight(0.0, 0.0, 0.0, 3000.0);
  ASSERT_EQ(follower_.set_path(&leg, 1, kV), PathStatus::kAccepted);
  // 80 m to the right, flying west: the tightest right turn first (west to north is the
  // shorter way round), then the intercept.
  const auto steps = fly_closed_loop(model_, follower_, start_at(200.0, -80.0, kPi), 120.0);
  EXPECT_LT(steps.front().guidance.command.turn_radius, 0.0);
  EXPECT_NEAR(std::abs(steps.front().guidance.command.turn_radius), model_.min_turn_radius(kV),
              1e-9);  // at the aircraft's limit
  EXPECT_LT(max_abs_cross_track_after(steps, 80.0), 0.05);
}

// Three full turns of a circle of signed radius r from the origin heading east, in half
// circles (a Dubins arc turns less than 2 pi).
std::vector<PathSegment> circles(double r) {
  PathSegment arc = straight(0.0, 0.0, 0.0, kPi * std::abs(r));
  arc.turn_radius = r;
  std::vector<PathSegment> p{arc};
  while (p.size() < 6) p.push_back(after(p.back(), r, arc.length));
  return p;
}

TEST_F(PathFollowerTest, ConvergesOntoArcsFromInsideAndOutside) {
  for (const double r : {40.0, -40.0, 60.0}) {
    for (const double offset : {-12.0, 12.0}) {  // > 0 left of the arc
      SCOPED_TRACE(testing::Message() << "R " << r << " offset " << offset);
      const auto loops = circles(r);
      ASSERT_EQ(follower_.set_path(loops.data(), 6, kV), PathStatus::kAccepted);
      const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, offset, 0.0), 45.0);
      EXPECT_NEAR(steps.front().guidance.cross_track, offset, 1e-9);
      EXPECT_LT(max_abs_cross_track_after(steps, 25.0), 0.1);
      // Converged, the law asks for the arc's own turn: a = V^2 / R (Park et al. 2004).
      const PathGuidance& last = steps.back().guidance;
      EXPECT_NEAR(last.lateral_acceleration, kV * kV / r, 0.02 * kV * kV / std::abs(r));
      EXPECT_NEAR(last.command.turn_radius, r, 0.03 * std::abs(r));
      EXPECT_FALSE(last.complete);
    }
  }
}

TEST_F(PathFollowerTest, HoldsTheTrackInASteadyCrosswind) {
  const PathSegment leg = straight(0.0, 0.0, 0.0, 3000.0);
  ASSERT_EQ(follower_.set_path(&leg, 1, kV), PathStatus::kAccepted);
  const Eigen::Vector3d wind(0.0, 5.0, 0.0);  // from the south, a third of the airspeed
  const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, -10.0, 0.0), 60.0, wind);
  EXPECT_LT(max_abs_cross_track_after(steps, 40.0), 0.05);
  // It crabs into the wind: heading right of the track by asin(5 / 15).
  EXPECT_NEAR(steps.back().state.psi, -std::asin(5.0 / kV), 0.01);
}

TEST_F(PathFollowerTest, HoldsAnArcInASteadyWind) {
  const auto loops = circles(40.0);
  ASSERT_EQ(follower_.set_path(loops.data(), 6, kV), PathStatus::kAccepted);
  const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, 0.0, 0.0), 40.0,
                                     Eigen::Vector3d(3.0, 0.0, 0.0));
  // The ground speed swings from 12 to 18 m/s around the circle; the law, on the ground
  // velocity, keeps within a metre.
  EXPECT_LT(max_abs_cross_track_after(steps, 0.0), 1.0);
}

TEST_F(PathFollowerTest, HoldsAltitudeWithinThePowerRange) {
  const PathSegment leg = straight(0.0, 0.0, 0.0, 3000.0);
  ASSERT_EQ(follower_.set_path(&leg, 1, kV), PathStatus::kAccepted);
  for (const double dz : {-20.0, 20.0}) {
    SCOPED_TRACE(dz);
    follower_.restart();
    const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, 0.0, 0.0, kAlt + dz), 60.0);
    EXPECT_NEAR(steps.front().guidance.altitude_error, dz, 1e-12);
    const double p = steps.front().guidance.command.p_in;
    EXPECT_TRUE(p == model_.params().min_input_power || p == model_.params().max_input_power);
    EXPECT_LT(std::abs(steps.back().guidance.altitude_error), 0.1);
    for (const Step& s : steps) {
      EXPECT_TRUE(model_.within_limits(s.guidance.command));
      EXPECT_LT(std::abs(s.guidance.altitude_error), std::abs(dz) + 1e-9);  // no overshoot
    }
  }
}

// A loop that crosses its first leg: 300 m east, 270 deg left, south across the first leg,
// 90 deg left, east. Near the crossing the nearest point of the whole path is ambiguous.
std::vector<PathSegment> crossing_path() {
  std::vector<PathSegment> p;
  p.push_back(straight(0.0, 0.0, 0.0, 300.0));
  p.push_back(after(p.back(), 40.0, 1.5 * kPi * 40.0));
  p.push_back(after(p.back(), kStraight, 80.0));  // crosses segment 0 at (260, 0)
  p.push_back(after(p.back(), 40.0, 0.5 * kPi * 40.0));
  p.push_back(after(p.back(), kStraight, 300.0));
  return p;
}

// Two legs 20 m apart, closer than L1, joined by a longer detour: east at y = 0, a left
// U-turn to y = 80, west, a tighter left U-turn to y = 20, east again over the first leg.
std::vector<PathSegment> close_parallel_legs() {
  std::vector<PathSegment> p;
  p.push_back(straight(0.0, 0.0, 0.0, 400.0));
  p.push_back(after(p.back(), 40.0, kPi * 40.0));
  p.push_back(after(p.back(), kStraight, 400.0));
  p.push_back(after(p.back(), 30.0, kPi * 30.0));
  p.push_back(after(p.back(), kStraight, 400.0));  // y = 20, 20 m from segment 0
  return p;
}

// On `seg` after s metres, flying along it at cruise.
NavigationState nav_along(const PathSegment& seg, double s) {
  NavigationState nav;
  const Eigen::Vector2d p = seg.point_at(s);
  nav.p_WB = Eigen::Vector3d(p.x(), p.y(), kAlt);
  nav.psi = seg.heading_at(s);
  nav.v_WB_W = Eigen::Vector3d(kV * std::cos(nav.psi), kV * std::sin(nav.psi), 0.0);
  return nav;
}

void expect_followed_in_order(const std::vector<Step>& steps, int num_segments, double max_error) {
  int previous = 0;
  std::vector<int> seen(static_cast<std::size_t>(num_segments), 0);
  for (const Step& s : steps) {
    EXPECT_GE(s.guidance.segment_index, previous);
    EXPECT_LE(s.guidance.segment_index, previous + 1);
    previous = s.guidance.segment_index;
    ++seen[static_cast<std::size_t>(previous)];
    EXPECT_LT(std::abs(s.guidance.cross_track), max_error) << "segment " << previous;
  }
  for (int i = 0; i < num_segments; ++i) EXPECT_GT(seen[static_cast<std::size_t>(i)], 0) << i;
  EXPECT_TRUE(steps.back().guidance.complete);
}

TEST_F(PathFollowerTest, FollowsAPathThatCrossesItselfInOrder) {
  const auto path = crossing_path();
  ASSERT_EQ(follower_.set_path(path.data(), static_cast<int>(path.size()), kV),
            PathStatus::kAccepted);
  double length = 0.0;
  for (const auto& s : path) length += s.length;
  const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, 0.0, 0.0), length / kV + 2.0);
  // L1 looks ahead across a straight-to-arc joint and cuts the turn by about L1^2 / (8 R)
  // (a chord of length L1 under the arc), then settles with a 4 % overshoot: within
  // L1^2 / (4 R) = 3.9 m.
  const double l1 = PathFollowerConfig{}.l1_distance;
  expect_followed_in_order(steps, static_cast<int>(path.size()), l1 * l1 / (4.0 * 40.0));
  // Flying south over the first leg, it tracks x = 260, not the leg it crosses (still
  // settling from the arc's exit).
  for (const Step& s : steps) {
    if (s.guidance.segment_index == 2 && s.guidance.along_track > 20.0 &&
        s.guidance.along_track < 60.0) {
      EXPECT_NEAR(s.state.p_WB.x(), 260.0, 3.0);
      EXPECT_NEAR(s.state.psi, -0.5 * kPi, 0.2);
    }
  }
}

TEST_F(PathFollowerTest, KeepsToTheCurrentLegBesideACloserParallelOne) {
  const auto path = close_parallel_legs();
  ASSERT_EQ(follower_.set_path(path.data(), static_cast<int>(path.size()), kV),
            PathStatus::kAccepted);
  double length = 0.0;
  for (const auto& s : path) length += s.length;
  const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, 0.0, 0.0), length / kV + 2.0);
  const double l1 = PathFollowerConfig{}.l1_distance;
  expect_followed_in_order(steps, static_cast<int>(path.size()), l1 * l1 / (4.0 * 30.0));
  for (const Step& s : steps) {
    if (s.guidance.segment_index == 4 && s.guidance.along_track > 100.0) {
      EXPECT_NEAR(s.state.p_WB.y(), 20.0, 1.0);  // settling from the 30 m turn's exit
    }
  }
}

TEST_F(PathFollowerTest, CompletesAtTheEndThenFliesOnAlongTheLastTangent) {
  const auto path = crossing_path();
  ASSERT_EQ(follower_.set_path(path.data(), static_cast<int>(path.size()), kV),
            PathStatus::kAccepted);
  const auto steps = fly_closed_loop(model_, follower_, start_at(0.0, 0.0, 0.0), 120.0);
  const PathGuidance& last = steps.back().guidance;
  EXPECT_TRUE(last.complete);
  EXPECT_EQ(last.segment_index, 4);
  EXPECT_NEAR(last.path_distance, follower_.length(), 1e-9);
  EXPECT_GT(last.along_track, path.back().length + 100.0);
  EXPECT_LT(std::abs(last.cross_track), 0.05);
  EXPECT_EQ(last.command.turn_radius, kStraight);
  // Progress never goes back.
  for (std::size_t k = 1; k < steps.size(); ++k) {
    EXPECT_GE(steps[k].guidance.path_distance, steps[k - 1].guidance.path_distance - 1e-9);
  }
  follower_.restart();
  EXPECT_FALSE(follower_.last_guidance().complete);
  EXPECT_EQ(follower_.update(NavigationState{}).segment_index, 0);
}

TEST_F(PathFollowerTest, ANonFiniteEstimateHoldsTheLastCommandAndTheProgress) {
  const auto path = crossing_path();
  ASSERT_EQ(follower_.set_path(path.data(), 5, kV), PathStatus::kAccepted);
  NavigationState bad;
  bad.p_WB.x() = std::numeric_limits<double>::quiet_NaN();
  const PathGuidance first = follower_.update(bad);  // before any good one
  EXPECT_EQ(first.command.turn_radius, kStraight);
  EXPECT_EQ(first.segment_index, 0);
  // On the arc (segment 1), a third of the way round, drifting outwards.
  const Eigen::Vector2d on_arc = path[1].point_at(60.0);
  NavigationState nav;
  nav.p_WB = Eigen::Vector3d(on_arc.x() + 1.0, on_arc.y(), kAlt);
  const double psi = path[1].heading_at(60.0);
  nav.v_WB_W = Eigen::Vector3d(kV * std::cos(psi), kV * std::sin(psi), 0.0);
  nav.psi = psi;
  follower_.update(nav_along(path[0], 299.0));
  const PathGuidance good = follower_.update(nav);
  ASSERT_EQ(good.segment_index, 1);
  bad = nav;
  bad.psi = std::numeric_limits<double>::infinity();
  const PathGuidance held = follower_.update(bad);
  EXPECT_EQ(held.command.turn_radius, good.command.turn_radius);
  EXPECT_EQ(held.along_track, good.along_track);
  EXPECT_NEAR(follower_.update(nav).along_track, good.along_track, 1e-12);  // not lost
}

TEST_F(PathFollowerTest, WithoutAPathFliesStraightAndLevel) {
  const PathGuidance g = follower_.update(NavigationState{});
  EXPECT_TRUE(g.complete);
  EXPECT_EQ(g.segment_index, -1);
  EXPECT_EQ(g.command.turn_radius, kStraight);
  EXPECT_NEAR(g.command.p_in, model_.level_flight_power(kV, kStraight), 1e-12);
}

TEST_F(PathFollowerTest, RefusesBadPathsAndKeepsTheCurrentOne) {
  const auto good = crossing_path();
  ASSERT_EQ(follower_.set_path(good.data(), 5, kV), PathStatus::kAccepted);
  EXPECT_STREQ(follower_.last_message(), "");
  struct Case {
    const char* name;
    std::function<void(std::vector<PathSegment>&, double&, int&)> edit;
    PathStatus status;
    const char* message;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"empty", [](auto&, double&, int& n) { n = 0; }, PathStatus::kMalformed, "no segment"},
      {"too many",
       [](auto& p, double&, int& n) {
         p.resize(65, p.back());
         n = 65;
       },
       PathStatus::kTooLong, "65 segments, more than the capacity 64"},
      {"nan x", [nan](auto& p, double&, int&) { p[2].p_W.x() = nan; }, PathStatus::kNotFinite,
       "segment 2 is not finite"},
      {"nan radius", [nan](auto& p, double&, int&) { p[1].turn_radius = nan; },
       PathStatus::kNotFinite, "segment 1 is not finite"},
      {"nan airspeed", [nan](auto&, double& v, int&) { v = nan; }, PathStatus::kNotFinite,
       "airspeed nan m/s"},
      {"zero length", [](auto& p, double&, int&) { p[3].length = 0.0; }, PathStatus::kMalformed,
       "segment 3 has length 0 m"},
      {"zero radius", [](auto& p, double&, int&) { p[3].turn_radius = 0.0; },
       PathStatus::kMalformed, "segment 3 has length"},
      {"slow", [](auto&, double& v, int&) { v = 10.0; }, PathStatus::kBreaksLimits,
       "airspeed 10 m/s outside [12, 25] m/s"},
      {"tight", [](auto& p, double&, int&) { p[1].turn_radius = 16.0; }, PathStatus::kBreaksLimits,
       "segment 1 turn radius 16 m below 16.9"},
      {"tight right", [](auto& p, double&, int&) { p[3].turn_radius = -14.0; },
       PathStatus::kBreaksLimits, "segment 3 turn radius -14 m below 16.9"},
      {"gap", [](auto& p, double&, int&) { p[2].p_W.x() += 3.0; }, PathStatus::kDiscontinuous,
       "segment 2 starts 3 m and 0 rad from the end of segment 1 (tolerance 0.5 m"},
      {"kink", [](auto& p, double&, int&) { p[4].psi += 0.1; }, PathStatus::kDiscontinuous,
       "segment 4 starts 0 m and 0.1 rad from the end of segment 3"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<PathSegment> p = good;
    double v = kV;
    int n = 5;
    c.edit(p, v, n);
    EXPECT_EQ(follower_.set_path(p.data(), n, v), c.status);
    EXPECT_THAT(follower_.last_message(), HasSubstr(c.message));
    EXPECT_EQ(follower_.num_segments(), 5);  // unchanged
    EXPECT_EQ(follower_.segment(2).p_W.x(), good[2].p_W.x());
  }
  EXPECT_EQ(follower_.set_path(nullptr, 3, kV), PathStatus::kMalformed);
  // L1 / 2 binds when it exceeds R_min: L1 = 100 m refuses the 40 m arcs.
  PathFollowerConfig wide;
  wide.l1_distance = 100.0;
  PathFollower far(model_, wide, 8);
  EXPECT_EQ(far.set_path(good.data(), 5, kV), PathStatus::kBreaksLimits);
  EXPECT_THAT(far.last_message(), HasSubstr("L1 / 2 = 50 m"));
}

TEST(PathFollowerConfigTest, RejectsNonPositiveValuesNamingThem) {
  const AircraftModel model(AircraftParams::mako());
  PathFollowerConfig c;
  c.l1_distance = 0.0;
  try {
    PathFollower f(model, c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("PathFollowerConfig.l1_distance = 0"));
  }
  c = PathFollowerConfig{};
  c.altitude_time_constant = std::numeric_limits<double>::infinity();
  EXPECT_THROW(PathFollower(model, c), std::invalid_argument);
  EXPECT_THROW(PathFollower(model, PathFollowerConfig{}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::firmware
