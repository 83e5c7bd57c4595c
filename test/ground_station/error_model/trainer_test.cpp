// SPDX-License-Identifier: MIT
#include "skyobs/error_model/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "skyobs/error_model/calibration.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"

namespace skyobs::error_model {
namespace {

std::vector<GraphSample> samples_of(const std::vector<SyntheticGraph>& graphs) {
  std::vector<GraphSample> out;
  for (const SyntheticGraph& g : graphs) out.push_back(g.sample);
  return out;
}

ErrorModelConfig compact_config() {
  ErrorModelConfig c;
  c.f_hidden = {32, 16};  // the thesis' 700-100-100-10 is trained by the slow test
  return c;
}

void print_table(const char* name, const CalibrationTable& t) {
  std::printf("%s (%lld pairs):  k  realized  expected\n", name, t.num_pairs());
  for (const CalibrationRow& r : t.rows()) {
    std::printf("  %d  %.4f  %.4f\n", r.k, r.realized, r.expected);
  }
}

TEST(CalibrationTest, TrueSigmaOfTheGeneratorIsCalibrated) {
  // The generator's own sigma* is the law the data follow: its table must match.
  SyntheticGraphConfig cfg;
  const auto graphs = make_synthetic_dataset(cfg, 60, 31);
  CalibrationTable t(ErrorDistribution::kMaxwell);
  for (const SyntheticGraph& g : graphs) t.add(relative_errors(g.sample), g.true_sigma);
  print_table("oracle", t);
  EXPECT_LT(t.max_abs_deviation(), 0.03);
  EXPECT_THROW(t.add(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 3)),
               std::invalid_argument);
}

TEST(TrainerTest, TrainingLowersTheNllAndCalibratesOnHeldOutGraphs) {
  SyntheticGraphConfig cfg;
  const auto train_graphs = make_synthetic_dataset(cfg, 100, 1);
  const auto test_graphs = make_synthetic_dataset(cfg, 40, 2);
  const auto train = samples_of(train_graphs);
  const auto test = samples_of(test_graphs);
  ErrorModel model(compact_config());
  TrainerConfig tc;
  tc.batch_size = 10;
  tc.epochs = 30;
  tc.learning_rate = 3e-3;
  tc.seed = 7;
  const auto start = std::chrono::steady_clock::now();
  const TrainingSummary s = Trainer(tc).train(train, &model);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(s.converged) << s.message;
  std::printf("baseline %.4f, initial %.4f, final %.4f nats/pair; restarts %d; %.3f s/epoch\n",
              s.baseline_loss, s.initial_loss, s.epoch_loss.back(), s.restarts,
              seconds / tc.epochs);
  // The oracle's NLL bounds what any model can reach on average.
  double oracle = 0.0, pairs = 0.0;
  for (const SyntheticGraph& g : test_graphs) {
    const Eigen::MatrixXd e = relative_errors(g.sample);
    for (int k = 0; k < e.rows(); ++k) {
      for (int l = k + 1; l < e.cols(); ++l) {
        oracle += negative_log_likelihood(ErrorDistribution::kMaxwell, e(k, l), g.true_sigma(k, l));
        pairs += 1.0;
      }
    }
  }
  const double test_loss = Trainer::mean_loss(model, test);
  std::printf("held out: model %.4f, oracle %.4f nats/pair\n", test_loss, oracle / pairs);
  EXPECT_LT(s.epoch_loss.back(), s.initial_loss - 0.1);
  EXPECT_LT(s.epoch_loss.back(), s.baseline_loss - 0.1);
  EXPECT_LT(test_loss, oracle / pairs + 0.05);
  CalibrationTable t(ErrorDistribution::kMaxwell);
  for (const GraphSample& g : test) t.add(model, g);
  print_table("held out", t);
  const auto rows = t.rows();
  EXPECT_NEAR(rows[0].realized, rows[0].expected, 0.05);
  EXPECT_NEAR(rows[1].realized, rows[1].expected, 0.05);
  EXPECT_GE(rows[2].realized, 0.98 * rows[2].expected);
  EXPECT_LT(t.max_abs_deviation(), 0.05);
}

TEST(TrainerTest, SameSeedSameBits) {
  SyntheticGraphConfig cfg;
  cfg.min_keyframes = 10;
  cfg.max_keyframes = 15;
  const auto train = samples_of(make_synthetic_dataset(cfg, 12, 3));
  TrainerConfig tc;
  tc.batch_size = 5;
  tc.epochs = 3;
  tc.seed = 11;
  ErrorModel a(compact_config()), b(compact_config()), c(compact_config());
  Trainer(tc).train(train, &a);
  Trainer(tc).train(train, &b);
  tc.seed = 12;
  Trainer(tc).train(train, &c);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
}

// Small graphs with a validation set of their own, and a short, fast descent.
struct ValidationSetUp {
  std::vector<GraphSample> train, validation;
  TrainerConfig trainer;
  explicit ValidationSetUp(int epochs) {
    SyntheticGraphConfig cfg;
    cfg.min_keyframes = 10;
    cfg.max_keyframes = 15;
    train = samples_of(make_synthetic_dataset(cfg, 12, 5));
    validation = samples_of(make_synthetic_dataset(cfg, 6, 6));
    trainer.batch_size = 4;
    trainer.epochs = epochs;
    trainer.learning_rate = 1e-2;
  }
};

TEST(TrainerTest, EarlyStoppingKeepsTheBestValidationEpoch) {
  const ValidationSetUp set_up(/*epochs=*/6);
  const auto& [train, validation, tc] = set_up;
  ErrorModel model(compact_config());
  const TrainingSummary s = Trainer(tc).train(train, &model, validation);
  ASSERT_TRUE(s.converged) << s.message;
  ASSERT_EQ(s.validation_loss.size(), 6u);
  ASSERT_GE(s.best_epoch, 0);
  for (double v : s.validation_loss)
    EXPECT_GE(v, s.validation_loss[static_cast<size_t>(s.best_epoch)]);
  EXPECT_EQ(Trainer::mean_loss(model, validation),
            s.validation_loss[static_cast<size_t>(s.best_epoch)]);
}

TEST(TrainerTest, SeveralInitialisationsKeepTheLowestValidationNll) {
  const ValidationSetUp set_up(/*epochs=*/4);
  const auto& train = set_up.train;
  const auto& validation = set_up.validation;
  TrainerConfig tc = set_up.trainer;
  tc.seed = 3;
  ErrorModel single(compact_config());
  const TrainingSummary one = Trainer(tc).train(train, &single, validation);
  ASSERT_TRUE(one.converged) << one.message;
  ASSERT_EQ(one.initialisation_nll.size(), 1u);
  EXPECT_EQ(one.kept_initialisation, 0);

  tc.initialisations = 4;
  ErrorModel best(compact_config()), again(compact_config());
  const TrainingSummary s = Trainer(tc).train(train, &best, validation);
  ASSERT_TRUE(s.converged) << s.message;
  ASSERT_EQ(s.initialisation_nll.size(), 4u);
  // The first initialisation is the single training, bit for bit.
  EXPECT_EQ(s.initialisation_nll[0], one.initialisation_nll[0]);
  EXPECT_EQ(one.initialisation_nll[0], one.validation_loss[static_cast<size_t>(one.best_epoch)]);
  // The others draw differently ...
  for (size_t k = 1; k < 4; ++k) EXPECT_NE(s.initialisation_nll[k], s.initialisation_nll[0]) << k;
  // ... and the one kept is the lowest, whose model is the one returned (the Maxwell law:
  // no law fit moves it after the selection).
  const auto lowest = std::min_element(s.initialisation_nll.begin(), s.initialisation_nll.end());
  EXPECT_EQ(s.kept_initialisation, static_cast<int>(lowest - s.initialisation_nll.begin()));
  EXPECT_EQ(Trainer::mean_loss(best, validation), *lowest);
  // On these graphs a later initialisation descends to a better optimum than the first.
  EXPECT_NE(s.kept_initialisation, 0);
  EXPECT_LT(Trainer::mean_loss(best, validation), Trainer::mean_loss(single, validation));
  EXPECT_NE(s.message.find("kept initialisation"), std::string::npos) << s.message;
  // Deterministic.
  Trainer(tc).train(train, &again, validation);
  EXPECT_EQ(best.parameters(), again.parameters());
  tc.initialisations = 0;
  EXPECT_THROW(Trainer{tc}, std::invalid_argument);
}

// Graphs whose whole error is scaled by a per-graph chi-square draw (as a run's drift is):
// the law fit on held-aside graphs finds nu and the scale, and the held-out table matches
// the t law's expected fractions where Maxwell's would not.
// The data and settings of the Student t law tests: graphs whose error has a per-graph scale
// drawn from nu = 4.
struct StudentTSpread {
  std::vector<GraphSample> train, validation, test;
  ErrorModelConfig mc;
  TrainerConfig tc;
  StudentTSpread() {
    SyntheticGraphConfig cfg;
    cfg.min_keyframes = 10;
    cfg.max_keyframes = 14;
    cfg.distribution = ErrorDistribution::kStudentT;
    cfg.dof = 4.0;
    // nu is a property of the spread of the per-graph draws: it takes a few hundred graphs.
    train = samples_of(make_synthetic_dataset(cfg, 60, 41));
    validation = samples_of(make_synthetic_dataset(cfg, 300, 42));
    test = samples_of(make_synthetic_dataset(cfg, 300, 43));
    mc = compact_config();
    mc.distribution = ErrorDistribution::kStudentT;
    mc.dof = 20.0;  // a wrong start: the fit must move it
    tc.batch_size = 10;
    tc.epochs = 30;
    tc.learning_rate = 3e-3;
  }
};

TEST(TrainerTest, StudentTLawFitFindsThePerGraphScaleSpread) {
  const StudentTSpread data;
  const auto& [train, validation, test, mc, tc] = data;
  ErrorModel model(mc);
  const TrainingSummary s = Trainer(tc).train(train, &model, validation);
  ASSERT_TRUE(s.converged) << s.message;
  EXPECT_TRUE(s.law_fitted_on_validation);
  CalibrationTable on_validation(ErrorDistribution::kStudentT, model.config().dof);
  for (const GraphSample& g : validation) on_validation.add(model, g);
  print_table("student t, validation", on_validation);
  std::printf("law fit: nu %.3f, scale %.3f over %lld pairs\n", s.law.dof, s.law.scale,
              s.law.pairs);
  EXPECT_EQ(model.config().dof, s.law.dof);
  // 300 graphs carry 300 draws of w: nu is known to ~30 %.
  EXPECT_GE(s.law.dof, 2.5);
  EXPECT_LE(s.law.dof, 7.0);
  CalibrationTable t(ErrorDistribution::kStudentT, model.config().dof);
  CalibrationTable maxwell(ErrorDistribution::kMaxwell);
  for (const GraphSample& g : test) {
    t.add(model, g);
    maxwell.add(relative_errors(g), model.predict(g).sigma);
  }
  print_table("student t, held out", t);
  EXPECT_LT(t.max_abs_deviation(), 0.06);
  EXPECT_GT(maxwell.max_abs_deviation(), t.max_abs_deviation());
  // Deterministic.
  ErrorModel again(mc);
  Trainer(tc).train(train, &again, validation);
  EXPECT_EQ(again.parameters(), model.parameters());
  EXPECT_EQ(again.config().dof, model.config().dof);
}

// The same per-graph scale spread, the law fitted to the fractions within 1-3 sigma instead
// of by maximum likelihood: on the graphs fitted, its table is at least as close as the
// maximum-likelihood law's (it minimises that distance), and it holds on graphs it never saw.
TEST(TrainerTest, StudentTLawFitToCalibration) {
  const StudentTSpread data;
  const auto& [train, validation, test, mc, spread_tc] = data;
  TrainerConfig tc = spread_tc;
  tc.law_fit = TrainerConfig::LawFit::kCalibration;
  ErrorModel model(mc);
  const TrainingSummary s = Trainer(tc).train(train, &model, validation);
  ASSERT_TRUE(s.converged) << s.message;
  EXPECT_EQ(s.law_fit, TrainerConfig::LawFit::kCalibration);
  EXPECT_EQ(model.config().dof, s.law.dof);
  std::printf("calibration fit: nu %.3f, scale %.3f, sse %.2e over %lld pairs\n", s.law.dof,
              s.law.scale, s.law.calibration_sse, s.law.pairs);
  // The descent is the same as with maximum likelihood: refitting that model both ways on
  // the validation graphs compares the two fits on equal terms (the model's sigma already
  // carries the factor found, which the refit finds as ~1).
  const StudentTLawFit by_calibration = fit_student_t_law_to_calibration(model, validation);
  const StudentTLawFit by_likelihood = fit_student_t_law(model, validation);
  std::printf(
      "refit: calibration nu %.3f scale %.3f sse %.2e; likelihood nu %.3f scale %.3f sse %.2e\n",
      by_calibration.dof, by_calibration.scale, by_calibration.calibration_sse, by_likelihood.dof,
      by_likelihood.scale, by_likelihood.calibration_sse);
  EXPECT_LE(by_calibration.calibration_sse, by_likelihood.calibration_sse);
  EXPECT_GE(by_likelihood.mean_log_density, by_calibration.mean_log_density);
  EXPECT_NEAR(by_calibration.scale, 1.0, 0.01);
  // 300 graphs: nu from their spread as the likelihood's (2.5-7 there), the held-out table
  // within 0.06.
  EXPECT_GE(s.law.dof, 2.0);
  EXPECT_LE(s.law.dof, 8.0);
  CalibrationTable t(ErrorDistribution::kStudentT, model.config().dof);
  for (const GraphSample& g : test) t.add(model, g);
  print_table("student t fitted to calibration, held out", t);
  EXPECT_LT(t.max_abs_deviation(), 0.06);
  // Deterministic; and the names round-trip.
  ErrorModel again(mc);
  Trainer(tc).train(train, &again, validation);
  EXPECT_EQ(again.parameters(), model.parameters());
  EXPECT_EQ(law_fit_from_string(to_string(TrainerConfig::LawFit::kCalibration)),
            TrainerConfig::LawFit::kCalibration);
  EXPECT_EQ(law_fit_from_string("mle"), TrainerConfig::LawFit::kMaximumLikelihood);
  EXPECT_THROW(law_fit_from_string("quantile"), std::invalid_argument);
  EXPECT_THROW(fit_student_t_law_to_calibration(model, {}), std::invalid_argument);
}

TEST(TrainerTest, RestartsOnABadInitialisation) {
  SyntheticGraphConfig cfg;
  cfg.min_keyframes = 10;
  cfg.max_keyframes = 12;
  const auto train = samples_of(make_synthetic_dataset(cfg, 6, 4));
  TrainerConfig tc;
  tc.epochs = 1;
  tc.max_restarts = 3;
  tc.max_initial_excess = -100.0;  // no initialisation can be that good: all rejected
  ErrorModel model(compact_config());
  const TrainingSummary s = Trainer(tc).train(train, &model);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.restarts, 4);
  EXPECT_NE(s.message.find("no acceptable initialisation"), std::string::npos);
  tc.max_initial_excess = 2.0;
  const TrainingSummary ok = Trainer(tc).train(train, &model);
  EXPECT_TRUE(ok.converged) << ok.message;
  EXPECT_THROW(Trainer(tc).train({}, &model), std::invalid_argument);
  tc.batch_size = 0;
  EXPECT_THROW(Trainer{tc}, std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::error_model
