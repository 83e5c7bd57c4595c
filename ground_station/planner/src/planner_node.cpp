// SPDX-License-Identifier: MIT
#include "skyobs/planner/planner_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <chrono>

#include <memory>
#include <stdexcept>

namespace skyobs::planner {

PlannerFlows PlannerFlows::for_fleet(int num_uavs) {
  PlannerFlows f;
  f.model = "mapper/gp_model";
  for (int i = 0; i < num_uavs; ++i) {
    f.states.push_back("firmware" + std::to_string(i) + "/state");
    f.plans.push_back("planner/plan" + std::to_string(i));
  }
  return f;
}

void wire_planner(dsaam::Node& node, FleetPlanner& planner, const PlannerFlows& flows,
                  const PlannerTiming& timing, PlannerWallTimeProbe probe) {
  const std::size_t n = static_cast<std::size_t>(planner.num_uavs());
  if (flows.states.size() != n || flows.plans.size() != n) {
    throw std::invalid_argument("planner::wire_planner: " + std::to_string(flows.states.size()) +
                                " state and " + std::to_string(flows.plans.size()) +
                                " plan flows, expected " + std::to_string(n) + " of each");
  }
  node.subscribe<gp_model_t>(flows.model, [&planner](const gp_model_t& msg, dsaam::Time,
                                                     dsaam::Time) { planner.set_model(msg); });
  for (const std::string& flow : flows.states) {
    node.subscribe<aircraft_state_t>(flow, [&planner](const aircraft_state_t& msg, dsaam::Time,
                                                      dsaam::Time) { planner.set_state(msg); });
  }
  // The joint plan of the current period, shared by the plan flows' producers.
  struct Cache {
    dsaam::Time t = -1;
    std::vector<control_plan_t> plans;
  };
  auto cache = std::make_shared<Cache>();
  for (std::size_t j = 0; j < n; ++j) {
    node.publish<control_plan_t>(
        flows.plans[j],
        [&planner, cache, j, period = timing.plan_period_us, lead = timing.lead_us, probe](
            dsaam::Time t, control_plan_t& msg) {
          if (cache->t != t) {
            cache->t = t;
            cache->plans.clear();
            if (planner.ready()) {
              const auto t0 = std::chrono::steady_clock::now();
              cache->plans = planner.plan(t + lead);
              for (control_plan_t& p : cache->plans) p.utime = t;
              if (probe) {
                probe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
              }
            }
          }
          if (cache->plans.empty()) {
            msg = control_plan_t{};
            msg.utime = t;
            msg.uav_id = static_cast<std::int32_t>(j);
            msg.plan_id = -1;
            msg.start_utime = t + lead;
            msg.num_slices = 0;
          } else {
            msg = cache->plans[j];
          }
          return t + period;
        },
        dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kObservation, {}});
  }
}

}  // namespace skyobs::planner
