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
      ++components_.front().pairs;
    }
  }
}

void CalibrationTable::merge(const CalibrationTable& other) {
  for (const Component& c : other.components_) {
    auto same = std::find_if(components_.begin(), components_.end(), [&c](const Component& m) {
      return m.distribution == c.distribution && m.dof == c.dof;
    });
    if (same == components_.end()) {
      components_.push_back(c);
    } else {
      same->pairs += c.pairs;
    }
  }
  for (int m = 0; m < kMaxK; ++m) counts_[m] += other.counts_[m];
  num_pairs_ += other.num_pairs_;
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
    if (components_.size() == 1 || num_pairs_ == 0) {
      r.expected =
          expected_fraction_within(components_.front().distribution, m, components_.front().dof);
    } else {
      double sum = 0.0;
      for (const Component& c : components_) {
        sum += static_cast<double>(c.pairs) * expected_fraction_within(c.distribution, m, c.dof);
      }
      r.expected = sum / static_cast<double>(num_pairs_);
    }
    out.push_back(r);
  }
  return out;
}

bool CalibrationTarget::met_by(const CalibrationTable& table) const {
  const std::vector<CalibrationRow> r = table.rows();
  return table.num_pairs() > 0 && std::abs(r[0].realized - r[0].expected) <= tolerance &&
         std::abs(r[1].realized - r[1].expected) <= tolerance &&
         r[2].realized >= three_sigma_ratio * r[2].expected;
}

double CalibrationTable::max_abs_deviation() const {
  double worst = 0.0;
  for (const CalibrationRow& r : rows()) worst = std::max(worst, std::abs(r.realized - r.expected));
  return worst;
}

}  // namespace skyobs::error_model
