// SPDX-License-Identifier: MIT
// The thesis' comparison of a batch's scenarios: each figure's statistics over runs, the
// figures read from a report, the comparisons across scenarios with their intervals and
// targets, against values worked out by hand.
#include "skyobs/sim/missions/batch_comparison.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using nlohmann::json;
using skyobs::mission::compare_scenarios;
using skyobs::mission::comparison_table;
using skyobs::mission::figure_stats;
using skyobs::mission::run_figures;
using ::testing::HasSubstr;

constexpr double kTight = 1e-12;  // rounding only
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A report with what the comparison reads: a final battery, a box RMSE, a fleet of two
// at 50, 100 and 150 s, and a correlation CDF.
json report(double final_battery, double box_rmse) {
  json r;
  r["summary"] = {{"final_battery_mean", final_battery},
                  {"box_rmse_w", box_rmse},
                  {"rmse_w_after_100s", 0.5},
                  {"snd_std_after_100s", 1.3},
                  {"snd_mean_pooled_after_100s", -0.1},
                  {"pos_err_xy_mean", 2.0},
                  {"pos_err_z_mean", 3.0}};
  r["series"] = {{"t", {50.0, 100.0, 150.0}},
                 {"altitude", {{900.0, 1100.0}, {1000.0, 1200.0}, {800.0, 1000.0}}}};
  // Fig. 1.13: errors at 0, 10 and 20 s ahead (dt 10 s) along the plans of 100 s.
  r["iterations"] = {{{"t", 90.0}, {"error_ahead_dt", 10.0}, {"error_ahead_w", {9.0, 9.0, 9.0}}},
                     {{"t", 100.0}, {"error_ahead_dt", 10.0}, {"error_ahead_w", {0.1, 0.2, 0.4}}}};
  r["end"]["cov_cdf_50_100s"] = {{"thresholds", {1e-3, 1e-2, 1e-1}}, {"fraction", {0.1, 0.3, 0.7}}};
  return r;
}

