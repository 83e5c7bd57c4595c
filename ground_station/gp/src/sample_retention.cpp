// SPDX-License-Identifier: MIT
#include "skyobs/gp/sample_retention.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::gp {

SampleRetention::SampleRetention() : SampleRetention(Options()) {}

SampleRetention::SampleRetention(const Options& options) : options_(options) {
  if (!(options.h_tol > 0.0 && options.h_tol < 1.0) || !std::isfinite(options.min_age) ||
      options.min_age < 0.0) {
    throw std::invalid_argument(
        "gp::SampleRetention::Options: h_tol = " + std::to_string(options.h_tol) + ", min_age = " +
        std::to_string(options.min_age) + " s, expected 0 < h_tol < 1 and a finite min_age >= 0");
  }
}

double SampleRetention::max_age(double l_t) const {
  if (!std::isfinite(l_t) || l_t <= 0.0) {
    throw std::invalid_argument("gp::SampleRetention::max_age: l_t = " + std::to_string(l_t) +
                                " s, expected a finite value > 0");
  }
  return std::max(options_.min_age, l_t * std::sqrt(-2.0 * std::log(options_.h_tol)));
}

int SampleRetention::count_expired(const Eigen::VectorXd& times, double t_newest,
                                   double l_t) const {
  const double limit = max_age(l_t);
  // rho < h_tol <=> age > l_t sqrt(-2 log h_tol): a sample exactly at the limit stays.
  const double* end = times.data() + times.size();
  const double* first_kept =
      std::find_if(times.data(), end, [&](double t) { return !(t_newest - t > limit); });
  return static_cast<int>(first_kept - times.data());
}

}  // namespace skyobs::gp
