// SPDX-License-Identifier: MIT
#include "skyobs/firmware/firmware_node.hpp"

namespace skyobs::firmware {

FirmwareFlows FirmwareFlows::for_uav(int uav_id) {
  const std::string i = std::to_string(uav_id);
  FirmwareFlows f;
  f.sensors = "flight" + i + "/sensors";
  f.plan = "planner/plan" + i;
  f.actuators = "firmware" + i + "/actuators";
  f.wind_sample = "firmware" + i + "/wind_sample";
  f.state = "firmware" + i + "/state";
  return f;
}

void wire_firmware(dsaam::Node& node, Firmware& firmware, const FirmwareFlows& flows,
                   const FirmwareTiming& timing) {
  node.subscribe<aircraft_sensors_t>(
      flows.sensors, [&firmware](const aircraft_sensors_t& msg, dsaam::Time, dsaam::Time) {
        firmware.on_sensors(msg);
      });
  if (!flows.plan.empty()) {
    node.subscribe<control_plan_t>(
        flows.plan, [&firmware](const control_plan_t& msg, dsaam::Time t, dsaam::Time) {
          firmware.on_plan(msg, t);
        });
  }
  node.publish<actuator_command_t>(
      flows.actuators,
      [&firmware, period = timing.actuator_period_us](dsaam::Time t, actuator_command_t& msg) {
        firmware.fill_actuator_command(t, msg);
        return t + period;
      },
      dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kObservation, {}});
  const dsaam::Time sample_start = timing.start_us + timing.sample_period_us;
  node.publish<wind_sample_t>(
      flows.wind_sample,
      [&firmware, period = timing.sample_period_us](dsaam::Time t, wind_sample_t& msg) {
        firmware.fill_wind_sample(t, msg);
        return t + period;
      },
      dsaam::OutputOptions{sample_start, dsaam::FlowType::kPrediction, {}});
  node.publish<aircraft_state_t>(
      flows.state,
      [&firmware, period = timing.sample_period_us](dsaam::Time t, aircraft_state_t& msg) {
        firmware.fill_state(t, msg);
        return t + period;
      },
      dsaam::OutputOptions{sample_start, dsaam::FlowType::kPrediction, {}});
}

}  // namespace skyobs::firmware
