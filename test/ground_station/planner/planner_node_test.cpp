// SPDX-License-Identifier: MIT
#include "skyobs/planner/planner_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "dsaam/system.hpp"

namespace skyobs::planner {
namespace {

constexpr dsaam::Time kSecond = 1000000;  // [us]

// A fake mapper publishes a model every 10 s, three fake UAVs their state every second
// (flying straight east at 15 m/s), a fake firmware sink keeps the plans.
std::vector<std::vector<control_plan_t>> run_mission(dsaam::Executor executor) {
  dsaam::System system;
  const PlannerFlows flows = PlannerFlows::for_fleet(3);
  dsaam::Node& mapper = system.add_node("mapper");
  mapper.publish<gp_model_t>(
      flows.model,
      [](dsaam::Time t, gp_model_t& msg) {
        msg = gp_model_t{};
        msg.utime = t;
        for (gp_hyperparameters_t& h : msg.hyperparameters) {
          h.length_scale[0] = h.length_scale[1] = 60.0;
          h.length_scale[2] = 20.0;
          h.length_scale_t = 100.0;
          h.sigma_f = 1.0;
          h.sigma_n = 0.2;
        }
        for (int k = 0; k < 30; ++k) {
          gp_sample_t s{};
          s.utime = t - (k + 1) * kSecond / 3;
          s.p_W[0] = 5.0 * k;
          s.p_W[2] = 800.0;
          s.wind_W[2] = 1.0;
          msg.samples.push_back(s);
        }
        msg.num_samples = static_cast<std::int32_t>(msg.samples.size());
        return t + 10 * kSecond;
      },
      dsaam::OutputOptions{10 * kSecond, dsaam::FlowType::kPrediction, {}});
  for (int uav = 0; uav < 3; ++uav) {
    dsaam::Node& node = system.add_node("firmware" + std::to_string(uav));
    node.publish<aircraft_state_t>(
        flows.states[uav],
        [uav](dsaam::Time t, aircraft_state_t& msg) {
          msg = aircraft_state_t{};
          msg.utime = t;
          msg.uav_id = uav;
          msg.p_WB[0] = 15.0 * static_cast<double>(t) / kSecond;
          msg.p_WB[1] = 40.0 * uav;
          msg.p_WB[2] = 800.0;
          msg.airspeed = 15.0;
          msg.command.turn_radius = INFINITY;
          msg.command.p_in = 30.0;
          msg.command.airspeed = 15.0;
          return t + kSecond;
        },
        dsaam::OutputOptions{kSecond, dsaam::FlowType::kPrediction, {}});
  }
  FleetPlannerConfig config;
  config.planner.goal.lower = Eigen::Vector3d(-200, -200, 990);
  config.planner.goal.upper = Eigen::Vector3d(200, 200, 1010);
  config.planner.num_random = 20;
  config.planner.spsa_iterations = 30;
  config.seed = 3;
  FleetPlanner planner(config);
  wire_planner(system.add_node("planner"), planner, flows);
  std::vector<std::vector<control_plan_t>> received(3);
  dsaam::Node& sink = system.add_node("sink");
  for (int uav = 0; uav < 3; ++uav) {
    sink.subscribe<control_plan_t>(
        flows.plans[uav], [&received, uav](const control_plan_t& m, dsaam::Time, dsaam::Time) {
          received[uav].push_back(m);
        });
  }
  dsaam::RunOptions run;
  run.stop = 25 * kSecond;
  run.executor = executor;
  system.run(run);
  return received;
}

TEST(PlannerNodeTest, PublishesAJointPlanEveryTenSeconds) {
  const auto received = run_mission(dsaam::Executor::kSingle);
  for (int uav = 0; uav < 3; ++uav) {
    ASSERT_EQ(received[uav].size(), 2u) << uav;
    for (int k = 0; k < 2; ++k) {
      const control_plan_t& p = received[uav][k];
      EXPECT_EQ(p.uav_id, uav);
      EXPECT_EQ(p.plan_id, k);
      EXPECT_EQ(p.start_utime, (10 + 10 * k) * kSecond);
      EXPECT_EQ(p.num_slices, 20);
      EXPECT_EQ(p.utility, received[0][k].utility);  // one joint plan
    }
  }
}

TEST(PlannerNodeTest, SameSeedSamePlansWhateverTheExecutor) {
  const auto single = run_mission(dsaam::Executor::kSingle);
  const auto threads = run_mission(dsaam::Executor::kThreads);
  for (int uav = 0; uav < 3; ++uav) {
    ASSERT_EQ(single[uav].size(), threads[uav].size());
    for (std::size_t k = 0; k < single[uav].size(); ++k) {
      EXPECT_EQ(single[uav][k].turn_radius, threads[uav][k].turn_radius);
      EXPECT_EQ(single[uav][k].p_in, threads[uav][k].p_in);
    }
  }
}

TEST(PlannerNodeTest, MismatchedFlowsThrow) {
  dsaam::System system;
  FleetPlanner planner(FleetPlannerConfig{});
  EXPECT_THROW(wire_planner(system.add_node("planner"), planner, PlannerFlows::for_fleet(2)),
               std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::planner
