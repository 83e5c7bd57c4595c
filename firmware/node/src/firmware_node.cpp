// SPDX-License-Identifier: MIT
#include "skyobs/firmware/firmware_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <memory>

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

namespace {

std::int64_t epoch_us(const dsaam::Node& node) {
  const dsaam::Pacer* p = node.pacer();
  return p ? p->epoch_realtime_ns() / 1000 : 0;
}

}  // namespace

void wire_firmware(dsaam::Node& node, Firmware& firmware, const FirmwareFlows& flows,
                   const FirmwareTiming& timing, const FirmwareLink* link) {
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
  const dsaam::Time sample_start = timing.start_us + timing.sample_period_us;
  const bool link_plans = link && link->poll && flows.plan.empty();
  const bool link_reports =
      link && link->report && flows.state.empty() && flows.wind_sample.empty();
  auto next_report = std::make_shared<dsaam::Time>(sample_start);
  node.publish<actuator_command_t>(
      flows.actuators,
      [&firmware, &node, link, link_plans, link_reports, next_report,
       sample_period = timing.sample_period_us,
       period = timing.actuator_period_us](dsaam::Time t, actuator_command_t& msg) {
        if (link_plans) {
          const std::int64_t e = epoch_us(node);
          for (control_plan_t plan : link->poll(e, t)) {
            plan.utime -= e;
            plan.start_utime -= e;
            const PlanStatus status = firmware.on_plan(plan, t);
            if (link->verdict)
              link->verdict(plan, status, firmware.executor().last_report().message.data());
          }
        }
        firmware.fill_actuator_command(t, msg);
        if (link_reports && t >= *next_report) {
          aircraft_state_t state;
          wind_sample_t sample;
          firmware.fill_state(t, state);
          firmware.fill_wind_sample(t, sample);
          link->report(epoch_us(node), t, state, sample);
          while (*next_report <= t) *next_report += sample_period;
        }
        return t + period;
      },
      dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kObservation, {}});
  if (flows.wind_sample.empty() || flows.state.empty()) return;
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
