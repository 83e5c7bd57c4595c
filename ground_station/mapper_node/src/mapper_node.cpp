// SPDX-License-Identifier: MIT
#include "skyobs/mapper_node/mapper_node.hpp"

#include <chrono>

#include <skyobs/wind_sample_t.hpp>

namespace skyobs::mapper {

MapperFlows MapperFlows::for_fleet(int num_uavs) {
  MapperFlows f;
  for (int i = 0; i < num_uavs; ++i) {
    f.wind_samples.push_back("firmware" + std::to_string(i) + "/wind_sample");
  }
  f.model = "mapper/gp_model";
  return f;
}

void wire_mapper(dsaam::Node& node, WindMapper& mapper, const MapperFlows& flows,
                 const MapperTiming& timing, MapperWallTimeProbe probe) {
  for (const std::string& flow : flows.wind_samples) {
    node.subscribe<wind_sample_t>(
        flow, [&mapper](const wind_sample_t& msg, dsaam::Time, dsaam::Time) {
          mapper.add_sample(msg.utime, msg.uav_id, Eigen::Map<const Eigen::Vector3d>(msg.p_WB),
                            Eigen::Map<const Eigen::Vector3d>(msg.wind_W));
        });
  }
  node.publish<gp_model_t>(
      flows.model,
      [&mapper, period = timing.model_period_us, probe = std::move(probe)](dsaam::Time t,
                                                                           gp_model_t& msg) {
        const auto t0 = std::chrono::steady_clock::now();
        mapper.learn_hyperparameters();
        mapper.fill_model(t, msg);
        if (probe)
          probe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        return t + period;
      },
      dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kPrediction, {}});
}

}  // namespace skyobs::mapper
