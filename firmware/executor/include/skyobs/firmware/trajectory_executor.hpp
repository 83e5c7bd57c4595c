// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/firmware/path_follower.hpp"

namespace skyobs::firmware {

/// [slices] capacity of a Plan: the thesis plans 20 slices of 1 s (1.4.1.4).
inline constexpr int kMaxPlanSlices = 64;
/// [plans] accepted plans waiting for their start time.
inline constexpr int kMaxPendingPlans = 4;

/// An open-loop control plan (msgs/control_plan_t.lcm, thesis 1.3): slice k applies
/// (turn_radius[k], p_in[k]) at `airspeed` over
/// [start_utime + k slice_duration_us, start_utime + (k + 1) slice_duration_us).
/// Fixed capacity, trivially copyable: the control loop never allocates.
struct Plan {
  std::int64_t plan_id = -1;                         ///< [-] increases with every plan of a UAV
  std::int64_t publish_utime = 0;                    ///< [us] when the planner published it
  std::int64_t start_utime = 0;                      ///< [us] start of slice 0
  std::int64_t slice_duration_us = 0;                ///< [us] dt, > 0
  double airspeed = 15.0;                            ///< [m/s] V
  int num_slices = 0;                                ///< [-] in [1, kMaxPlanSlices]
  std::array<double, kMaxPlanSlices> turn_radius{};  ///< [m] signed R (+inf straight)
  std::array<double, kMaxPlanSlices> p_in{};         ///< [W] P_in

  /// [us] end of the last slice.
  std::int64_t end_utime() const {
    return start_utime + static_cast<std::int64_t>(num_slices) * slice_duration_us;
  }
};

/// Why a plan was refused (or kAccepted).
enum class PlanStatus {
  kAccepted,
  kMalformed,     ///< num_slices outside [1, kMaxPlanSlices], dt <= 0, or times overflow
  kNotFinite,     ///< a NaN turn radius, or a NaN or infinite power or airspeed
  kStale,         ///< plan_id not newer than the last accepted, too old, or already over
  kStartsInPast,  ///< start_utime before the time it was received
  kBreaksLimits,  ///< airspeed, |R| or P_in outside the aircraft limits
  kQueueFull,     ///< kMaxPendingPlans plans already wait for their start
};

/// "accepted", "malformed", ...
const char* to_string(PlanStatus status) noexcept;

/// Configuration of TrajectoryExecutor.
struct ExecutorConfig {
  /// [m] signed radius of the safe default: a level loiter circle at cruise airspeed,
  /// flown whenever no plan covers the current time (before the first plan, after a plan
  /// runs out). > 0 circles left.
  double loiter_radius = 50.0;
  /// [us] a plan received more than this after its publication is stale (paths too).
  std::int64_t max_plan_age_us = 2000000;
  /// The guidance law of the path-following mode (see PathFollower).
  PathFollowerConfig path_following;
  /// [segments] capacity of the path-following mode, reserved at construction.
  int max_path_segments = kDefaultMaxPathSegments;

  /// @throws std::invalid_argument if loiter_radius is not finite, or below the minimum
  /// turn radius at cruise airspeed of `model`, or max_plan_age_us < 0, or path_following
  /// fails PathFollowerConfig::validate(), or max_path_segments < 1.
  void validate(const AircraftModel& model) const;
};

/// What the executor flies at a given time.
struct ExecutorCommand {
  AircraftCommand command;    ///< the command to fly (within the limits)
  double gamma_target = 0.0;  ///< [rad] steady flight-path angle it leads to (eq. 1.28)
  std::int64_t plan_id = -1;  ///< plan (or path) executed, -1 when loitering
  int slice_index = -1;       ///< slice executed, -1 when loitering or following a path
  int segment_index = -1;     ///< path segment followed, -1 unless following a path
  double cross_track = 0.0;   ///< [m] signed distance to that segment, > 0 left of it
  bool loiter() const { return plan_id < 0; }
  bool following_path() const { return segment_index >= 0; }
};

/// A Dubins path offered to the path-following mode (msgs/coverage_plan_t.lcm): a view of
/// the caller's segments, copied on acceptance.
struct PathPlan {
  std::int64_t path_id = -1;              ///< [-] increases with every path of a UAV
  std::int64_t publish_utime = 0;         ///< [us] when the planner published it
  double airspeed = 15.0;                 ///< [m/s] V to hold
  const PathSegment* segments = nullptr;  ///< in flight order, each starting where the last ends
  int num_segments = 0;                   ///< [-] in [1, ExecutorConfig::max_path_segments]
};

/// Outcome of the last submit_path(), as PlanReport.
struct PathReport {
  PathStatus status = PathStatus::kAccepted;
  std::int64_t path_id = -1;
  std::array<char, 200> message{};  ///< NUL-terminated, empty before the first submit_path()
};

/// Outcome of the last submit(): status and a human-readable message, e.g.
/// "plan 7 refused: slice 3 turn radius 10 m below the minimum 16.9 m at 15 m/s".
struct PlanReport {
  PlanStatus status = PlanStatus::kAccepted;
  std::int64_t plan_id = -1;
  std::array<char, 160> message{};  ///< NUL-terminated, empty before the first submit()
};

/// Executes plans of (R, P_in) slices in open loop (thesis 1.4.1.3): at any time the
/// command is the slice of the plan in force, or the safe loiter circle when no plan covers
/// that time. A refused plan changes nothing: the current plan continues, and the report
/// says why. An accepted plan replaces the plan in force from its start time on, mid-slice
/// if need be (hand-over); until then the previous plan continues. noexcept and
/// allocation-free after construction.
///
/// Path-following mode (crop mission, thesis 3.5.1): an accepted PathPlan (submit_path) is
/// flown in closed loop by a PathFollower from the time it is received, replacing the plan
/// in force and any pending plan; command_at(now, nav) then returns the guidance command.
/// The mode ends when the path's end is passed (loiter follows) or when a plan accepted
/// after the path starts (the plan's usual hand-over).
class TrajectoryExecutor {
 public:
  /// @throws std::invalid_argument if `config` fails ExecutorConfig::validate().
  TrajectoryExecutor(const AircraftModel& model, const ExecutorConfig& config);

