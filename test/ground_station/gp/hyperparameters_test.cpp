// SPDX-License-Identifier: MIT
#include "skyobs/gp/hyperparameters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace skyobs::gp {
namespace {

TEST(HyperparametersTest, LogRoundTrip) {
  Hyperparameters h;
  h.length_scales << 1.0, 2.0, 148.0, 7.5;
  h.sigma_f = 0.3;
  h.sigma_n = 1e-4;
  const LogHyperparameters v = h.to_log();
  EXPECT_NEAR(v[2], std::log(148.0), 1e-15);
  EXPECT_NEAR(v[4], std::log(0.3), 1e-15);
  const Hyperparameters back = Hyperparameters::from_log(v);
  EXPECT_NEAR(back.length_scales[3], 7.5, 1e-14);
  EXPECT_NEAR(back.sigma_n, 1e-4, 1e-19);
  h.sigma_f = 0.0;
  EXPECT_THROW(h.to_log(), std::invalid_argument);
}

TEST(HyperparameterBoundsTest, ThesisBoundsAndClamp) {
  // Thesis 1.4.1.3: l in [1, e^5], sigma_f and sigma_n in [e^-10, e^10], in log space.
  const HyperparameterBounds b;
  for (int i = 0; i < kInputDim; ++i) {
    EXPECT_EQ(b.log_lower[i], 0.0);
    EXPECT_EQ(b.log_upper[i], 5.0);
  }
  for (int i = kInputDim; i < kNumHyperparameters; ++i) {
    EXPECT_EQ(b.log_lower[i], -10.0);
    EXPECT_EQ(b.log_upper[i], 10.0);
  }
  LogHyperparameters v;
  v << -1.0, 2.0, 7.0, 5.0, -12.0, 3.0;
  const LogHyperparameters c = b.clamp(v);
  EXPECT_EQ(c, (LogHyperparameters() << 0.0, 2.0, 5.0, 5.0, -10.0, 3.0).finished());
  HyperparameterBounds bad;
  bad.log_upper[5] = -11.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
