// SPDX-License-Identifier: MIT
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include <Eigen/Core>

namespace skyobs::error_model {

/// Tolerance tier of every analytic-vs-central-difference check: relative error < 1e-5.
constexpr double kGradientTolerance = 1e-5;

namespace testing_support {

/// max_k |g_k - fd_k| / max(|g_k|, |fd_k|, floor), with central differences of step h.
/// The floor keeps an entry whose derivative is ~0 (a dead ReLU) from dividing by zero:
/// such entries are compared absolutely at that scale. Prints the figure.
inline double max_relative_error(const std::function<double(const Eigen::VectorXd&)>& f,
                                 const Eigen::VectorXd& x, const Eigen::VectorXd& g,
                                 double h = 1e-6, double floor = 1e-3) {
  double worst = 0.0;
  Eigen::VectorXd xp = x;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double step = h * std::max(1.0, std::abs(x(k)));
    xp(k) = x(k) + step;
    const double fp = f(xp);
    xp(k) = x(k) - step;
    const double fm = f(xp);
    xp(k) = x(k);
    const double fd = (fp - fm) / (2.0 * step);
    const double scale = std::max({std::abs(fd), std::abs(g(k)), floor});
    worst = std::max(worst, std::abs(fd - g(k)) / scale);
  }
  std::printf("gradient check: %ld entries, max relative error %.3e\n", static_cast<long>(x.size()),
              worst);
  return worst;
}

}  // namespace testing_support
}  // namespace skyobs::error_model
