// SPDX-License-Identifier: MIT
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace skyobs::mission {

/// One figure of a scenario over its runs: mean, standard error of the mean (NaN below two
/// runs), sample std, median and the 9th and 91st percentiles (the whiskers of the
/// thesis' box plots), over the runs where the figure is finite (n of them).
struct FigureStats {
  double mean, se, std, median, p9, p91;
  int n;
};

/// FigureStats of `values`, NaN and infinities left out. Percentiles interpolate linearly
/// between order statistics (numpy's default), so they agree with the figures' script.
FigureStats figure_stats(const std::vector<double>& values);

/// The figures of one cloud mission's report.json that the thesis compares across
/// scenarios (1.4.2), by name:
///   final_battery, battery_used            fleet mean at the end, as a fraction (1.17)
///   rmse_w_after_100s                      vertical-wind RMSE along the executed
///                                          trajectories, iterations from 100 s (1.10)
///   snd_mean_after_100s, snd_std_after_100s  standard normal deviate (1.12; std: mean of
///                                          the iterations' stds, mean: pooled)
///   snd_predictive_std_after_100s          the same against V[f*] + sigma_n^2
///   pos_err_xy, pos_err_z                  open-loop position error after a replan (1.14)
///   altitude_mean_after_100s               mean altitude of the fleet from 100 s (1.16)
///   altitude_std_after_100s                spread of the fleet's altitudes from 100 s
///   error_ahead_20s_at_100s, _at_290s      |w error| 20 s ahead along the plans made at
///                                          100 s and 290 s (1.13)
///   box_rmse_w                             RMSE of w over the box at the end (1.18)
///   cov_below_1e-2                         share of the w GP's correlation values of the
///                                          models of 50-100 s at most 1e-2 (1.19)
/// A figure the report lacks (an earlier build's) is NaN.
std::map<std::string, double> run_figures(const nlohmann::json& report);

/// The thesis' comparison of scenarios from their runs' reports (scenario -> reports):
/// per scenario, each figure's FigureStats, and across scenarios
///   battery_saving_vs_no_energy  1 - used / used('no-energy'), of the means, with a 95 %
///                                interval (delta method, the two means independent);
///   cov_distance_vs_no_info      cov_below_1e-2 minus that of 'no-info' (fig. 1.19's
///                                distance at 1e-2, in shares), with its standard error;
///   box_rmse_w against 'no-energy': the difference of the means and its z score.
/// Each with the thesis' value and, where skyobs sets a target, "PASS" or "MISS".
/// Scenarios missing from `reports` (or without runs) are left out of what needs them.
nlohmann::json compare_scenarios(const std::map<std::string, std::vector<nlohmann::json>>& reports);

/// The comparison as a table, one line per figure, a column per scenario ("mean +- se"),
/// the thesis' value beside; then the targets, PASS or MISS.
std::string comparison_table(const nlohmann::json& comparison);

}  // namespace skyobs::mission
