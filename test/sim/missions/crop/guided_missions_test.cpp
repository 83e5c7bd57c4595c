// SPDX-License-Identifier: MIT
// The five crop missions of launch/missions/, each flown whole through its gusts by the
// firmware's path follower: every segment in order, within the cross-track bounds.
#include <gtest/gtest.h>

#include <string>

#include "skyobs/coverage/coverage_planner.hpp"
#include "skyobs/sim/missions/crop_mission_file.hpp"
#include "skyobs/sim/missions/guided_path_flight.hpp"
#include "skyobs/sim/random/rng.hpp"

namespace {

using namespace skyobs::sim;

class GuidedMissionsTest : public ::testing::TestWithParam<const char*> {};

TEST_P(GuidedMissionsTest, FliesEverySegmentInOrderWithinAMetreRms) {
  const std::string path = std::string(SKYOBS_LAUNCH_DIR) + "/missions/" + GetParam() + ".yaml";
  const skyobs::mission::CropMissionFile file = skyobs::mission::load_crop_mission_file(path);
  const skyobs::coverage::CoverageMission& mission = file.mission;
  const skyobs::coverage::CoveragePlan plan =
      skyobs::coverage::plan_coverage(mission.area, mission.coverage);
  const gusts::VonKarmanGusts field(file.gusts, derive_seed(file.seed, "gusts"));
  const skyobs::firmware::AircraftModel model(skyobs::firmware::AircraftParams::mako());
  const skyobs::mission::TrackingStats s =
      skyobs::mission::GuidedPathFlight(
          model, skyobs::mission::to_path_segments(plan.segments, mission.coverage.altitude),
          mission.airspeed, field)
          .fly(mission.airspeed)  // samples every metre or so: the figures come from the track
          .stats;
  SCOPED_TRACE(s.summary());
  EXPECT_TRUE(s.complete);
  EXPECT_TRUE(s.in_order);
  EXPECT_EQ(s.segments_reached, static_cast<int>(plan.segments.size()));
  // As for crop_boustrophedon (guided_path_flight_test): lookahead cuts of about
  // L1^2 / (8 R) at the turns' joints plus 0.3 m RMS of gust response.
  const double l1 = skyobs::firmware::PathFollowerConfig{}.l1_distance;
  const double r = mission.coverage.turn_radius;
  EXPECT_LT(s.cross_track_rms, 1.0);
  EXPECT_LT(s.straight_max, l1 * l1 / (4.0 * r) + 1.5);
  EXPECT_LT(s.turn_max, l1 * l1 / (4.0 * r) + 1.5);
  EXPECT_LT(s.altitude_rms, 2.0);
}

INSTANTIATE_TEST_SUITE_P(CropMissions, GuidedMissionsTest,
                         ::testing::Values("crop_boustrophedon", "crop_hammer", "crop_ring",
                                           "crop_l_shape", "crop_irregular"));

}  // namespace
