// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include <skyobs/coverage_plan_t.hpp>

#include "skyobs/coverage/coverage_planner.hpp"

namespace skyobs::coverage {

/// The plan as the coverage_plan_t message sent to the firmware: the segments in flight
/// order at constant altitude, straight segments with turn_radius = +inf.
/// @param altitude  [m] ENU z of every segment start.
/// @param airspeed  [m/s] true airspeed to hold (thesis 3.5.1: 15 m/s).
coverage_plan_t to_message(const CoveragePlan& plan, std::int64_t utime, std::int32_t uav_id,
                           std::int64_t plan_id, double altitude, double airspeed);

/// The segments of a coverage_plan_t message (inverse of to_message, altitude dropped).
/// @throws std::invalid_argument if num_segments disagrees with the array or a segment has a
/// non-positive length or a zero turn radius.
std::vector<DubinsSegment> segments_from_message(const coverage_plan_t& msg);

}  // namespace skyobs::coverage
