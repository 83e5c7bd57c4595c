// SPDX-License-Identifier: MIT
#include "skyobs/firmware/trajectory_executor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace skyobs::firmware {
namespace {

// Relative slack on the limits, so that a planner that clamps with the same model (and
// lands exactly on R_min or P_max) is not refused for the last bit of rounding.
constexpr double kLimitSlack = 1e-9;

const ExecutorConfig& validated(const ExecutorConfig& config, const AircraftModel& model) {
  config.validate(model);
  return config;
}

}  // namespace

const char* to_string(PlanStatus status) noexcept {
  switch (status) {
    case PlanStatus::kAccepted:
      return "accepted";
    case PlanStatus::kMalformed:
      return "malformed";
    case PlanStatus::kNotFinite:
      return "not finite";
    case PlanStatus::kStale:
      return "stale";
    case PlanStatus::kStartsInPast:
      return "starts in the past";
    case PlanStatus::kBreaksLimits:
      return "breaks the aircraft limits";
    case PlanStatus::kQueueFull:
      return "queue full";
  }
  return "unknown";
}

void ExecutorConfig::validate(const AircraftModel& model) const {
  const double v = model.params().cruise_airspeed;
  const double r_min = model.min_turn_radius(v);
  if (!std::isfinite(loiter_radius) || std::abs(loiter_radius) < r_min) {
    std::ostringstream os;
    os << "ExecutorConfig.loiter_radius = " << loiter_radius
       << ": expected a finite signed radius with |R| >= " << r_min
       << " m, the minimum turn radius at cruise airspeed " << v << " m/s";
    throw std::invalid_argument(os.str());
  }
  if (max_plan_age_us < 0) {
    throw std::invalid_argument(
        "ExecutorConfig.max_plan_age_us = " + std::to_string(max_plan_age_us) + ": expected >= 0");
  }
  path_following.validate();
  if (max_path_segments < 1) {
    throw std::invalid_argument("ExecutorConfig.max_path_segments = " +
                                std::to_string(max_path_segments) + ": expected >= 1");
  }
}

TrajectoryExecutor::TrajectoryExecutor(const AircraftModel& model, const ExecutorConfig& config)
    : model_(model),
      config_(validated(config, model)),
      follower_(model, config.path_following, config.max_path_segments) {}

int TrajectoryExecutor::pending_before(std::int64_t start_utime) const noexcept {
  int n = 0;
  while (n < num_pending_ && pending_[static_cast<std::size_t>(n)].start_utime < start_utime) ++n;
  return n;
}

