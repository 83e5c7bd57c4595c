// SPDX-License-Identifier: MIT
#include "skyobs/error_model/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "skyobs/error_model/error_model.hpp"

namespace skyobs::error_model {

void CalibrationTable::add(const Eigen::MatrixXd& e, const Eigen::MatrixXd& sigma) {
  if (e.rows() != e.cols() || sigma.rows() != e.rows() || sigma.cols() != e.cols()) {
    throw std::invalid_argument("CalibrationTable::add: errors " + std::to_string(e.rows()) +
                                " x " + std::to_string(e.cols()) + ", sigma " +
                                std::to_string(sigma.rows()) + " x " +
                                std::to_string(sigma.cols()) + ", expected square and equal");
  }
  for (Eigen::Index k = 0; k < e.rows(); ++k) {
    for (Eigen::Index l = k + 1; l < e.cols(); ++l) {
      const double s = sigma(k, l);
      if (!(s > 0.0)) {
        throw std::invalid_argument("CalibrationTable::add: sigma(" + std::to_string(k) + ", " +
                                    std::to_string(l) + ") = " + std::to_string(s) +
                                    ", expected > 0");
      }
      const double u = e(k, l) / s;
      for (int m = 1; m <= kMaxK; ++m) {
        if (u <= m) ++counts_[m - 1];
      }
      ++num_pairs_;
    }
  }
}

void CalibrationTable::add(const ErrorModel& model, const GraphSample& sample) {
  add(relative_errors(sample), model.predict(sample).sigma);
}

std::vector<CalibrationRow> CalibrationTable::rows() const {
  std::vector<CalibrationRow> out;
  for (int m = 1; m <= kMaxK; ++m) {
    CalibrationRow r;
    r.k = m;
    r.realized = num_pairs_ > 0 ? static_cast<double>(counts_[m - 1]) / num_pairs_ : 0.0;
    r.expected = expected_fraction_within(distribution_, m, dof_);
    out.push_back(r);
  }
  return out;
}

double CalibrationTable::max_abs_deviation() const {
  double worst = 0.0;
  for (const CalibrationRow& r : rows()) worst = std::max(worst, std::abs(r.realized - r.expected));
  return worst;
}

}  // namespace skyobs::error_model
