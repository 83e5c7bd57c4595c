// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/guided_path_flight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

namespace skyobs::mission {
namespace {

constexpr double kMicro = 1e-6;  // [s/us]
// [m/s] margin over the airspeed of the fastest ground speed the gusts give (sigma_u is
// about 1 m/s in light turbulence): what a step may fly past at most.
constexpr double kGroundSpeedMargin = 10.0;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("GuidedFlightConfig." + what);
}

}  // namespace

std::vector<firmware::PathSegment> to_path_segments(
    const std::vector<firmware::DubinsSegment>& segments, double altitude) {
  std::vector<firmware::PathSegment> out;
  out.reserve(segments.size());
  for (const firmware::DubinsSegment& s : segments) {
    firmware::PathSegment p;
    p.p_W = Eigen::Vector3d(s.start.p_W.x(), s.start.p_W.y(), altitude);
    p.psi = s.start.psi;
    p.turn_radius = s.turn_radius;
    p.length = s.length;
    out.push_back(p);
  }
  return out;
}

void GuidedFlightConfig::validate() const {
  require(std::isfinite(control_period) && control_period >= 1e-3,
          "control_period = " + std::to_string(control_period) + " s: expected >= 0.001 s");
  require(
      std::isfinite(max_substep) && max_substep > 0.0 && max_substep <= control_period,
      "max_substep = " + std::to_string(max_substep) + " s: expected > 0 and <= control_period");
  require(initial_offset.allFinite() && std::isfinite(initial_heading_offset),
          "initial_offset / initial_heading_offset: expected finite values");
}

std::string TrackingStats::summary() const {
  char line[320];
  std::snprintf(line, sizeof line,
                "cross-track rms %.2f m, max %.2f m on straight segments, max %.2f m in turns; "
                "altitude rms %.2f m, max %.2f m; %d/%d segments %s, %s",
                cross_track_rms, straight_max, turn_max, altitude_rms, altitude_max,
                segments_reached, num_segments, in_order ? "in order" : "OUT OF ORDER",
                complete ? "complete" : "incomplete");
  return line;
}

GuidedPathFlight::GuidedPathFlight(const firmware::AircraftModel& model,
                                   std::vector<firmware::PathSegment> path, double airspeed,
                                   const VonKarmanGusts& gusts, const GuidedFlightConfig& config)
    : model_(model), path_(std::move(path)), airspeed_(airspeed), gusts_(gusts), config_(config) {
  config_.validate();
  // The executor's own checks, once, so that a bad path fails here with its message.
  firmware::TrajectoryExecutor probe(model_, config_.executor);
  firmware::PathPlan plan;
  plan.path_id = 0;
  plan.airspeed = airspeed_;
  plan.segments = path_.data();
  plan.num_segments = static_cast<int>(path_.size());
  if (probe.submit_path(plan, 0) != firmware::PathStatus::kAccepted) {
    throw std::invalid_argument(std::string("GuidedPathFlight: ") +
                                probe.last_path_report().message.data());
  }
}

