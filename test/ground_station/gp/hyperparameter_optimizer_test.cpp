// SPDX-License-Identifier: MIT
#include "skyobs/gp/hyperparameter_optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "test_data.hpp"

namespace skyobs::gp {
namespace {

using testing::flight_samples;

class HyperparameterOptimizerTest : public ::testing::Test {
 protected:
  void SetUp() override { flight_samples(90, 21, &X_, &y_); }
  Inputs X_;
  Eigen::VectorXd y_;
};

TEST_F(HyperparameterOptimizerTest, ImprovesLikelihoodAndStaysInBounds) {
  LogMarginalLikelihood lml(X_, y_);
  const Hyperparameters initial;  // l = 10, sigma_f = 1, sigma_n = 0.1
  const double initial_value = lml.evaluate(initial.to_log());
  OptimizerOptions options;
  options.restarts = 3;
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, initial);
  ASSERT_TRUE(s.is_solution_usable()) << s.brief_report();
  EXPECT_EQ(s.status, OptimizerStatus::kConverged) << s.brief_report();
  EXPECT_GT(s.log_marginal_likelihood, initial_value + 1.0);
  EXPECT_EQ(s.runs.size(), 4u);
  EXPECT_EQ(s.evaluations, lml.evaluations() - 1);
  const LogHyperparameters theta = s.hyperparameters.to_log();
  EXPECT_TRUE((theta.array() >= options.bounds.log_lower.array() - 1e-12).all());
  EXPECT_TRUE((theta.array() <= options.bounds.log_upper.array() + 1e-12).all());
  // The reported value is the likelihood at the reported point.
  EXPECT_NEAR(lml.evaluate(theta), s.log_marginal_likelihood, 1e-9);
  // The noise the data were made with (0.2 m/s) is found within a factor of two.
  EXPECT_GT(s.hyperparameters.sigma_n, 0.1);
  EXPECT_LT(s.hyperparameters.sigma_n, 0.4);
  for (const LocalRun& r : s.runs) EXPECT_LE(r.log_marginal_likelihood, s.log_marginal_likelihood);
}

TEST_F(HyperparameterOptimizerTest, SameSeedSameBitsAndMoreRestartsNeverWorse) {
  OptimizerOptions options;
  options.restarts = 4;
  options.seed = 77;
  LogMarginalLikelihood lml(X_, y_);
  const OptimizerSummary a = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  const OptimizerSummary b = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_EQ(a.hyperparameters.to_log(), b.hyperparameters.to_log());
  EXPECT_EQ(a.log_marginal_likelihood, b.log_marginal_likelihood);
  EXPECT_EQ(a.evaluations, b.evaluations);
  // Restart points are a prefix of the same seeded sequence.
  options.restarts = 1;
  const OptimizerSummary fewer = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_EQ(fewer.runs[1].start, a.runs[1].start);
  EXPECT_GE(a.log_marginal_likelihood, fewer.log_marginal_likelihood);
  options.seed = 78;
  const OptimizerSummary other = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_NE(other.runs[1].start, a.runs[1].start);
}

TEST_F(HyperparameterOptimizerTest, RestartStrategiesPlaceTheirStarts) {
  OptimizerOptions options;
  options.restarts = 6;
  options.seed = 5;
  LogMarginalLikelihood lml(X_, y_);
  options.restart_strategy = RestartStrategy::kBasinHopping;
  options.basin_hopping_step = 0.5;
  const OptimizerSummary basin = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  options.restart_strategy = RestartStrategy::kUniform;
  const OptimizerSummary uniform =
      HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  // Basin hopping: within one step of the best optimum found before the restart.
  for (int run = 1; run <= options.restarts; ++run) {
    int best = 0;
    for (int r = 1; r < run; ++r) {
      if (basin.runs[r].log_marginal_likelihood > basin.runs[best].log_marginal_likelihood)
        best = r;
    }
    const LogHyperparameters step = basin.runs[run].start - basin.runs[best].end;
    EXPECT_LE(step.cwiseAbs().maxCoeff(), 0.5 + 1e-12) << "run " << run;
  }
  // Uniform: spread over the box (sigma_f's range is [-10, 10]).
  double min_sf = 10.0;
  double max_sf = -10.0;
  for (int run = 1; run <= options.restarts; ++run) {
    const LogHyperparameters& s = uniform.runs[run].start;
    EXPECT_TRUE((s.array() >= options.bounds.log_lower.array()).all());
    EXPECT_TRUE((s.array() <= options.bounds.log_upper.array()).all());
    min_sf = std::min(min_sf, s[4]);
    max_sf = std::max(max_sf, s[4]);
  }
  EXPECT_GT(max_sf - min_sf, 4.0);
  // Both find the optimum of this easy problem.
  EXPECT_NEAR(basin.log_marginal_likelihood, uniform.log_marginal_likelihood, 1e-3);
}

TEST_F(HyperparameterOptimizerTest, ReportsNoConvergenceWhenOutOfEvaluations) {
  OptimizerOptions options;
  options.restarts = 0;
  options.max_evaluations_per_run = 2;
  LogMarginalLikelihood lml(X_, y_);
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_EQ(s.status, OptimizerStatus::kNoConvergence);
  EXPECT_TRUE(s.is_solution_usable());
  EXPECT_NE(s.message.find("MAXEVAL_REACHED"), std::string::npos) << s.message;
  EXPECT_NE(s.brief_report().find("NO_CONVERGENCE"), std::string::npos);
}

TEST_F(HyperparameterOptimizerTest, StopsWhereTheProjectedGradientVanishes) {
  OptimizerOptions options;
  options.restarts = 0;
  options.projected_gradient_tolerance = 1e6;  // any point is stationary enough
  LogMarginalLikelihood lml(X_, y_);
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_EQ(s.status, OptimizerStatus::kConverged) << s.brief_report();
  EXPECT_EQ(s.evaluations, 1);
  EXPECT_EQ(s.runs[0].nlopt_message, "GTOL_REACHED");
  // Without the test, the same run goes on to a tolerance on -L or on theta.
  options.projected_gradient_tolerance = 0.0;
  const OptimizerSummary full = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_GT(full.evaluations, 5);
  EXPECT_NE(full.runs[0].nlopt_message, "GTOL_REACHED");
}

TEST_F(HyperparameterOptimizerTest, WarmStartOutsideBoundsIsClamped) {
  OptimizerOptions options;
  options.restarts = 0;
  Hyperparameters initial;
  initial.length_scales << 1000.0, 0.01, 10.0, 10.0;
  LogMarginalLikelihood lml(X_, y_);
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, initial);
  EXPECT_EQ(s.runs[0].start[0], 5.0);
  EXPECT_EQ(s.runs[0].start[1], 0.0);
  EXPECT_TRUE(s.is_solution_usable());
}

