// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/cloud_mission.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "skyobs/firmware/firmware.hpp"
#include "skyobs/firmware/firmware_node.hpp"
#include "skyobs/mapper_node/mapper_node.hpp"
#include "skyobs/mapper_node/wind_mapper.hpp"
#include "skyobs/math/constants.hpp"
#include "skyobs/planner/fleet_planner.hpp"
#include "skyobs/planner/planner_node.hpp"
#include "skyobs/sim/node/flight_sim.hpp"
#include "skyobs/sim/node/flight_sim_node.hpp"
#include "skyobs/sim/random/rng.hpp"
#include "skyobs/sim/wind/wind_field_loader.hpp"

namespace skyobs::mission {
namespace {

using skyobs::math::kPi;

dsaam::Time micros(double seconds) {
  return static_cast<dsaam::Time>(std::llround(seconds * 1e6));
}

}  // namespace

CloudMission::CloudMission(const CloudMissionConfig& config) : config_(config) {
  config_.validate("cloud mission");
  wind_ = sim::make_wind_field(config_.wind_field, config_.base_dir,
                               config_.source.empty() ? "cloud mission" : config_.source);
  const int n = config_.num_uavs;

  headings_ = config_.headings_rad;
  if (headings_.empty()) {
    // The thesis' "random initial headings" (1.4.1.4), uniform in (-pi, pi].
    std::mt19937_64 rng(sim::derive_seed(config_.seed, "mission/headings"));
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1), portable
      headings_.push_back(kPi - 2.0 * kPi * u);
    }
  }

  for (int i = 0; i < n; ++i) {
    const std::string id = std::to_string(i);
    sim::FlightSimConfig fc;
    fc.uav_id = i;
    fc.mission_seed = config_.seed;
    fc.p_WB0 = config_.start_position;
    fc.psi0 = headings_[i];
    flights_.push_back(std::make_unique<sim::FlightSim>(fc, wind_));

    firmware::FirmwareConfig fw;
    fw.uav_id = i;
    fw.wind.mode = config_.sampling == Sampling::kIdeal
                       ? firmware::WindEstimatorConfig::Mode::kIdeal
                       : firmware::WindEstimatorConfig::Mode::kKalman;
    fw.wind.ideal_noise_std = config_.sample_noise;
    fw.wind.seed = sim::derive_seed(config_.seed, "firmware" + id + "/wind_estimator");
    firmwares_.push_back(std::make_unique<firmware::Firmware>(fw));
  }

  mapper::WindMapperOptions mo;
  mo.retention.h_tol = config_.retention_h_tol;
  mo.retention.min_age = config_.retention_min_age_s;
  mo.optimizer.restarts = config_.optimizer_restarts;
  for (int k = 0; k < 4; ++k) {
    mo.optimizer.bounds.log_lower[k] = config_.log_length_scale_bounds[0];
    mo.optimizer.bounds.log_upper[k] = config_.log_length_scale_bounds[1];
  }
  for (int k = 4; k < 6; ++k) {
    mo.optimizer.bounds.log_lower[k] = config_.log_sigma_bounds[0];
    mo.optimizer.bounds.log_upper[k] = config_.log_sigma_bounds[1];
  }
  mo.seed = sim::derive_seed(config_.seed, "mapper");
  mapper_ = std::make_unique<mapper::WindMapper>(mo);

  planner::FleetPlannerConfig pc;
  pc.num_uavs = n;
  pc.planner.num_slices = config_.horizon_slices;
  pc.planner.dt = config_.dt_s;
  pc.planner.airspeed = config_.airspeed;
  pc.planner.num_random = config_.random_samples;
  pc.planner.spsa_iterations = config_.spsa_iterations;
  pc.planner.goal.lower = config_.box_center - 0.5 * config_.box_size;
  pc.planner.goal.upper = config_.box_center + 0.5 * config_.box_size;
  switch (config_.scenario) {
    case Scenario::kAll:
      pc.planner.weights = planner::UtilityWeights::all();
      break;
    case Scenario::kNoInformation:
      pc.planner.weights = planner::UtilityWeights::no_information();
      break;
    case Scenario::kNoEnergy:
      pc.planner.weights = planner::UtilityWeights::no_energy();
      break;
  }
  pc.max_conditioning_samples = config_.max_conditioning_samples;
  pc.seed = sim::derive_seed(config_.seed, "planner");
  planner_ = std::make_unique<planner::FleetPlanner>(pc);
}

CloudMission::~CloudMission() = default;

std::vector<std::string> CloudMission::node_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < config_.num_uavs; ++i) names.push_back("flight" + std::to_string(i));
  for (int i = 0; i < config_.num_uavs; ++i) names.push_back("firmware" + std::to_string(i));
  names.push_back("mapper");
  names.push_back("planner");
  return names;
}

dsaam::Time CloudMission::stop_utime() const {
  return micros(config_.duration_s) + 1;
}

std::vector<dsaam::Time> CloudMission::plan_times() const {
  std::vector<dsaam::Time> times;
  const dsaam::Time period = micros(config_.replan_period_s);
  for (dsaam::Time t = period; t < stop_utime(); t += period) times.push_back(t);
  return times;
}

void CloudMission::declare(dsaam::Node& node) {
  const std::string& name = node.name();
  const dsaam::Time sample_period = micros(config_.dt_s);
  const dsaam::Time replan = micros(config_.replan_period_s);
  for (int i = 0; i < config_.num_uavs; ++i) {
    if (name == "flight" + std::to_string(i)) {
      sim::wire_flight_sim(node, *flights_[i], sim::FlightSimFlows::for_uav(i));
      return;
    }
    if (name == "firmware" + std::to_string(i)) {
      firmware::FirmwareTiming ft;
      ft.sample_period_us = sample_period;
      firmware::wire_firmware(node, *firmwares_[i], firmware::FirmwareFlows::for_uav(i), ft);
      return;
    }
  }
  if (name == "mapper") {
    mapper::MapperTiming mt;
    mt.model_period_us = replan;
    mt.start_us = replan;
    mapper::wire_mapper(node, *mapper_, mapper::MapperFlows::for_fleet(config_.num_uavs), mt,
                        [this](double s) {
                          wall_times_.gp_fit_s += s;
                          ++wall_times_.gp_fits;
                        });
    return;
  }
  if (name == "planner") {
    planner::PlannerTiming pt;
    pt.plan_period_us = replan;
    pt.start_us = replan;
    planner::wire_planner(node, *planner_, planner::PlannerFlows::for_fleet(config_.num_uavs), pt,
                          [this](double s) {
                            wall_times_.planning_s += s;
                            ++wall_times_.plans;
                          });
    return;
  }
  throw std::invalid_argument("cloud mission: no node '" + name + "'");
}

}  // namespace skyobs::mission