GuidedFlight GuidedPathFlight::fly(double rate_hz, double max_duration) const {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("GuidedPathFlight::fly: rate_hz " + std::to_string(rate_hz) +
                                ", expected > 0");
  }
  firmware::TrajectoryExecutor exec(model_, config_.executor);
  firmware::PathPlan plan;
  plan.path_id = 0;
  plan.airspeed = airspeed_;
  plan.segments = path_.data();
  plan.num_segments = static_cast<int>(path_.size());
  exec.submit_path(plan, 0);  // accepted: the constructor checked it

  const double v = airspeed_;
  // The gust at time t [s] for heading psi, in ENU.
  auto gust_W = [&](double t, double psi) { return gusts_.at_W(v * t, psi); };

  firmware::AircraftState x;
  x.p_WB = path_.front().p_W + config_.initial_offset;
  x.psi = firmware::wrap_heading(path_.front().psi + config_.initial_heading_offset);
  x.energy_j = model_.params().battery_energy;

  const std::int64_t control_us = std::llround(config_.control_period * 1e6);
  const std::int64_t substep_us =
      std::max<std::int64_t>(1, std::llround(config_.max_substep * 1e6));
  const std::int64_t end_us = std::isfinite(max_duration)
                                  ? std::llround(std::max(0.0, max_duration) * 1e6)
                                  : std::numeric_limits<std::int64_t>::max();
  auto sample_time = [&](long j) { return std::llround(static_cast<double>(j) * 1e6 / rate_hz); };

  GuidedFlight out;
  TrackingStats& st = out.stats;
  st.num_segments = static_cast<int>(path_.size());
  double e2 = 0.0;
  double h2 = 0.0;
  int last_segment = 0;
  firmware::AircraftCommand u = exec.command_at(0).command;
  double progress = 0.0;

  std::int64_t t_us = 0;
  std::int64_t next_control = 0;
  long j = 0;
  std::int64_t next_sample = 0;
  while (next_sample <= end_us) {
    const double t = static_cast<double>(t_us) * kMicro;
    if (t_us == next_control) {
      firmware::NavigationState nav;
      nav.p_WB = x.p_WB;
      nav.v_WB_W = firmware::AircraftModel::air_velocity(x, v) + gust_W(t, x.psi);
      nav.psi = x.psi;
      const firmware::ExecutorCommand c = exec.command_at(t_us, nav);
      if (!c.following_path()) {
        st.complete = true;
        break;
      }
      u = c.command;
      const firmware::PathGuidance& g = exec.path_follower().last_guidance();
      TrackingSample rec;
      rec.t = t;
      rec.p_W = x.p_WB;
      rec.segment = g.segment_index;
      rec.arc = !exec.path_follower().segment(g.segment_index).is_straight();
      rec.path_distance = g.path_distance;
      rec.cross_track = g.cross_track;
      rec.altitude_error = g.altitude_error;
      rec.turn_radius = u.turn_radius;
      rec.p_in = u.p_in;
      out.track.push_back(rec);
      progress = g.path_distance;

      ++st.steps;
      e2 += g.cross_track * g.cross_track;
      h2 += g.altitude_error * g.altitude_error;
      double& max_here = rec.arc ? st.turn_max : st.straight_max;
      max_here = std::max(max_here, std::abs(g.cross_track));
      st.altitude_max = std::max(st.altitude_max, std::abs(g.altitude_error));
      if (g.segment_index < last_segment) st.in_order = false;
      double passed = 0.0;  // segments moved past within this step
      for (int i = last_segment + 1; i < g.segment_index; ++i) {
        passed += exec.path_follower().segment(i).length;
      }
      if (passed > 2.0 * (v + kGroundSpeedMargin) * config_.control_period) st.in_order = false;
      last_segment = std::max(last_segment, g.segment_index);
      st.segments_reached = last_segment + 1;
      next_control += control_us;
    }
    if (t_us == next_sample) {
      const Eigen::Vector3d g = gusts_.at(v * t);  // (u, v, w) in the aircraft's frame
      FlightSample f;
      f.t = t;
      f.distance = progress;
      f.p_W = x.p_WB;
      f.roll = std::atan(g.y() / v);
      f.pitch = -std::atan(g.z() / v);
      f.yaw = x.psi;
      out.samples.push_back(f);
      next_sample = sample_time(++j);
      if (next_sample > end_us) break;
    }
    // Fly the command to the next event, in substeps of at most max_substep.
    const std::int64_t t_next = std::min(next_control, next_sample);
    const std::int64_t span = t_next - t_us;
    const std::int64_t n = (span + substep_us - 1) / substep_us;
    const double h = static_cast<double>(span) * kMicro / static_cast<double>(n);
    for (std::int64_t i = 0; i < n; ++i) {
      const double ti = t + static_cast<double>(i) * h;
      const firmware::AircraftState mid = model_.propagate(x, u, 0.5 * h, gust_W(ti, x.psi));
      x = model_.propagate(x, u, h, gust_W(ti + 0.5 * h, mid.psi));
    }
    t_us = t_next;
  }
  if (st.steps > 0) {
    st.cross_track_rms = std::sqrt(e2 / st.steps);
    st.altitude_rms = std::sqrt(h2 / st.steps);
  }
  return out;
}

}  // namespace skyobs::mission
