// SPDX-License-Identifier: MIT
// Closed-loop flight of coverage paths through von Karman gusts, the firmware's L1 path
// follower in the loop.
#include "skyobs/sim/missions/guided_path_flight.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyobs/coverage/coverage_planner.hpp"
#include "skyobs/math/constants.hpp"
#include "skyobs/sim/missions/crop_mission_file.hpp"
#include "skyobs/sim/random/rng.hpp"

namespace {

using namespace skyobs::sim;
namespace fw = skyobs::firmware;

using skyobs::math::kPi;
constexpr double kV = 15.0;  // [m/s]

gusts::VonKarmanParams calm() {
  gusts::VonKarmanParams p;
  p.sigma = {0.0, 0.0, 0.0};
  return p;
}

skyobs::coverage::CoveragePlan rectangle_plan() {
  return plan_coverage({{0, 0}, {1200, 0}, {1200, 500}, {0, 500}},
                       skyobs::coverage::CoverageConfig{});
}

const fw::AircraftModel& mako() {
  static const fw::AircraftModel model(fw::AircraftParams::mako());
  return model;
}

struct Mission {
  skyobs::coverage::CoverageMission mission;
  skyobs::coverage::CoveragePlan plan;
  gusts::VonKarmanParams gust_params;
  std::uint64_t seed = 0;
};

Mission load_mission(const std::string& name) {
  const std::string path = std::string(SKYOBS_LAUNCH_DIR) + "/missions/" + name + ".yaml";
  const skyobs::mission::CropMissionFile file = skyobs::mission::load_crop_mission_file(path);
  Mission m;
  m.mission = file.mission;
  m.plan = skyobs::coverage::plan_coverage(m.mission.area, m.mission.coverage);
  m.gust_params = file.gusts;
  m.seed = file.seed;
  return m;
}

// RMS cross-track error the linearised L1 loop gives in lateral turbulence: with
// omega0 = sqrt(2) V / L1, e'' + sqrt(2) omega0 e' + omega0^2 e = v' (the gust v adds to the
// lateral ground speed, the guidance turns the air velocity), so
//   E[e^2] = int |H(j w)|^2 Phi_v(w / V) / V dw,  |H|^2 = w^2 / ((w0^2 - w^2)^2 + 2 w0^2 w^2),
// over the synthesised band Omega < pi / spacing (1 m).
double linear_cross_track_rms(const gusts::VonKarmanParams& p, double l1) {
  const double w0 = std::sqrt(2.0) * kV / l1;
  double sum = 0.0;
  const int n = 200000;
  const double lo = std::log(1e-6), hi = std::log(kPi * kV);  // [rad/s]
  for (int i = 0; i < n; ++i) {                               // midpoint rule in log w
    const double w = std::exp(lo + (i + 0.5) * (hi - lo) / n);
    const double h2 = w * w / ((w0 * w0 - w * w) * (w0 * w0 - w * w) + 2.0 * w0 * w0 * w * w);
    sum += h2 * gusts::von_karman_spectrum(p, 1, w / kV) / kV * w * (hi - lo) / n;
  }
  return std::sqrt(sum);
}

TEST(GuidedPathFlightTest, CalmFlightTracksThePathInOrderAtTheCameraRate) {
  const gusts::VonKarmanGusts calm_air(calm(), 1, 1.0, 4096);
  const skyobs::coverage::CoveragePlan plan = rectangle_plan();
  const skyobs::mission::GuidedPathFlight flight(
      mako(), skyobs::mission::to_path_segments(plan.segments, 150.0), kV, calm_air);
  const skyobs::mission::GuidedFlight f = flight.fly(32.0);
  const skyobs::mission::TrackingStats& s = f.stats;
  EXPECT_TRUE(s.complete);
  EXPECT_TRUE(s.in_order);
  EXPECT_EQ(s.segments_reached, static_cast<int>(plan.segments.size()));
  // Only the turns' lookahead cuts, L1^2 / (8 R) = 2 m, and their settling, within 4 m.
  const double l1 = fw::PathFollowerConfig{}.l1_distance;
  EXPECT_LT(s.turn_max, l1 * l1 / (4.0 * 40.0));
  EXPECT_LT(s.straight_max, l1 * l1 / (4.0 * 40.0));
  EXPECT_GT(s.turn_max, 0.5);  // the cut is there: this is L1 with its lookahead
  EXPECT_LT(s.altitude_max, 1e-6);
  // Samples at exactly k / 32 s, the path flown in about length / V.
  ASSERT_GT(f.samples.size(), 100u);
  for (std::size_t k = 0; k < f.samples.size(); ++k) {
    ASSERT_DOUBLE_EQ(f.samples[k].t, std::llround(k * 1e6 / 32.0) * 1e-6);
    EXPECT_EQ(f.samples[k].roll, 0.0);
    EXPECT_EQ(f.samples[k].pitch, 0.0);
    if (k > 0) {
      EXPECT_LT((f.samples[k].p_W - f.samples[k - 1].p_W).norm(), 1.01 * kV / 32.0);
    }
  }
  EXPECT_NEAR(f.samples.back().t, plan.length() / kV, 1.0);
  EXPECT_NEAR(f.samples.back().distance, plan.length(), 1.0);
  // The follower's cross-track error is the true distance to the path (coverage's own
  // geometry): |p - pose_at(s)| on the segment it tracks.
  double start = 0.0;
  std::vector<double> starts;
  for (const auto& seg : plan.segments) {
    starts.push_back(start);
    start += seg.length;
  }
  for (const skyobs::mission::TrackingSample& r : f.track) {
    const auto& seg = plan.segments[static_cast<std::size_t>(r.segment)];
    const double s_local = r.path_distance - starts[static_cast<std::size_t>(r.segment)];
    if (s_local <= 0.0 || s_local >= seg.length) continue;
    const double d = (r.p_W.head<2>() - seg.pose_at(s_local).p_W).norm();
    ASSERT_NEAR(d, std::abs(r.cross_track), 1e-6) << "t " << r.t;
  }
}

TEST(GuidedPathFlightTest, ConvergesFromAnOffsetStart) {
  const gusts::VonKarmanGusts calm_air(calm(), 1, 1.0, 4096);
  skyobs::mission::GuidedFlightConfig config;
  config.initial_offset = Eigen::Vector3d(0.0, 0.0, -8.0);
  const skyobs::coverage::CoveragePlan plan = rectangle_plan();
  // 20 m left of the first leg, whichever way it points.
  const double psi0 = plan.segments.front().start.psi;
  config.initial_offset.head<2>() = 20.0 * Eigen::Vector2d(-std::sin(psi0), std::cos(psi0));
  config.initial_heading_offset = 0.3;  // and heading away from it
  const skyobs::mission::GuidedPathFlight flight(
      mako(), skyobs::mission::to_path_segments(plan.segments, 150.0), kV, calm_air, config);
  const skyobs::mission::GuidedFlight f = flight.fly(10.0, 40.0);
  ASSERT_EQ(f.track.size(), 401u);  // guidance every 0.1 s for 40 s
  EXPECT_NEAR(f.track.front().cross_track, 20.0, 1e-9);
  EXPECT_NEAR(f.track.front().altitude_error, -8.0, 1e-9);
  for (const auto& r : f.track) {
    if (r.t >= 30.0) {
      EXPECT_LT(std::abs(r.cross_track), 0.05) << r.t;
      EXPECT_LT(std::abs(r.altitude_error), 0.05) << r.t;
    }
  }
  EXPECT_FALSE(f.stats.complete);
  EXPECT_DOUBLE_EQ(f.samples.back().t, 40.0);
}

// The crop mission of launch/missions/crop_boustrophedon.yaml, flown whole through its
// light turbulence (w20 = 7.7 m/s: sigma_v = 0.96 m/s, L_v = 287 m at 150 m) and in calm air.
TEST(GuidedPathFlightTest, BoustrophedonMissionInItsGustsStaysWithinAMetreRms) {
  const Mission m = load_mission("crop_boustrophedon");
  const auto path = skyobs::mission::to_path_segments(m.plan.segments, m.mission.coverage.altitude);
  const gusts::VonKarmanGusts gusty(m.gust_params, derive_seed(m.seed, "gusts"));  // as skyobs crop
  const gusts::VonKarmanGusts calm_air(calm(), 1, 1.0, 4096);
  const skyobs::mission::TrackingStats g =
      skyobs::mission::GuidedPathFlight(mako(), path, m.mission.airspeed, gusty).fly(32.0).stats;
  const skyobs::mission::TrackingStats c =
      skyobs::mission::GuidedPathFlight(mako(), path, m.mission.airspeed, calm_air).fly(32.0).stats;
  SCOPED_TRACE("gusts: " + g.summary());
  SCOPED_TRACE("calm:  " + c.summary());
  for (const skyobs::mission::TrackingStats* s : {&g, &c}) {
    EXPECT_TRUE(s->complete);
    EXPECT_TRUE(s->in_order);
    EXPECT_EQ(s->segments_reached, static_cast<int>(path.size()));
  }
  // The error splits into the turns' lookahead cuts (the calm flight: about 0.4 m RMS over
  // this path) and the response to the gusts, which the linearised loop predicts (0.30 m
  // at L1 = 25 m); they are independent, so their variances add.
  const double l1 = fw::PathFollowerConfig{}.l1_distance;
  const double predicted = linear_cross_track_rms(m.gust_params, l1);
  EXPECT_GT(predicted, 0.2);
  EXPECT_LT(predicted, 0.4);
  const double gust_part = std::sqrt(
      std::max(0.0, g.cross_track_rms * g.cross_track_rms - c.cross_track_rms * c.cross_track_rms));
  EXPECT_GT(gust_part, 0.5 * predicted);
  EXPECT_LT(gust_part, 1.5 * predicted);
  // Hence the bound: sqrt(0.4^2 + 0.3^2) = 0.5 m, with a factor two of margin.
  EXPECT_LT(g.cross_track_rms, 1.0);
  EXPECT_LT(g.straight_max, 4.0);
  EXPECT_LT(g.turn_max, 4.0);
  // Altitude: V_climb = -e / tau against w (sigma_w = 0.77 m/s, L_w = 150 m), the motor's
  // range bounding the sink rate to 1.7 m/s.
  EXPECT_LT(g.altitude_rms, 2.0);
  EXPECT_LT(g.altitude_max, 8.0);
  EXPECT_LT(c.altitude_max, 1e-6);
}

TEST(GuidedPathFlightTest, TheSameSeedFliesTheSameBits) {
  const Mission m = load_mission("crop_boustrophedon");
  const auto path = skyobs::mission::to_path_segments(m.plan.segments, m.mission.coverage.altitude);
  const gusts::VonKarmanGusts a(m.gust_params, 5), b(m.gust_params, 5), other(m.gust_params, 6);
  const auto fa = skyobs::mission::GuidedPathFlight(mako(), path, kV, a).fly(32.0, 200.0);
  const auto fb = skyobs::mission::GuidedPathFlight(mako(), path, kV, b).fly(32.0, 200.0);
  const auto fo = skyobs::mission::GuidedPathFlight(mako(), path, kV, other).fly(32.0, 200.0);
  ASSERT_EQ(fa.samples.size(), fb.samples.size());
  for (std::size_t k = 0; k < fa.samples.size(); ++k) {
    ASSERT_EQ(fa.samples[k].p_W, fb.samples[k].p_W);
    ASSERT_EQ(fa.samples[k].yaw, fb.samples[k].yaw);
  }
  EXPECT_NE(fa.samples.back().p_W, fo.samples.back().p_W);
}

TEST(GuidedPathFlightTest, RejectsBadPathsAndSettingsWithTheirReason) {
  const gusts::VonKarmanGusts calm_air(calm(), 1, 1.0, 4096);
  auto path = skyobs::mission::to_path_segments(rectangle_plan().segments, 150.0);
  skyobs::mission::GuidedFlightConfig config;
  config.control_period = 0.0;
  EXPECT_THROW(skyobs::mission::GuidedPathFlight(mako(), path, kV, calm_air, config),
               std::invalid_argument);
  config = skyobs::mission::GuidedFlightConfig{};
  config.max_substep = 0.5;  // above the control period
  EXPECT_THROW(skyobs::mission::GuidedPathFlight(mako(), path, kV, calm_air, config),
               std::invalid_argument);
  path[1].p_W.x() += 5.0;
  try {
    skyobs::mission::GuidedPathFlight(mako(), path, kV, calm_air);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("segment 1 starts 5 m"), std::string::npos) << e.what();
  }
  const skyobs::mission::GuidedPathFlight ok(
      mako(), skyobs::mission::to_path_segments(rectangle_plan().segments, 150.0), kV, calm_air);
  EXPECT_THROW(ok.fly(0.0), std::invalid_argument);
}

}  // namespace