  /// Offers `plan`, received at `now_utime` [us]. Refusal rules, in order: malformed
  /// (also a negative plan_id), not
  /// finite, stale (plan_id <= the last accepted id, now - publish_utime > max_plan_age_us,
  /// or end_utime() <= now), starts in the past (start_utime < now), breaks the limits of
  /// the aircraft model (exactly its clamp: airspeed, |R| >= min_turn_radius(V), P_in range),
  /// queue full.
  PlanStatus submit(const Plan& plan, std::int64_t now_utime) noexcept;

  /// The command in force at `now_utime` [us]. Plans whose start has come take over.
  /// In path-following mode, with no state estimate to steer by, it repeats the last
  /// guidance command (straight and level at the path's airspeed before the first).
  /// @pre now_utime does not decrease between calls.
  ExecutorCommand command_at(std::int64_t now_utime) noexcept;

  /// As command_at(now_utime), but in path-following mode one guidance step from `nav`.
  ExecutorCommand command_at(std::int64_t now_utime, const NavigationState& nav) noexcept;

  /// Offers `path`, received at `now_utime` [us]. Refusal rules, in order: path_id < 0
  /// (malformed); stale (path_id <= the last accepted path id, or now - publish_utime >
  /// max_plan_age_us); then PathFollower::set_path's checks. A refused path changes nothing.
  PathStatus submit_path(const PathPlan& path, std::int64_t now_utime) noexcept;

  /// True while a path is being followed.
  bool following_path() const { return path_active_; }
  const PathFollower& path_follower() const { return follower_; }
  const PathReport& last_path_report() const { return path_report_; }

  /// The safe default: level loiter at cruise airspeed on `loiter_radius`.
  ExecutorCommand loiter() const noexcept;

  const PlanReport& last_report() const { return report_; }
  /// The plan in force (plan_id -1 if none yet).
  const Plan& current_plan() const { return current_; }
  int pending_plans() const { return num_pending_; }
  std::int64_t last_accepted_id() const { return last_accepted_id_; }

 private:
  PlanStatus check(const Plan& plan, std::int64_t now_utime) noexcept;
  int pending_before(std::int64_t start_utime) const noexcept;  // pending plans starting earlier
  ExecutorCommand fly(const AircraftCommand& command, std::int64_t plan_id,
                      int slice) const noexcept;
  void promote_plans(std::int64_t now_utime) noexcept;  // ends the path mode if one starts
  ExecutorCommand plan_command(std::int64_t now_utime) const noexcept;

  AircraftModel model_;  // a copy: small, and no lifetime to watch
  ExecutorConfig config_;
  Plan current_;
  std::array<Plan, kMaxPendingPlans> pending_{};  // starts strictly increasing
  int num_pending_ = 0;
  std::int64_t last_accepted_id_ = -1;
  bool has_last_accepted_ = false;
  PlanReport report_;
  PathFollower follower_;  // its segments reserved at construction
  bool path_active_ = false;
  std::int64_t path_id_ = -1;
  std::int64_t last_path_id_ = -1;
  bool has_last_path_ = false;
  ExecutorCommand path_command_;  // last guidance command
  PathReport path_report_;
};

}  // namespace skyobs::firmware