PlanStatus TrajectoryExecutor::check(const Plan& plan, std::int64_t now) noexcept {
  char* msg = report_.message.data();
  const std::size_t size = report_.message.size();
  const long long id = static_cast<long long>(plan.plan_id);
  auto refuse = [&](PlanStatus s) {
    report_.status = s;
    return s;
  };

  if (plan.plan_id < 0) {
    std::snprintf(msg, size, "plan %lld refused: plan_id must be >= 0", id);
    return refuse(PlanStatus::kMalformed);
  }
  if (plan.num_slices < 1 || plan.num_slices > kMaxPlanSlices) {
    std::snprintf(msg, size, "plan %lld refused: %d slices, expected 1 to %d", id, plan.num_slices,
                  kMaxPlanSlices);
    return refuse(PlanStatus::kMalformed);
  }
  if (plan.slice_duration_us <= 0 ||
      plan.slice_duration_us >
          (std::numeric_limits<std::int64_t>::max() - plan.start_utime) / plan.num_slices) {
    std::snprintf(msg, size,
                  "plan %lld refused: slice duration %lld us, expected > 0 and no "
                  "overflow of the end time",
                  id, static_cast<long long>(plan.slice_duration_us));
    return refuse(PlanStatus::kMalformed);
  }
  if (!std::isfinite(plan.airspeed)) {
    std::snprintf(msg, size, "plan %lld refused: airspeed %g m/s is not finite", id, plan.airspeed);
    return refuse(PlanStatus::kNotFinite);
  }
  for (int k = 0; k < plan.num_slices; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (std::isnan(plan.turn_radius[i]) || !std::isfinite(plan.p_in[i])) {
      std::snprintf(msg, size,
                    "plan %lld refused: slice %d has R = %g m, P_in = %g W (NaN or "
                    "infinite power)",
                    id, k, plan.turn_radius[i], plan.p_in[i]);
      return refuse(PlanStatus::kNotFinite);
    }
  }
  if (has_last_accepted_ && plan.plan_id <= last_accepted_id_) {
    std::snprintf(msg, size, "plan %lld refused: stale, plan %lld was already accepted", id,
                  static_cast<long long>(last_accepted_id_));
    return refuse(PlanStatus::kStale);
  }
  if (plan.publish_utime < now - config_.max_plan_age_us) {
    std::snprintf(msg, size,
                  "plan %lld refused: stale, published at %lld us, received at %lld "
                  "us, older than %lld us",
                  id, static_cast<long long>(plan.publish_utime), static_cast<long long>(now),
                  static_cast<long long>(config_.max_plan_age_us));
    return refuse(PlanStatus::kStale);
  }
  if (plan.end_utime() <= now) {
    std::snprintf(msg, size, "plan %lld refused: stale, it ended at %lld us, now is %lld us", id,
                  static_cast<long long>(plan.end_utime()), static_cast<long long>(now));
    return refuse(PlanStatus::kStale);
  }
  if (plan.start_utime < now) {
    std::snprintf(msg, size, "plan %lld refused: starts at %lld us, in the past of %lld us", id,
                  static_cast<long long>(plan.start_utime), static_cast<long long>(now));
    return refuse(PlanStatus::kStartsInPast);
  }
  const AircraftParams& p = model_.params();
  const double v = plan.airspeed;
  if (v < p.min_airspeed * (1 - kLimitSlack) || v > p.max_airspeed * (1 + kLimitSlack)) {
    std::snprintf(msg, size, "plan %lld refused: airspeed %g m/s outside [%g, %g] m/s", id, v,
                  p.min_airspeed, p.max_airspeed);
    return refuse(PlanStatus::kBreaksLimits);
  }
  const double r_min = model_.min_turn_radius(std::clamp(v, p.min_airspeed, p.max_airspeed));
  for (int k = 0; k < plan.num_slices; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double r = plan.turn_radius[i];
    if (std::abs(r) < r_min * (1 - kLimitSlack)) {
      std::snprintf(msg, size,
                    "plan %lld refused: slice %d turn radius %g m below the minimum "
                    "%g m at %g m/s",
                    id, k, r, r_min, v);
      return refuse(PlanStatus::kBreaksLimits);
    }
    const double pw = plan.p_in[i];
    if (pw < p.min_input_power - kLimitSlack * p.max_input_power ||
        pw > p.max_input_power * (1 + kLimitSlack)) {
      std::snprintf(msg, size, "plan %lld refused: slice %d P_in %g W outside [%g, %g] W", id, k,
                    pw, p.min_input_power, p.max_input_power);
      return refuse(PlanStatus::kBreaksLimits);
    }
  }
  // Plans starting at or after this one's start are superseded; count what would stay.
  if (pending_before(plan.start_utime) == kMaxPendingPlans) {
    std::snprintf(msg, size, "plan %lld refused: %d plans already wait for their start", id,
                  kMaxPendingPlans);
    return refuse(PlanStatus::kQueueFull);
  }
  return PlanStatus::kAccepted;
}

PlanStatus TrajectoryExecutor::submit(const Plan& plan, std::int64_t now) noexcept {
  report_.plan_id = plan.plan_id;
  const PlanStatus status = check(plan, now);
  if (status != PlanStatus::kAccepted) return status;

  // Hand-over: the new plan rules from its start on. Pending plans that start later are
  // superseded; earlier ones still fly until it starts.
  const int kept = pending_before(plan.start_utime);
  pending_[static_cast<std::size_t>(kept)] = plan;
  num_pending_ = kept + 1;
  last_accepted_id_ = plan.plan_id;
  has_last_accepted_ = true;
  report_.status = PlanStatus::kAccepted;
  std::snprintf(report_.message.data(), report_.message.size(),
                "plan %lld accepted: %d slices of %lld us from %lld us",
                static_cast<long long>(plan.plan_id), plan.num_slices,
                static_cast<long long>(plan.slice_duration_us),
                static_cast<long long>(plan.start_utime));
  command_at(now);  // a plan starting now takes over at once
  return PlanStatus::kAccepted;
}

ExecutorCommand TrajectoryExecutor::fly(const AircraftCommand& command, std::int64_t plan_id,
                                        int slice) const noexcept {
  ExecutorCommand out;
  out.command = model_.clamp(command);  // a no-op for accepted plans, up to kLimitSlack
  out.gamma_target = model_.performance(out.command).gamma_target;
  out.plan_id = plan_id;
  out.slice_index = slice;
  return out;
}

