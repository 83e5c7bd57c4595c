// SPDX-License-Identifier: MIT
#include "skyobs/mapper_node/mapper_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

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
  // The samples of a period, added in time order at the model step: the mapper takes its
  // samples in time order, and the flows of several UAVs, consumed flow by flow at one
  // timestamp, need not be (a live station stamps each vehicle's messages at the tick it
  // takes them at). A stable sort keeps the order of samples already in time order, ties
  // in flow order, so the mapper sees what it would see sample by sample.
  auto pending = std::make_shared<std::vector<wind_sample_t>>();
  for (const std::string& flow : flows.wind_samples) {
    node.subscribe<wind_sample_t>(flow, [pending](const wind_sample_t& msg, dsaam::Time,
                                                  dsaam::Time) { pending->push_back(msg); });
  }
  node.publish<gp_model_t>(
      flows.model,
      [&mapper, pending, period = timing.model_period_us, probe = std::move(probe)](
          dsaam::Time t, gp_model_t& msg) {
        const auto t0 = std::chrono::steady_clock::now();
        std::stable_sort(
            pending->begin(), pending->end(),
            [](const wind_sample_t& a, const wind_sample_t& b) { return a.utime < b.utime; });
        for (const wind_sample_t& s : *pending)
          mapper.add_sample(s.utime, s.uav_id, Eigen::Map<const Eigen::Vector3d>(s.p_WB),
                            Eigen::Map<const Eigen::Vector3d>(s.wind_W));
        pending->clear();
        mapper.learn_hyperparameters();
        mapper.fill_model(t, msg);
        if (probe)
          probe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        return t + period;
      },
      dsaam::OutputOptions{timing.start_us, dsaam::FlowType::kPrediction, {}});
}

}  // namespace skyobs::mapper