// The online preset on the mapper's situation: the warm start is the optimum without the
// last 10 s of samples (3 UAVs at 1 Hz). It must land within 0.01 of the tight fit from
// the same start, in fewer evaluations.
TEST(HyperparameterOptimizerOnlineTest, WarmStartRunStaysWithinHundredthOfTightFit) {
  const OptimizerOptions online = OptimizerOptions::online();
  EXPECT_EQ(online.restarts, 1);
  EXPECT_GT(online.absolute_function_tolerance, 0.0);
  int online_evaluations = 0;
  int tight_evaluations = 0;
  for (const unsigned seed : {31u, 32u, 33u}) {
    Inputs X;
    Eigen::VectorXd y;
    flight_samples(180, seed, &X, &y, 0.25);
    const int previous_n = 180 - 30;
    OptimizerOptions offline;
    offline.restarts = 4;
    LogMarginalLikelihood previous(X.topRows(previous_n), y.head(previous_n));
    const Hyperparameters warm =
        HyperparameterOptimizer(offline).optimize(previous, Hyperparameters{}).hyperparameters;

    OptimizerOptions tight;
    tight.restarts = 0;
    OptimizerOptions fast = online;
    fast.restarts = 0;
    LogMarginalLikelihood lml(X, y);
    const OptimizerSummary t = HyperparameterOptimizer(tight).optimize(lml, warm);
    const OptimizerSummary f = HyperparameterOptimizer(fast).optimize(lml, warm);
    ASSERT_EQ(f.status, OptimizerStatus::kConverged) << f.brief_report();
    EXPECT_LE(f.log_marginal_likelihood, t.log_marginal_likelihood + 1e-6) << "seed " << seed;
    EXPECT_GT(f.log_marginal_likelihood, t.log_marginal_likelihood - 0.01) << "seed " << seed;
    online_evaluations += f.evaluations;
    tight_evaluations += t.evaluations;
  }
  EXPECT_LT(online_evaluations, tight_evaluations);
}

