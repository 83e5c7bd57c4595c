// SPDX-License-Identifier: MIT
#include "skyobs/gp/hyperparameters.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::gp {
namespace {

const char* const kNames[kNumHyperparameters] = {"l_x", "l_y", "l_z", "l_t", "sigma_f", "sigma_n"};

}  // namespace

LogHyperparameters Hyperparameters::to_log() const {
  LogHyperparameters v;
  v << length_scales, sigma_f, sigma_n;
  for (int i = 0; i < kNumHyperparameters; ++i) {
    if (!std::isfinite(v[i]) || v[i] <= 0.0) {
      throw std::invalid_argument("gp::Hyperparameters: " + std::string(kNames[i]) + " = " +
                                  std::to_string(v[i]) + ", expected a finite value > 0");
    }
  }
  return v.array().log().matrix();
}

Hyperparameters Hyperparameters::from_log(const LogHyperparameters& log_theta) {
  const LogHyperparameters v = log_theta.array().exp().matrix();
  Hyperparameters h;
  h.length_scales = v.head<kInputDim>();
  h.sigma_f = v[kInputDim];
  h.sigma_n = v[kInputDim + 1];
  return h;
}

void HyperparameterBounds::validate() const {
  for (int i = 0; i < kNumHyperparameters; ++i) {
    if (!std::isfinite(log_lower[i]) || !std::isfinite(log_upper[i]) ||
        log_lower[i] > log_upper[i]) {
      throw std::invalid_argument("gp::HyperparameterBounds: log " + std::string(kNames[i]) +
                                  " in [" + std::to_string(log_lower[i]) + ", " +
                                  std::to_string(log_upper[i]) +
                                  "], expected finite bounds with lower <= upper");
    }
  }
}

LogHyperparameters HyperparameterBounds::clamp(const LogHyperparameters& log_theta) const {
  return log_theta.cwiseMax(log_lower).cwiseMin(log_upper);
}

}  // namespace skyobs::gp
