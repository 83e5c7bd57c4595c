// SPDX-License-Identifier: MIT
#include "skyobs/mapper_node/mapper_node.hpp"
#include "skyobs/msgs/decode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <skyobs/wind_sample_t.hpp>

#include "dsaam/system.hpp"

namespace skyobs::mapper {
namespace {

constexpr dsaam::Time kSecond = 1000000;  // [us]

struct Received {
  std::vector<gp_model_t> models;
};

// Three fake UAVs publish a wind sample every second from t = 1 s, the mapper publishes a
// model every 10 s, a fake planner keeps them.
Received run_mission(dsaam::Executor executor) {
  dsaam::System system;
  WindMapperOptions options;
  options.seed = 7;
  WindMapper mapper(options);
  const MapperFlows flows = MapperFlows::for_fleet(3);
  for (int uav = 0; uav < 3; ++uav) {
    dsaam::Node& node = system.add_node("firmware" + std::to_string(uav));
    node.publish<wind_sample_t>(
        flows.wind_samples[uav],
        [uav](dsaam::Time t, wind_sample_t& msg) {
          const double s = static_cast<double>(t) / kSecond;
          msg.utime = t;
          msg.uav_id = uav;
          msg.p_WB[0] = 15.0 * s * std::cos(2.0 * uav);
          msg.p_WB[1] = 15.0 * s * std::sin(2.0 * uav);
          msg.p_WB[2] = 800.0 + s;
          msg.wind_W[0] = 2.0 + 0.1 * std::sin(msg.p_WB[0] / 50.0);
          msg.wind_W[1] = -1.0;
          msg.wind_W[2] = 0.5 * std::cos(msg.p_WB[1] / 80.0);
          for (double& v : msg.wind_var) v = 0.01;
          return t + kSecond;
        },
        dsaam::OutputOptions{kSecond, dsaam::FlowType::kPrediction, {}});
  }
  dsaam::Node& mapper_node = system.add_node("mapper");
  wire_mapper(mapper_node, mapper, flows);
  Received received;
  dsaam::Node& planner = system.add_node("planner");
  planner.subscribe<gp_model_t>(flows.model, [&](const gp_model_t& m, dsaam::Time, dsaam::Time) {
    received.models.push_back(m);
  });
  dsaam::RunOptions run;
  run.stop = 35 * kSecond;
  run.executor = executor;
  system.run(run);
  return received;
}

TEST(MapperNodeTest, PublishesAModelEveryTenSecondsFromEarlierSamples) {
  const Received r = run_mission(dsaam::Executor::kSingle);
  ASSERT_EQ(r.models.size(), 3u);
  for (std::size_t i = 0; i < r.models.size(); ++i) {
    const gp_model_t& m = r.models[i];
    const dsaam::Time t = static_cast<dsaam::Time>(10 * (i + 1)) * kSecond;
    EXPECT_EQ(m.utime, t);
    EXPECT_EQ(m.model_id, static_cast<std::int64_t>(i));
    // Samples at 1 s .. t - 1 s from three UAVs: the model of T precedes the samples of T.
    EXPECT_EQ(m.num_samples, 3 * (10 * static_cast<int>(i + 1) - 1));
    EXPECT_LT(m.samples.back().utime, t);
    for (const gp_hyperparameters_t& h : m.hyperparameters) {
      EXPECT_TRUE(std::isfinite(h.log_marginal_likelihood));
      EXPECT_GE(h.length_scale_t, 1.0);
      EXPECT_LE(h.length_scale_t, std::exp(5.0) + 1e-9);
    }
  }
}

TEST(MapperNodeTest, SameBitsWhateverTheExecutor) {
  const Received single = run_mission(dsaam::Executor::kSingle);
  const Received threads = run_mission(dsaam::Executor::kThreads);
  ASSERT_EQ(single.models.size(), threads.models.size());
  for (std::size_t i = 0; i < single.models.size(); ++i) {
    std::vector<std::uint8_t> a(single.models[i].getEncodedSize());
    std::vector<std::uint8_t> b(threads.models[i].getEncodedSize());
    single.models[i].encode(a.data(), 0, static_cast<int>(a.size()));
    threads.models[i].encode(b.data(), 0, static_cast<int>(b.size()));
    EXPECT_EQ(a, b) << "model " << i;
  }
}

// Samples of several flows at one timestamp need not be in time order across the flows (a
// live station stamps each vehicle's messages at the tick it takes them at): the mapper gets
// each period's samples in time order, ties in flow order.
TEST(MapperNodeTest, SamplesOfSeveralFlowsGoInTimeOrder) {
  dsaam::System system;
  WindMapperOptions options;
  options.seed = 7;
  WindMapper mapper(options);
  const MapperFlows flows = MapperFlows::for_fleet(2);
  for (int uav = 0; uav < 2; ++uav) {
    // Both at DSAAM times 1, 2, ... s; UAV 0's samples measured later than UAV 1's.
    system.add_node("live" + std::to_string(uav))
        .publish<wind_sample_t>(
            flows.wind_samples[uav],
            [uav](dsaam::Time t, wind_sample_t& msg) {
              msg = wind_sample_t{};
              msg.utime = t - (uav == 0 ? 100000 : 600000);
              msg.uav_id = uav;
              msg.p_WB[0] = 10.0 * static_cast<double>(t) / kSecond + 50 * uav;
              msg.p_WB[2] = 900;
              msg.wind_W[2] = 0.3 * uav;
              return t + kSecond;
            },
            dsaam::OutputOptions{kSecond, dsaam::FlowType::kPrediction, {}});
  }
  wire_mapper(system.add_node("mapper"), mapper, flows);
  std::vector<gp_model_t> models;
  system.add_node("planner").subscribe<gp_model_t>(
      flows.model, [&](const gp_model_t& m, dsaam::Time, dsaam::Time) { models.push_back(m); });
  dsaam::RunOptions run;
  run.stop = 21 * kSecond;
  ASSERT_NO_THROW(system.run(run));
  ASSERT_EQ(models.size(), 2u);
  const gp_model_t& m = models[1];
  ASSERT_EQ(m.num_samples, 2 * 19);
  for (int k = 1; k < m.num_samples; ++k) EXPECT_LE(m.samples[k - 1].utime, m.samples[k].utime);
  EXPECT_EQ(m.samples.front().uav_id, 1);  // 0.4 s, before UAV 0's 0.9 s
}

}  // namespace
}  // namespace skyobs::mapper