TEST(HyperparameterOptimizerOnlineTest, AbsoluteFunctionToleranceStopsARun) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(90, 21, &X, &y);
  OptimizerOptions options;
  options.restarts = 0;
  options.projected_gradient_tolerance = 0.0;
  options.relative_function_tolerance = 0.0;
  options.relative_parameter_tolerance = 0.0;
  options.absolute_function_tolerance = 1e-3;
  LogMarginalLikelihood lml(X, y);
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_EQ(s.runs[0].nlopt_message, "FTOL_REACHED") << s.brief_report();
  EXPECT_LT(s.evaluations, options.max_evaluations_per_run);
}

// Coarse-to-fine restarts (OptimizerOptions::restart_subsample_stride). The warm start sits
// on a plateau: length scales of 1 m between samples 15 m apart make K diagonal, whose
// likelihood does not depend on them, so the warm-start run stays there and only a restart
// (uniform in the box) finds the wind. Screened on every second sample, the restarts must
// find as good a fit as on all the samples, in fewer evaluations on all the samples.
TEST(HyperparameterOptimizerScreeningTest, ScreenedRestartsEscapeAPlateauLikeFullRestarts) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(240, 41, &X, &y, 0.25);
  Hyperparameters plateau;
  plateau.length_scales = Input::Constant(1.0);
  plateau.sigma_f = 1.0;
  plateau.sigma_n = 0.1;
  for (const std::uint64_t seed : {3u, 4u, 5u}) {
    OptimizerOptions full;
    full.restarts = 3;
    full.seed = seed;
    full.restart_strategy = RestartStrategy::kUniform;
    OptimizerOptions screened = full;
    screened.restart_subsample_stride = 2;
    screened.restart_subsample_min_samples = 200;
    LogMarginalLikelihood lml(X, y);
    const OptimizerSummary f = HyperparameterOptimizer(full).optimize(lml, plateau);
    const OptimizerSummary s = HyperparameterOptimizer(screened).optimize(lml, plateau);
    ASSERT_TRUE(s.is_solution_usable()) << s.brief_report();
    EXPECT_EQ(f.subsample_evaluations, 0);
    EXPECT_GT(s.subsample_evaluations, 0);
    // The warm-start run is the same in both and stays on the plateau.
    EXPECT_EQ(s.runs[0].log_marginal_likelihood, f.runs[0].log_marginal_likelihood);
    EXPECT_GT(f.log_marginal_likelihood, f.runs[0].log_marginal_likelihood + 20.0)
        << "seed " << seed;
    EXPECT_GT(s.log_marginal_likelihood, f.log_marginal_likelihood - 0.1) << "seed " << seed;
    EXPECT_NE(s.best_run, 0) << "seed " << seed;
    EXPECT_LT(s.evaluations, f.evaluations) << "seed " << seed;
    // The reported value is the likelihood at the reported point, on all the samples.
    EXPECT_NEAR(lml.evaluate(s.hyperparameters.to_log()), s.log_marginal_likelihood, 1e-9);
    for (const LocalRun& r : s.runs) {
      const bool screened_out = r.nlopt_message.rfind("SCREENED_OUT", 0) == 0;
      if (screened_out) {
        EXPECT_EQ(r.evaluations, 0);
        EXPECT_EQ(r.log_marginal_likelihood, -HUGE_VAL);
      }
      EXPECT_LE(r.log_marginal_likelihood, s.log_marginal_likelihood);
    }
  }
}

