// SPDX-License-Identifier: MIT
#include "skyobs/coverage/coverage_plan_message.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::coverage {

coverage_plan_t to_message(const CoveragePlan& plan, std::int64_t utime, std::int32_t uav_id,
                           std::int64_t plan_id, double altitude, double airspeed) {
  coverage_plan_t msg;
  msg.utime = utime;
  msg.uav_id = uav_id;
  msg.plan_id = plan_id;
  msg.airspeed = airspeed;
  msg.num_segments = static_cast<std::int32_t>(plan.segments.size());
  msg.segments.reserve(plan.segments.size());
  for (const DubinsSegment& s : plan.segments) {
    dubins_segment_t m;
    m.p_W[0] = s.start.p_W.x();
    m.p_W[1] = s.start.p_W.y();
    m.p_W[2] = altitude;
    m.psi = s.start.psi;
    m.turn_radius = s.turn_radius;
    m.length = s.length;
    msg.segments.push_back(m);
  }
  return msg;
}

std::vector<DubinsSegment> segments_from_message(const coverage_plan_t& msg) {
  if (msg.num_segments < 0 || static_cast<std::size_t>(msg.num_segments) != msg.segments.size()) {
    throw std::invalid_argument("coverage_plan_t: num_segments " +
                                std::to_string(msg.num_segments) + " but " +
                                std::to_string(msg.segments.size()) + " segments");
  }
  std::vector<DubinsSegment> out;
  for (std::size_t i = 0; i < msg.segments.size(); ++i) {
    const dubins_segment_t& m = msg.segments[i];
    if (!(m.length > 0.0) || m.turn_radius == 0.0 || std::isnan(m.turn_radius)) {
      throw std::invalid_argument("coverage_plan_t: segment " + std::to_string(i) + " has length " +
                                  std::to_string(m.length) + " m and turn_radius " +
                                  std::to_string(m.turn_radius) +
                                  " m, expected length > 0, radius != 0");
    }
    DubinsSegment s;
    s.start.p_W = {m.p_W[0], m.p_W[1]};
    s.start.psi = m.psi;
    // Any infinite radius is a straight line (the convention is +inf).
    s.turn_radius =
        std::isinf(m.turn_radius) ? std::numeric_limits<double>::infinity() : m.turn_radius;
    s.length = m.length;
    out.push_back(s);
  }
  return out;
}

}  // namespace skyobs::coverage
