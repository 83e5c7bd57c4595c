// SPDX-License-Identifier: MIT
#include "skyobs/planner/spsa.hpp"

#include <gtest/gtest.h>

namespace skyobs::planner {
namespace {

// f(x) = -sum_i w_i (x_i - x*_i)^2 over the box [0, 1]^p: concave, maximum at x*
// clamped into the box.
struct Quadratic {
  Eigen::VectorXd w, x_star;
  double operator()(const Eigen::VectorXd& x) const {
    return -(w.array() * (x - x_star).array().square()).sum();
  }
};

void project_to_unit_box(Eigen::VectorXd* x) {
  *x = x->cwiseMax(0.0).cwiseMin(1.0);
}

SpsaOptions options(int p) {
  SpsaOptions o;
  o.c = Eigen::VectorXd::Constant(p, 0.05);
  return o;
}

TEST(SpsaTest, FindsTheMaximumOfAConcaveFunction) {
  const int p = 6;
  Quadratic f;
  f.w = Eigen::VectorXd::LinSpaced(p, 1.0, 4.0);
  f.x_star = Eigen::VectorXd::LinSpaced(p, 0.2, 0.8);
  Rng rng(3);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(p);
  const SpsaSummary s = maximize_spsa(f, project_to_unit_box, x0, f(x0), options(p), &rng);
  EXPECT_GT(s.a, 0.0);
  EXPECT_EQ(s.evaluations, 2 * 4 + 2 * 400 + 1);
  EXPECT_LT((s.x - f.x_star).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_GT(s.value, -1e-2);
  EXPECT_DOUBLE_EQ(s.value, f(s.x));
}

TEST(SpsaTest, StopsOnTheBoundWhenTheMaximumIsOutside) {
  const int p = 6;
  Quadratic f;
  f.w = Eigen::VectorXd::Ones(p);
  f.x_star = Eigen::VectorXd::Constant(p, 1.5);
  Rng rng(5);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(p, 0.5);
  const SpsaSummary s = maximize_spsa(f, project_to_unit_box, x0, f(x0), options(p), &rng);
  EXPECT_LT((s.x - Eigen::VectorXd::Ones(p)).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_TRUE((s.x.array() <= 1.0).all());
}

TEST(SpsaTest, NeverReturnsWorseThanTheStartAndIsDeterministic) {
  const int p = 4;
  // A ridge with a narrow peak at x0: every step away loses.
  auto f = [](const Eigen::VectorXd& x) { return -(x.array() - 0.5).abs().sum(); };
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(p, 0.5);
  Rng a(9), b(9);
  const SpsaSummary s1 = maximize_spsa(f, project_to_unit_box, x0, f(x0), options(p), &a);
  const SpsaSummary s2 = maximize_spsa(f, project_to_unit_box, x0, f(x0), options(p), &b);
  EXPECT_GE(s1.value, f(x0));
  EXPECT_TRUE(s1.x == s2.x);
  EXPECT_EQ(s1.value, s2.value);
}

TEST(SpsaTest, FlatObjectiveLeavesTheStartAndBadOptionsThrow) {
  auto flat = [](const Eigen::VectorXd&) { return 1.0; };
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(3, 0.3);
  Rng rng(1);
  const SpsaSummary s = maximize_spsa(flat, project_to_unit_box, x0, 1.0, options(3), &rng);
  EXPECT_EQ(s.a, 0.0);
  EXPECT_TRUE(s.x == x0);
  SpsaOptions bad = options(2);  // wrong size
  EXPECT_THROW(maximize_spsa(flat, project_to_unit_box, x0, 1.0, bad, &rng), std::invalid_argument);
  bad = options(3);
  bad.gamma = 0.7;  // must be < alpha
  EXPECT_THROW(maximize_spsa(flat, project_to_unit_box, x0, 1.0, bad, &rng), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::planner
