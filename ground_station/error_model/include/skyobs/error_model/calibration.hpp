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
///
/// Tables scored by different laws (e.g. the per-area models of a cross-validation, each with
/// its refitted nu) can be merged: the expected fraction is then the mean over the pairs of
/// the fraction each pair's law expects, which is what the realized fraction estimates.
class CalibrationTable {
 public:
  static constexpr int kMaxK = 6;
  /// dof: nu of kStudentT (ignored by the other laws).
  explicit CalibrationTable(ErrorDistribution distribution, double dof = 0.0)
      : components_{Component{distribution, dof, 0}} {}

  /// Adds the strict upper triangle of e (true errors) against sigma (n x n both).
  /// @throws std::invalid_argument on mismatched sizes or a non-positive sigma.
  void add(const Eigen::MatrixXd& e, const Eigen::MatrixXd& sigma);
  /// Adds every pair of the sample, predicted by the model.
  void add(const ErrorModel& model, const GraphSample& sample);

  /// Adds the other table's pairs, with their law.
  void merge(const CalibrationTable& other);

  long long num_pairs() const { return num_pairs_; }
  std::vector<CalibrationRow> rows() const;
  /// Largest |realized - expected| over k = 1..kMaxK.
  double max_abs_deviation() const;

 private:
  /// Pairs scored by one law.
  struct Component {
    ErrorDistribution distribution;
    double dof;
    long long pairs;
  };

  std::vector<Component> components_;  // the constructor's law first, then merged ones
  long long counts_[kMaxK] = {};
  long long num_pairs_ = 0;
};

/// The held-out calibration target: realized within `tolerance` of the
/// expected fraction at 1 and 2 sigma, and at least `three_sigma_ratio` of it at 3 sigma.
struct CalibrationTarget {
  double tolerance = 0.05;
  double three_sigma_ratio = 0.98;

  bool met_by(const CalibrationTable& table) const;
};

}  // namespace skyobs::error_model