ExecutorCommand TrajectoryExecutor::loiter() const noexcept {
  AircraftCommand c;
  c.airspeed = model_.params().cruise_airspeed;
  c.turn_radius = config_.loiter_radius;
  c.p_in = model_.level_flight_power(c.airspeed, c.turn_radius);
  return fly(c, -1, -1);
}

void TrajectoryExecutor::promote_plans(std::int64_t now) noexcept {
  // Promote every pending plan whose start has come; the latest such one rules.
  int promoted = 0;
  while (promoted < num_pending_ &&
         pending_[static_cast<std::size_t>(promoted)].start_utime <= now) {
    current_ = pending_[static_cast<std::size_t>(promoted)];
    ++promoted;
  }
  if (promoted > 0) {
    for (int i = promoted; i < num_pending_; ++i) {
      pending_[static_cast<std::size_t>(i - promoted)] = pending_[static_cast<std::size_t>(i)];
    }
    num_pending_ -= promoted;
    // Pending plans were dropped when the path was accepted: this one came after it.
    path_active_ = false;
  }
}

ExecutorCommand TrajectoryExecutor::command_at(std::int64_t now) noexcept {
  promote_plans(now);
  if (path_active_) return path_command_;
  return plan_command(now);
}

ExecutorCommand TrajectoryExecutor::command_at(std::int64_t now,
                                               const NavigationState& nav) noexcept {
  promote_plans(now);
  if (!path_active_) return plan_command(now);
  const PathGuidance g = follower_.update(nav);
  if (g.complete) {
    path_active_ = false;  // the path is flown: the safe default takes over
    return plan_command(now);
  }
  path_command_ = fly(g.command, path_id_, -1);
  path_command_.segment_index = g.segment_index;
  path_command_.cross_track = g.cross_track;
  return path_command_;
}

PathStatus TrajectoryExecutor::submit_path(const PathPlan& path, std::int64_t now) noexcept {
  path_report_.path_id = path.path_id;
  char* msg = path_report_.message.data();
  const std::size_t size = path_report_.message.size();
  const long long id = static_cast<long long>(path.path_id);
  auto refuse = [&](PathStatus s) {
    path_report_.status = s;
    return s;
  };
  if (path.path_id < 0) {
    std::snprintf(msg, size, "path %lld refused: path_id must be >= 0", id);
    return refuse(PathStatus::kMalformed);
  }
  if (has_last_path_ && path.path_id <= last_path_id_) {
    std::snprintf(msg, size, "path %lld refused: stale, path %lld was already accepted", id,
                  static_cast<long long>(last_path_id_));
    return refuse(PathStatus::kStale);
  }
  if (path.publish_utime < now - config_.max_plan_age_us) {
    std::snprintf(msg, size,
                  "path %lld refused: stale, published at %lld us, received at %lld us, older "
                  "than %lld us",
                  id, static_cast<long long>(path.publish_utime), static_cast<long long>(now),
                  static_cast<long long>(config_.max_plan_age_us));
    return refuse(PathStatus::kStale);
  }
  const PathStatus status = follower_.set_path(path.segments, path.num_segments, path.airspeed);
  if (status != PathStatus::kAccepted) {
    std::snprintf(msg, size, "path %lld refused: %s", id, follower_.last_message());
    return refuse(status);
  }
  // The path rules from now on: the plan in force and the waiting ones are dropped.
  num_pending_ = 0;
  current_ = Plan{};
  path_active_ = true;
  path_id_ = path.path_id;
  last_path_id_ = path.path_id;
  has_last_path_ = true;
  AircraftCommand level;
  level.airspeed = path.airspeed;
  level.turn_radius = kStraight;
  level.p_in = model_.level_flight_power(level.airspeed, kStraight);
  path_command_ = fly(level, path_id_, -1);
  path_command_.segment_index = 0;
  path_report_.status = PathStatus::kAccepted;
  std::snprintf(msg, size, "path %lld accepted: %d segments, %.1f m at %g m/s", id,
                path.num_segments, follower_.length(), path.airspeed);
  return PathStatus::kAccepted;
}

ExecutorCommand TrajectoryExecutor::plan_command(std::int64_t now) const noexcept {
  if (current_.plan_id < 0 || now < current_.start_utime || now >= current_.end_utime()) {
    return loiter();
  }
  const int k = static_cast<int>((now - current_.start_utime) / current_.slice_duration_us);
  AircraftCommand c;
  c.airspeed = current_.airspeed;
  c.turn_radius = current_.turn_radius[static_cast<std::size_t>(k)];
  c.p_in = current_.p_in[static_cast<std::size_t>(k)];
  return fly(c, current_.plan_id, k);
}

}  // namespace skyobs::firmware
