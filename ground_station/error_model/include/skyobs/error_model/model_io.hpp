// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "skyobs/error_model/error_model.hpp"
#include "skyobs/error_model/graph_sample.hpp"

namespace skyobs::error_model {

/// On-disk formats (JSON, doubles written with 17 significant digits: they read back bit
/// for bit).
///
/// A dataset is a directory of graph files, `*.json`, read in name order. One file, one
/// snapshot:
///   { "format": "skyobs.error_model.graph", "version": 1,
///     "mission": "area-3",               // free text: held-out splits group by it
///     "num_features": 30,
///     "p_WK_estimate": [[x, y, z], ...],  // [m] W (ENU), SLAM estimate aligned on W
///     "p_WK_truth":    [[x, y, z], ...],  // [m] W (ENU), ground truth
///     "edges": [ {"i": 0, "j": 1, "x": [f_0, ..., f_29]}, ... ],   // EdgeFeatures
///     "baseline_sigma": [s_01, s_02, ..., s_0(n-1), s_12, ..., s_(n-2)(n-1)] }  // optional
///
/// "baseline_sigma" (optional, evaluation only): [m] the Hessian baseline's sigma_kl
/// (hessian_baseline.hpp) of every pair k < l, the strict upper triangle row by row,
/// n (n - 1) / 2 values, all finite and > 0. A version-1 file may omit it
/// (GraphSample::baseline_sigma then stays empty), so datasets without a baseline read; a
/// list of the wrong length or with a value <= 0 is an error naming the file.
///
/// A model file:
///   { "format": "skyobs.error_model.model", "version": 1,
///     "config": { "num_features", "f_hidden": [...], "num_channels", "g_hidden": [...],
///                 "sigma_floor", "distribution": "maxwell" | "half_normal" | "student_t",
///                 "dof": nu (only, and required, with "student_t") },
///     "feature_mean": [...], "feature_scale": [...], "parameters": [...] }
constexpr int kGraphFormatVersion = 1;
constexpr int kModelFormatVersion = 1;

struct NamedSample {
  std::string name;     ///< file stem
  std::string mission;  ///< "mission" field
  GraphSample sample;
};

/// @throws std::runtime_error on an unreadable file, std::invalid_argument on a wrong
///   format, version or shape (message names the file and the field).
void write_graph(const std::string& path, const GraphSample& sample, const std::string& mission);
NamedSample read_graph(const std::string& path);
/// Every `*.json` of the directory, in name order. @throws also when there is none.
std::vector<NamedSample> read_dataset(const std::string& dir);
/// The number of features per edge that every edge of every graph has: what a model trained
/// on them takes (the crop snapshots write EdgeFeatures::kSize; datasets flown before the
/// attitude features have kThesisSize). `what` names the data in the message.
/// @throws std::invalid_argument when the graphs disagree (naming the first that does) or no
///   graph has an edge.
int feature_count(const std::vector<NamedSample>& data, const std::string& what);

void write_model(const std::string& path, const ErrorModel& model);
/// @throws std::invalid_argument on a wrong format or version, or parameters whose number
///   does not match the stated architecture.
ErrorModel read_model(const std::string& path);

}  // namespace skyobs::error_model
