// SPDX-License-Identifier: MIT
#include "skyobs/station/cloud_station.hpp"

#include <cmath>

#include "skyobs/mapper_node/mapper_node.hpp"
#include "skyobs/mapper_node/wind_mapper.hpp"
#include "skyobs/math/seed.hpp"
#include "skyobs/planner/fleet_planner.hpp"
#include "skyobs/planner/planner_node.hpp"

namespace skyobs::station {

namespace {

dsaam::Time micros(double seconds) {
  return static_cast<dsaam::Time>(std::llround(seconds * 1e6));
}

}  // namespace

using mission::Scenario;

CloudStation::CloudStation(const mission::CloudMissionConfig& config, dsaam::Time plan_lead_us)
    : config_(config), plan_lead_us_(plan_lead_us) {
  mapper::WindMapperOptions mo;
  mo.retention.h_tol = config_.retention_h_tol;
  mo.retention.min_age = config_.retention_min_age_s;
  mo.max_samples = config_.max_samples;
  mo.optimizer.restarts = config_.optimizer_restarts;
  for (int k = 0; k < 4; ++k) {
    mo.optimizer.bounds.log_lower[k] = config_.log_length_scale_bounds[0];
    mo.optimizer.bounds.log_upper[k] = config_.log_length_scale_bounds[1];
  }
  for (int k = 4; k < 6; ++k) {
    mo.optimizer.bounds.log_lower[k] = config_.log_sigma_bounds[0];
    mo.optimizer.bounds.log_upper[k] = config_.log_sigma_bounds[1];
  }
  mo.seed = math::derive_seed(config_.seed, "mapper");
  mapper_ = std::make_unique<mapper::WindMapper>(mo);

  planner::FleetPlannerConfig pc;
  pc.num_uavs = config_.num_uavs;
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
  pc.seed = math::derive_seed(config_.seed, "planner");
  planner_ = std::make_unique<planner::FleetPlanner>(pc);
}

CloudStation::~CloudStation() = default;

void CloudStation::declare_mapper(dsaam::Node& node) {
  mapper::MapperTiming mt;
  mt.model_period_us = micros(config_.replan_period_s);
  mt.start_us = mt.model_period_us;
  mapper::wire_mapper(node, *mapper_, mapper::MapperFlows::for_fleet(config_.num_uavs), mt,
                      [this](double s) {
                        wall_times_.gp_fit_s += s;
                        ++wall_times_.gp_fits;
                      });
}

void CloudStation::declare_planner(dsaam::Node& node) {
  planner::PlannerTiming pt;
  pt.plan_period_us = micros(config_.replan_period_s);
  pt.start_us = pt.plan_period_us;
  pt.lead_us = plan_lead_us_;
  planner::wire_planner(node, *planner_, planner::PlannerFlows::for_fleet(config_.num_uavs), pt,
                        [this](double s) {
                          wall_times_.planning_s += s;
                          ++wall_times_.plans;
                        });
}

}  // namespace skyobs::station
