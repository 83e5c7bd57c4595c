// SPDX-License-Identifier: MIT
#include "skyobs/gp/information_normalizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/gp/information_metrics.hpp"

namespace skyobs::gp {
namespace {

InformationNormalizer::Options mako() {
  InformationNormalizer::Options o;
  o.max_climb_rate = 2.0;  // [m/s] test value
  return o;
}

Hyperparameters with_length_scales(double lx, double ly, double lz, double lt) {
  Hyperparameters h;
  h.length_scales << lx, ly, lz, lt;
  h.sigma_f = 1.0;
  h.sigma_n = 0.25;
  return h;
}

TEST(InformationNormalizerTest, AnchorsMapToOneAndOneHalf) {
  const InformationNormalizer n(with_length_scales(30, 80, 50, 60), mako());
  EXPECT_DOUBLE_EQ(n.utility(n.v_best()), 1.0);
  EXPECT_DOUBLE_EQ(n.utility(n.v_passable()), 0.5);
  // The best trajectory decorrelates its samples fastest: the smaller v_T.
  EXPECT_LT(n.v_best(), n.v_passable());
  EXPECT_EQ(n.v_best_W(), Eigen::Vector3d(15, 0, 0));
  EXPECT_EQ(n.v_passable_W(), Eigen::Vector3d(0, 15, 0));
  // Clipped to [0, 1].
  EXPECT_EQ(n.utility(n.v_best() - 10.0), 1.0);
  EXPECT_EQ(n.utility(3.0 * n.v_passable()), 0.0);
  EXPECT_THROW(n.utility(std::nan("")), std::invalid_argument);
}

TEST(InformationNormalizerTest, ShortestVerticalMeansMaximumClimb) {
  const InformationNormalizer n(with_length_scales(80, 30, 5, 60), mako());
  EXPECT_NEAR(n.v_best_W().z(), 2.0, 1e-15);
  EXPECT_EQ(n.v_best_W().x(), 0.0);
  EXPECT_NEAR(n.v_best_W().norm(), 15.0, 1e-12);  // horizontal along l_y, the shorter
  EXPECT_EQ(n.v_passable_W(), Eigen::Vector3d(15, 0, 0));
  const InformationNormalizer longest_z(with_length_scales(30, 40, 140, 60), mako());
  EXPECT_NEAR(longest_z.v_passable_W().z(), 2.0, 1e-15);
  EXPECT_GT(longest_z.v_passable_W().y(), 14.0);
}

TEST(InformationNormalizerTest, UtilityOfTrajectoriesOnAModel) {
  const Hyperparameters h = with_length_scales(30, 80, 50, 60);
  const InformationNormalizer n(h, mako());
  GaussianProcess gp(h);
  // The empty model, along the best direction: utility 1.
  Inputs best(20, kInputDim);
  for (int k = 0; k < 20; ++k) best.row(k) << 15.0 * k, 0.0, 0.0, k;
  EXPECT_NEAR(n.utility(t_optimality(gp.conditional_covariance(best), h.sigma_n)), 1.0, 1e-12);
  // Once those places are sampled, flying them again is worth less, and less again after a
  // second pass.
  for (int k = 0; k < 20; ++k) gp.add_sample(best.row(k).transpose(), 0.0);
  const double once = n.utility(t_optimality(gp.conditional_covariance(best), h.sigma_n));
  for (int k = 0; k < 20; ++k) gp.add_sample(best.row(k).transpose(), 0.0);
  const double twice = n.utility(t_optimality(gp.conditional_covariance(best), h.sigma_n));
  EXPECT_LT(once, 0.9);
  EXPECT_LT(twice, once - 0.05);
}

TEST(InformationNormalizerTest, IsotropicLengthScalesStayDefined) {
  const InformationNormalizer n(with_length_scales(40, 40, 40, 60), mako());
  EXPECT_LT(n.v_best(), n.v_passable());
  EXPECT_EQ(n.v_passable_W(), Eigen::Vector3d::Zero());  // stationary anchor
  EXPECT_DOUBLE_EQ(n.utility(n.v_best()), 1.0);
  EXPECT_DOUBLE_EQ(n.utility(n.v_passable()), 0.5);
}

TEST(InformationNormalizerTest, RejectsBadOptions) {
  InformationNormalizer::Options o;  // max_climb_rate unset
  EXPECT_THROW(InformationNormalizer(with_length_scales(1, 2, 3, 4), o), std::invalid_argument);
  o.max_climb_rate = 20.0;  // above the airspeed
  EXPECT_THROW(InformationNormalizer(with_length_scales(1, 2, 3, 4), o), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