// A restart that ends in the warm start's basin is screened out: the online step on the
// mapper's situation costs the warm-start run plus subsample evaluations only, and the
// result is the warm-start run's, bit for bit, and the same bits on every call.
TEST(HyperparameterOptimizerScreeningTest, RestartInTheSameBasinIsScreenedOut) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(240, 42, &X, &y, 0.25);
  LogMarginalLikelihood previous(X.topRows(210), y.head(210));
  OptimizerOptions offline;
  offline.restarts = 4;
  const Hyperparameters warm =
      HyperparameterOptimizer(offline).optimize(previous, Hyperparameters{}).hyperparameters;
  OptimizerOptions online = OptimizerOptions::online();
  online.restart_subsample_min_samples = 200;
  OptimizerOptions warm_only = online;
  warm_only.restarts = 0;
  LogMarginalLikelihood lml(X, y);
  const OptimizerSummary a = HyperparameterOptimizer(online).optimize(lml, warm);
  const OptimizerSummary b = HyperparameterOptimizer(online).optimize(lml, warm);
  const OptimizerSummary w = HyperparameterOptimizer(warm_only).optimize(lml, warm);
  ASSERT_EQ(a.runs.size(), 2u);
  EXPECT_EQ(a.runs[1].nlopt_message.rfind("SCREENED_OUT", 0), 0u) << a.runs[1].nlopt_message;
  EXPECT_EQ(a.evaluations, w.evaluations);
  EXPECT_GT(a.subsample_evaluations, 0);
  EXPECT_EQ(a.hyperparameters.to_log(), w.hyperparameters.to_log());
  EXPECT_EQ(a.hyperparameters.to_log(), b.hyperparameters.to_log());
  EXPECT_EQ(a.subsample_evaluations, b.subsample_evaluations);
  EXPECT_EQ(a.runs[1].end, b.runs[1].end);
}

// Below restart_subsample_min_samples the restarts run on all the samples.
TEST(HyperparameterOptimizerScreeningTest, SmallSetsRestartOnAllSamples) {
  Inputs X;
  Eigen::VectorXd y;
  flight_samples(90, 21, &X, &y);
  OptimizerOptions options = OptimizerOptions::online();
  ASSERT_GT(options.restart_subsample_stride, 1);
  ASSERT_GT(options.restart_subsample_min_samples, 90);
  LogMarginalLikelihood lml(X, y);
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, Hyperparameters{});
  EXPECT_EQ(s.subsample_evaluations, 0);
  EXPECT_GT(s.runs[1].evaluations, 0);
}

TEST(HyperparameterOptimizerOptionsTest, RejectsBadOptions) {
  OptimizerOptions options;
  options.restarts = -1;
  EXPECT_THROW(HyperparameterOptimizer{options}, std::invalid_argument);
  options = OptimizerOptions{};
  options.bounds.log_lower[3] = 6.0;
  EXPECT_THROW(HyperparameterOptimizer{options}, std::invalid_argument);
  options = OptimizerOptions{};
  options.absolute_function_tolerance = -1e-4;
  EXPECT_THROW(HyperparameterOptimizer{options}, std::invalid_argument);
  options = OptimizerOptions{};
  options.restart_subsample_stride = 0;
  EXPECT_THROW(HyperparameterOptimizer{options}, std::invalid_argument);
  options = OptimizerOptions{};
  options.restart_screening_margin = -0.1;
  EXPECT_THROW(HyperparameterOptimizer{options}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::gp
