// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::mission {

/// The metrics of the thesis' figures 1.10-1.19 for one mission, from its log (every
/// flow) and the true wind. Only simulation results: the same log gives the same bytes.
///
/// Per iteration k (a model and plans at T_k, every replan period), over the executed
/// trajectories (true positions every dt in [T_k, T_k + replan period)) of every UAV,
/// with the w GP of the model of T_k and the true vertical wind w:
///   rmse_w     sqrt(mean (w - mean_w)^2)                                 (fig. 1.10)
///   std_mean   mean of the predicted std of w                            (fig. 1.11)
///   snd_mean, snd_std  of the standard normal deviate (w - mean_w) / std (fig. 1.12)
///   snd_predictive_mean, snd_predictive_std  the same with the predictive std,
///              sqrt(std^2 + sigma_n^2) (sigma_n the w GP's noise hyperparameter)
///   pos_err_xy, pos_err_z  [m] per UAV: its plan rolled out from its state at T_k in the
///              model's mean wind for one replan period, against the true position (1.14)
///   error_ahead_w  [m/s] at every error_ahead_dt from 0 to 20 s ahead: |w - mean_w| along
///              the plans of T_k rolled out in the model's mean wind, the fleet's mean (1.13;
///              null beyond the plans' horizon)
///   hyperparameters of the three GPs (1.15), and per UAV altitude, battery (1.16, 1.17).
/// At the end: RMSE of w over the box on a 10 m grid at the last model's time (1.18);
/// CDF of the off-diagonal values of the w GP's correlation matrix k / sigma_f^2 for the
/// models of 50-100 s (1.19). The predicted std is that of the latent wind f, since the
/// truth compared is noise-free.
/// @throws std::invalid_argument if the log lacks a flow of the mission or is inconsistent.
nlohmann::json compute_cloud_report(const CloudMissionConfig& config,
                                    const std::vector<double>& headings,
                                    const sim::WindField& truth, const std::vector<LogEvent>& log);

/// The thesis' quality targets checked against a report (README, issue of the mission):
/// one line per target, "PASS"/"MISS", and the figures.
std::string cloud_summary(const nlohmann::json& report, const nlohmann::json& timing);

}  // namespace skyobs::mission
