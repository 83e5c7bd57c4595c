// SPDX-License-Identifier: MIT
// The cloud mission end to end, in process: determinism across executors, the report, and
// replay against the recording.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include <skyobs/wind_sample_t.hpp>

#include "dsaam/codec.hpp"
#include "dsaam/envelope.hpp"
#include "dsaam/identity.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/msgs/decode.hpp"
#include "skyobs/sim/missions/cloud_mission.hpp"
#include "skyobs/sim/missions/cloud_report.hpp"
#include "skyobs/sim/missions/cloud_run.hpp"
#include "skyobs/station/replay.hpp"

namespace skyobs::mission {
namespace {

using skyobs::station::replay_ground_station;
using skyobs::station::ReplayResult;
using ::testing::HasSubstr;

CloudMissionConfig small() {
  return load_cloud_mission_config(std::string(SKYOBS_TEST_DIR) + "/cloud_small.yaml");
}

struct MissionRun {
  std::vector<LogEvent> log;
  nlohmann::json report;
};

MissionRun fly(const CloudMissionConfig& config, dsaam::Executor executor) {
  CloudMission mission(config);
  int progress = 0;
  CloudRunOutput out =
      run_cloud_in_process(mission, executor, [&progress](dsaam::Time) { ++progress; });
  EXPECT_EQ(progress, static_cast<int>(mission.plan_times().size()));
  MissionRun r;
  r.report = compute_cloud_report(config, mission.headings(), *mission.wind(), out.log);
  r.log = std::move(out.log);
  return r;
}

bool same_log(const std::vector<LogEvent>& a, const std::vector<LogEvent>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].utime != b[i].utime || a[i].channel != b[i].channel || a[i].data != b[i].data) {
      return false;
    }
  }
  return true;
}

class CloudMissionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    threads_ = new MissionRun(fly(small(), dsaam::Executor::kThreads));
  }
  static void TearDownTestSuite() { delete threads_; }
  static MissionRun* threads_;
};
MissionRun* CloudMissionTest::threads_ = nullptr;

TEST_F(CloudMissionTest, EveryFlowIsRecordedAtItsRate) {
  const CloudMissionConfig c = small();
  std::map<std::string, int> count;
  for (const LogEvent& e : threads_->log) ++count[e.channel];
  // [0, 40 s]: 0.1 s flows 401 messages, 1 s flows 40 (from 1 s), plans and models 4.
  for (int i = 0; i < c.num_uavs; ++i) {
    const std::string id = std::to_string(i);
    EXPECT_EQ(count["flight" + id + "/sensors"], 401);
    EXPECT_EQ(count["flight" + id + "/truth"], 401);
    EXPECT_EQ(count["firmware" + id + "/actuators"], 401);
    EXPECT_EQ(count["firmware" + id + "/wind_sample"], 40);
    EXPECT_EQ(count["firmware" + id + "/state"], 40);
    EXPECT_EQ(count["planner/plan" + id], 4);
  }
  EXPECT_EQ(count["mapper/gp_model"], 4);
  for (std::size_t k = 1; k < threads_->log.size(); ++k) {
    ASSERT_LE(threads_->log[k - 1].utime, threads_->log[k].utime) << "log not in time order";
  }
}

TEST_F(CloudMissionTest, SameSeedSameBitsWhateverTheExecutor) {
  const MissionRun single = fly(small(), dsaam::Executor::kSingle);
  EXPECT_TRUE(same_log(single.log, threads_->log));
  EXPECT_EQ(single.report.dump(), threads_->report.dump());
  CloudMissionConfig other = small();
  other.seed = 8;
  const MissionRun different = fly(other, dsaam::Executor::kSingle);
  EXPECT_FALSE(same_log(different.log, threads_->log));
}

TEST_F(CloudMissionTest, ReportHasThePerIterationMetrics) {
  const nlohmann::json& r = threads_->report;
  const auto& its = r.at("iterations");
  ASSERT_EQ(its.size(), 3u);  // models at 10, 20, 30 s; the one at 40 s has no future
  for (const auto& it : its) {
    EXPECT_TRUE(it.at("rmse_w").is_number());
    EXPECT_GE(it.at("rmse_w").get<double>(), 0.0);
    EXPECT_LT(it.at("rmse_w").get<double>(), 5.0);
    EXPECT_TRUE(it.at("snd_std").is_number());
    // Against V[f*] + sigma_n^2 as well: a positive, finite spread.
    ASSERT_TRUE(it.at("snd_predictive_std").is_number()) << it.dump();
    EXPECT_GT(it.at("snd_predictive_std").get<double>(), 0.0);
    EXPECT_TRUE(it.at("snd_predictive_mean").is_number());
    // Along the plans, every dt from 0 to 20 s ahead (their horizon is 20 slices of 1 s
    // here): absolute errors.
    ASSERT_EQ(it.at("error_ahead_w").size(),
              static_cast<std::size_t>(20.0 / it.at("error_ahead_dt").get<double>()) + 1)
        << it.dump();
    for (const auto& e : it.at("error_ahead_w")) {
      ASSERT_TRUE(e.is_number()) << it.dump();
      EXPECT_GE(e.get<double>(), 0.0);
    }
    ASSERT_EQ(it.at("battery").size(), 2u);
    for (const auto& b : it.at("battery")) {
      EXPECT_GT(b.get<double>(), 0.5);
      EXPECT_LE(b.get<double>(), 1.0);
    }
    for (const auto& e : it.at("pos_err_xy")) {
      ASSERT_TRUE(e.is_number()) << it.dump();
      EXPECT_LT(e.get<double>(), 100.0);  // 10 s of open loop at 15 m/s: 150 m flown
    }
    EXPECT_EQ(it.at("hyperparameters").size(), 3u);
  }
  EXPECT_EQ(r.at("series").at("t").size(), 41u);
  EXPECT_EQ(r.at("end").at("box_points").get<int>(), 41 * 41 * 3);
  // The fraction of correlations below each threshold grows with it, to 1.
  const auto& f = r.at("end").at("cov_cdf_50_100s").at("fraction");
  for (std::size_t k = 1; k < f.size(); ++k) EXPECT_LE(f[k - 1], f[k]);
}

