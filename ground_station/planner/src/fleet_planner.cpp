// SPDX-License-Identifier: MIT
#include "skyobs/planner/fleet_planner.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::planner {
namespace {

constexpr double kSecondsPerMicrosecond = 1e-6;  // [s/us]

gp::Hyperparameters from_message(const gp_hyperparameters_t& m) {
  gp::Hyperparameters h;
  h.length_scales << m.length_scale[0], m.length_scale[1], m.length_scale[2], m.length_scale_t;
  h.sigma_f = m.sigma_f;
  h.sigma_n = m.sigma_n;
  h.to_log();  // validates: throws unless all finite and > 0
  return h;
}

}  // namespace

std::vector<gp::GaussianProcess> gaussian_processes_from_model(const gp_model_t& model) {
  std::vector<gp::GaussianProcess> gps;
  for (int c = 0; c < 3; ++c) gps.emplace_back(from_message(model.hyperparameters[c]));
  for (const gp_sample_t& s : model.samples) {
    const gp::Input x(s.p_W[0], s.p_W[1], s.p_W[2], kSecondsPerMicrosecond * s.utime);
    for (int c = 0; c < 3; ++c) gps[c].add_sample(x, s.wind_W[c]);
  }
  return gps;
}

FleetPlanner::FleetPlanner(const FleetPlannerConfig& config)
    : config_(config), model_(config.aircraft) {
  if (config_.num_uavs < 1) {
    throw std::invalid_argument("planner::FleetPlanner: num_uavs = " +
                                std::to_string(config_.num_uavs) + ", expected >= 1");
  }
  config_.planner.validate();
  // Checks the weights and the airspeed now rather than at the first plan.
  ControlLimits::from_aircraft(model_, config_.planner.airspeed, config_.planner.step_fraction);
  states_.resize(config_.num_uavs);
}

FleetPlanner::~FleetPlanner() = default;

void FleetPlanner::set_model(const gp_model_t& model) {
  std::vector<gp::GaussianProcess> gps = gaussian_processes_from_model(model);
  GpInformationModel::Options io;
  io.airspeed = config_.planner.airspeed;
  io.sample_period = config_.planner.dt;
  io.samples_per_uav = config_.planner.num_slices;
  io.max_conditioning_samples = config_.max_conditioning_samples;
  gps_ = std::move(gps);
  wind_ = std::make_unique<GpWindModel>(gps_[0], gps_[1], gps_[2]);
  FleetUtility::Options uo;
  uo.airspeed = config_.planner.airspeed;
  uo.dt = config_.planner.dt;
  uo.goal = config_.planner.goal;
  uo.weights = UtilityWeights::no_information();
  io.max_climb_rate = FleetUtility(model_, *wind_, nullptr, uo).max_climb_rate();
  information_ = std::make_unique<GpInformationModel>(
      std::vector<const gp::GaussianProcess*>{&gps_[0], &gps_[1], &gps_[2]}, io);
}

void FleetPlanner::set_state(const aircraft_state_t& state) {
  const std::string where = "planner::FleetPlanner::set_state: UAV " +
                            std::to_string(state.uav_id) + " at utime " +
                            std::to_string(state.utime);
  if (state.uav_id < 0 || state.uav_id >= config_.num_uavs) {
    throw std::invalid_argument(where + ": uav_id outside [0, " + std::to_string(config_.num_uavs) +
                                ")");
  }
  const bool finite = std::isfinite(state.p_WB[0]) && std::isfinite(state.p_WB[1]) &&
                      std::isfinite(state.p_WB[2]) && std::isfinite(state.psi) &&
                      std::isfinite(state.gamma) && std::isfinite(state.command.p_in);
  if (!finite || std::isnan(state.command.turn_radius) || state.command.turn_radius == 0.0) {
    throw std::invalid_argument(where + ": non-finite state or invalid command (R = " +
                                std::to_string(state.command.turn_radius) +
                                "), expected finite values and R != 0");
  }
  states_[state.uav_id] = state;
}

bool FleetPlanner::ready() const {
  if (!wind_) return false;
  for (const auto& s : states_) {
    if (s) return true;
  }
  return false;
}

std::vector<control_plan_t> FleetPlanner::plan(std::int64_t start_utime) {
  if (!ready()) {
    throw std::logic_error("planner::FleetPlanner::plan at utime " + std::to_string(start_utime) +
                           ": no model or no UAV's state yet");
  }
  const double t0 = kSecondsPerMicrosecond * start_utime;
  std::vector<UavStart> starts;
  std::vector<int> planned(config_.num_uavs, -1);  // UAV -> its index among the starts
  for (const auto& s : states_) {
    if (!s) continue;
    planned[static_cast<std::size_t>(s->uav_id)] = static_cast<int>(starts.size());
    if (s->utime > start_utime) {
      throw std::invalid_argument("planner::FleetPlanner::plan: state of UAV " +
                                  std::to_string(s->uav_id) + " at utime " +
                                  std::to_string(s->utime) + " is newer than the plan start " +
                                  std::to_string(start_utime));
    }
    UavStart start;
    start.state.p_WB = Eigen::Vector3d(s->p_WB[0], s->p_WB[1], s->p_WB[2]);
    start.state.psi = s->psi;
    start.state.gamma = s->gamma;
    start.state.energy_j = s->energy_j;
    firmware::AircraftCommand u;
    u.turn_radius = s->command.turn_radius;
    u.p_in = s->command.p_in;
    u.airspeed = config_.planner.airspeed;
    const double lag = kSecondsPerMicrosecond * (start_utime - s->utime);
    if (lag > 0.0) {
      start.state =
          model_.propagate(start.state, u, lag, wind_->mean_wind(start.state.p_WB, t0 - lag));
    }
    start.command = from_command(model_.clamp(u));
    starts.push_back(start);
  }
  PlannerOptions options = config_.planner;
  options.seed = config_.seed + static_cast<std::uint64_t>(plans_);
  Planner planner(model_, *wind_, information_.get(), options);
  PlanResult result = planner.plan(starts, t0);

  std::vector<control_plan_t> plans(config_.num_uavs);
  for (int j = 0; j < config_.num_uavs; ++j) {
    control_plan_t& p = plans[j];
    p.utime = start_utime;
    p.uav_id = j;
    p.plan_id = plans_;
    p.start_utime = start_utime;
    p.slice_duration_us = static_cast<std::int64_t>(std::llround(options.dt * 1e6));
    p.airspeed = options.airspeed;
    p.num_slices = options.num_slices;
    const int k = planned[static_cast<std::size_t>(j)];
    if (k < 0) {  // never heard of: nothing to plan from
      p.plan_id = -1;
      p.num_slices = 0;
      continue;
    }
    for (const firmware::AircraftCommand& u : result.commands[static_cast<std::size_t>(k)]) {
      p.turn_radius.push_back(u.turn_radius);
      p.p_in.push_back(u.p_in);
    }
    p.utility = result.utility.total;
    p.utility_energy = result.utility.energy;
    p.utility_information = result.utility.information;
    p.utility_goal = result.utility.goal;
  }
  ++plans_;
  last_result_ = std::move(result);
  return plans;
}

}  // namespace skyobs::planner
