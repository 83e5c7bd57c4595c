// SPDX-License-Identifier: MIT
#pragma once

#include <vector>

#include <Eigen/Core>

#include "skyobs/error_model/error_distribution.hpp"
#include "skyobs/error_model/graph_sample.hpp"

namespace skyobs::error_model {

class ErrorModel;

/// One line of the calibration table of thesis fig. 3.22: the fraction of pairs with
/// e_kl <= k sigma_kl, and the fraction the assumed distribution expects.
struct CalibrationRow {
  int k = 0;
  double realized = 0.0;
  double expected = 0.0;
};

/// Accumulates pairs (e, sigma) into the table for k = 1..kMaxK.
class CalibrationTable {
 public:
  static constexpr int kMaxK = 6;
  /// dof: nu of kStudentT (ignored by the other laws).
  explicit CalibrationTable(ErrorDistribution distribution, double dof = 0.0)
      : distribution_(distribution), dof_(dof) {}

  /// Adds the strict upper triangle of e (true errors) against sigma (n x n both).
  /// @throws std::invalid_argument on mismatched sizes or a non-positive sigma.
  void add(const Eigen::MatrixXd& e, const Eigen::MatrixXd& sigma);
  /// Adds every pair of the sample, predicted by the model.
  void add(const ErrorModel& model, const GraphSample& sample);

  long long num_pairs() const { return num_pairs_; }
  std::vector<CalibrationRow> rows() const;
  /// Largest |realized - expected| over k = 1..kMaxK.
  double max_abs_deviation() const;

 private:
  ErrorDistribution distribution_;
  double dof_;
  long long counts_[kMaxK] = {};
  long long num_pairs_ = 0;
};

}  // namespace skyobs::error_model