TEST(BatchComparisonTest, FigureStatsLeaveOutNanAndInterpolatePercentiles) {
  const auto s = figure_stats({4.0, 1.0, kNaN, 3.0, 2.0});
  EXPECT_EQ(s.n, 4);
  EXPECT_NEAR(s.mean, 2.5, kTight);
  EXPECT_NEAR(s.std, std::sqrt(5.0 / 3.0), kTight);
  EXPECT_NEAR(s.se, std::sqrt(5.0 / 3.0) / 2.0, kTight);
  EXPECT_NEAR(s.median, 2.5, kTight);
  EXPECT_NEAR(s.p9, 1.0 + 0.09 * 3.0, kTight);  // numpy's linear interpolation
  EXPECT_NEAR(s.p91, 1.0 + 0.91 * 3.0, kTight);
  const auto one = figure_stats({7.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 7.0);
  EXPECT_TRUE(std::isnan(one.se)) << "no standard error from one run";
  EXPECT_EQ(figure_stats({}).n, 0);
}

TEST(BatchComparisonTest, RunFiguresReadTheReport) {
  const auto f = run_figures(report(0.8, 0.6));
  EXPECT_NEAR(f.at("battery_used"), 0.2, kTight);
  EXPECT_EQ(f.at("box_rmse_w"), 0.6);
  EXPECT_EQ(f.at("pos_err_z"), 3.0);
  // From 100 s: 1000, 1200, 800, 1000.
  EXPECT_NEAR(f.at("altitude_mean_after_100s"), 1000.0, kTight);
  EXPECT_NEAR(f.at("altitude_std_after_100s"), std::sqrt(80000.0 / 3.0), 1e-9);
  EXPECT_EQ(f.at("cov_below_1e-2"), 0.3);
  EXPECT_EQ(f.at("error_ahead_20s_at_100s"), 0.4);  // the plan of 100 s, 20 s ahead
  EXPECT_TRUE(std::isnan(f.at("error_ahead_20s_at_290s"))) << "no iteration at 290 s";
  // A figure an earlier build's report lacks is NaN, not 0.
  EXPECT_TRUE(std::isnan(f.at("snd_predictive_std_after_100s")));
  EXPECT_TRUE(std::isnan(run_figures(json::object()).at("box_rmse_w")));
}

TEST(BatchComparisonTest, SavingIntervalAndBoxSignificanceAcrossScenarios) {
  const auto c = compare_scenarios({
      {"no-energy", {report(0.80, 0.50), report(0.82, 0.52)}},
      {"all", {report(0.85, 0.70), report(0.85, 0.74)}},
      {"no-info", {report(0.90, 0.90), report(0.86, 0.94)}},
  });
  // 'all' used 0.15 against 0.19: 1 - 0.15 / 0.19; the standard error of 'no-energy' is
  // 0.01, that of 'all' 0, so the ratio's is 0.15 / 0.19 * 0.01 / 0.19.
  const json& saving = c["all"]["battery_saving_vs_no_energy"];
  EXPECT_NEAR(saving["value"].get<double>(), 1.0 - 0.15 / 0.19, 1e-12);
  const double se = 0.15 / 0.19 * 0.01 / 0.19;
  EXPECT_NEAR(saving["se"].get<double>(), se, 1e-12);
  EXPECT_NEAR(saving["ci95"][0].get<double>(), 1.0 - 0.15 / 0.19 - 1.959963984540054 * se, 1e-12);
  EXPECT_EQ(saving["result"], "PASS");  // 21 % >= 15 %
  // 'no-info' used 0.12: 36.8 %, target 20 %.
  EXPECT_EQ(c["no-info"]["battery_saving_vs_no_energy"]["result"], "PASS");
  EXPECT_FALSE(c["no-energy"].contains("battery_saving_vs_no_energy"));

  // Box RMSE: 'all' 0.72 against 0.51, significant but more than 0.1 m/s worse: a miss;
  // 'no-info' 0.92: significant, a pass.
  const json& box_all = c["all"]["box_rmse_w_vs_no_energy"];
  EXPECT_NEAR(box_all["difference"].get<double>(), 0.21, 1e-12);
  EXPECT_NEAR(box_all["z"].get<double>(), 0.21 / std::hypot(0.02, 0.01), 1e-9);
  EXPECT_EQ(box_all["result"], "MISS");
  EXPECT_EQ(c["no-info"]["box_rmse_w_vs_no_energy"]["result"], "PASS");

  // Same correlation CDF everywhere: no distance.
  EXPECT_NEAR(c["all"]["cov_distance_vs_no_info"]["value"].get<double>(), 0.0, kTight);
  EXPECT_EQ(c["no-energy"]["figures"]["final_battery"]["n"], 2);
  EXPECT_EQ(c["no-energy"]["figures"]["rmse_w_after_100s"]["thesis"], "0.5 (every scenario)");

  const std::string table = comparison_table(c);
  EXPECT_THAT(table, HasSubstr("PASS 'all' uses 21.1 % less battery than 'no-energy'"));
  EXPECT_THAT(table, HasSubstr("MISS 'no-energy' maps the box better than 'all': +0.210 m/s"));
  EXPECT_THAT(table, HasSubstr("box RMSE w at the end [m/s] (1.18)"));
  EXPECT_THAT(table, HasSubstr("0.510 +- 0.010 (n 2)"));
}

TEST(BatchComparisonTest, AScenarioWithoutRunsIsLeftOutOfTheComparisons) {
  const auto c = compare_scenarios({{"no-energy", {}}, {"all", {report(0.85, 0.7)}}});
  EXPECT_FALSE(c["all"].contains("battery_saving_vs_no_energy"));
  EXPECT_EQ(c["no-energy"]["figures"]["final_battery"]["n"], 0);
  // One run: no standard error, so no significance.
  EXPECT_EQ(c["all"]["box_rmse_w_vs_no_energy"]["result"], "MISS");
  EXPECT_THAT(comparison_table(c), HasSubstr("0.700 (n 1)"));
}

}  // namespace