TEST_F(CloudMissionTest, ReplayReproducesEveryModelAndPlan) {
  const ReplayResult r = replay_ground_station(small(), threads_->log);
  EXPECT_TRUE(r.identical) << r.first_difference;
  EXPECT_EQ(r.models_compared, 4);
  EXPECT_EQ(r.plans_compared, 8);
}

TEST_F(CloudMissionTest, ReplayNamesTheFirstDifference) {
  // Change one recorded wind sample (UAV 1 at 5 s): the model of 10 s learns from it.
  CloudMission mission(small());
  const dsaam::Topology topology = cloud_topology(mission);
  std::vector<LogEvent> log = threads_->log;
  bool changed = false;
  for (LogEvent& e : log) {
    if (e.channel != "firmware1/wind_sample" || e.utime != 5000000) continue;
    const auto& codec = dsaam::codec_for<wind_sample_t>();
    dsaam::DecodedData d = dsaam::decode_data(codec, e.data.data(), e.data.size());
    ASSERT_TRUE(d.ok) << d.error;
    auto s = std::make_shared<wind_sample_t>(
        *static_cast<const wind_sample_t*>(d.message.payload.get()));
    s->wind_W[2] += 1.0;
    d.message.payload = s;
    e.data.clear();
    dsaam::encode_data(codec, d.message, dsaam::hash_name("firmware1"),
                       dsaam::topology_id(topology), e.data);
    changed = true;
  }
  ASSERT_TRUE(changed);
  const ReplayResult r = replay_ground_station(small(), log);
  EXPECT_FALSE(r.identical);
  EXPECT_THAT(r.first_difference, HasSubstr("'mapper/gp_model' at t = 10 s"));
  EXPECT_EQ(r.models_compared, 0);
}

TEST(CloudMissionNodes, NamesAndErrors) {
  CloudMission mission(small());
  EXPECT_EQ(mission.node_names(), (std::vector<std::string>{"flight0", "flight1", "firmware0",
                                                            "firmware1", "mapper", "planner"}));
  dsaam::Node stranger("stranger");
  EXPECT_THROW(mission.declare(stranger), std::invalid_argument);
  EXPECT_EQ(mission.plan_times().size(), 4u);
  EXPECT_EQ(mission.headings().size(), 2u);
  for (double h : mission.headings()) {
    EXPECT_GT(h, -M_PI);
    EXPECT_LE(h, M_PI);
  }
}

// The mission file's wind_field: section, read by the world's reader, names the file too.
TEST(CloudMissionConfigTest, WindFieldErrorsNameTheMissionFile) {
  auto error_of = [](const std::string& wind_field) {
    try {
      CloudMission mission(cloud_mission_config_from_yaml(wind_field, "m.yaml", "."));
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(error_of("wind_field: {seed: 1, sigma: 2}\n"),
              HasSubstr("m.yaml: wind_field.sigma: unknown key (known: mean_wind, "));
  EXPECT_THAT(error_of("wind_field: {seed: 1, turbulence: {sigma: x}}\n"),
              HasSubstr("m.yaml: wind_field.turbulence.sigma: malformed value 'x', expected a "
                        "number"));
  EXPECT_THAT(error_of("wind_field: {seed: 1, ring_exponent: 9}\n"),
              HasSubstr("m.yaml: wind_field.ring_exponent: 9 is out of range"));
  EXPECT_THAT(error_of("wind_field: {mean_wind: [1, 2]}\n"),
              HasSubstr("m.yaml: wind_field.seed: missing key"));
  EXPECT_THAT(error_of("wind_field: {netcdf: les.nc, seed: 1}\n"),
              HasSubstr("m.yaml: wind_field.seed: unknown key (known: netcdf)"));
  EXPECT_THAT(error_of("wind_field: {netcdf: missing.nc}\n"),
              HasSubstr("m.yaml: wind_field.netcdf: ./missing.nc: cannot open"));
}

}  // namespace
}  // namespace skyobs::mission
