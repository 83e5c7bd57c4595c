// SPDX-License-Identifier: MIT
#include "skyobs/sim/node/flight_sim_node.hpp"
#include "skyobs/msgs/decode.hpp"

namespace skyobs::sim {

FlightSimFlows FlightSimFlows::for_uav(int uav_id) {
  const std::string i = std::to_string(uav_id);
  FlightSimFlows f;
  f.actuators = "firmware" + i + "/actuators";
  f.sensors = "flight" + i + "/sensors";
  f.truth = "flight" + i + "/truth";
  return f;
}

void wire_flight_sim(dsaam::Node& node, FlightSim& sim, const FlightSimFlows& flows,
                     const FlightSimTiming& timing) {
  node.subscribe<actuator_command_t>(
      flows.actuators,
      [&sim](const actuator_command_t& msg, dsaam::Time, dsaam::Time) { sim.on_actuators(msg); });
  node.publish<aircraft_sensors_t>(
      flows.sensors,
      [&sim, period = timing.sensor_period_us](dsaam::Time t, aircraft_sensors_t& msg) {
        sim.fill_sensors(t, msg);
        return t + period;
      },
      dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kPrediction, {}});
  if (!flows.truth.empty()) {
    node.publish<aircraft_state_t>(
        flows.truth,
        [&sim, period = timing.truth_period_us](dsaam::Time t, aircraft_state_t& msg) {
          sim.fill_truth(t, msg);
          return t + period;
        },
        dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kPrediction, {}});
  }
}

}  // namespace skyobs::sim
