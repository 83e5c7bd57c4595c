// SPDX-License-Identifier: MIT
// Held out by mission area: merging calibration tables of different laws, the
// target test, the run split and leave-one-area-out cross-validation on synthetic graphs.
#include "skyobs/error_model/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skyobs/error_model/synthetic_graphs.hpp"

namespace skyobs::error_model {
namespace {

// A symmetric 3 x 3 matrix of the three pairs' values.
Eigen::MatrixXd three_by_three(double e01, double e02, double e12) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(3, 3);
  m(0, 1) = m(1, 0) = e01;
  m(0, 2) = m(2, 0) = e02;
  m(1, 2) = m(2, 1) = e12;
  return m;
}

TEST(CalibrationMergeTest, ExpectedIsThePairWeightedMeanOfTheLaws) {
  const Eigen::MatrixXd sigma = three_by_three(1.0, 1.0, 1.0);
  CalibrationTable maxwell(ErrorDistribution::kMaxwell);
  maxwell.add(three_by_three(0.5, 2.5, 3.5), sigma);  // 3 pairs
  CalibrationTable t(ErrorDistribution::kStudentT, 4.0);
  t.add(three_by_three(0.5, 0.5, 0.5), sigma);  // 3 pairs
  t.add(three_by_three(1.5, 1.5, 1.5), sigma);  // 3 more
  const auto single = maxwell.rows();
  CalibrationTable merged = maxwell;
  merged.merge(t);
  ASSERT_EQ(merged.num_pairs(), 9);
  const auto rows = merged.rows();
  for (int k = 1; k <= CalibrationTable::kMaxK; ++k) {
    const double want = (3.0 * expected_fraction_within(ErrorDistribution::kMaxwell, k) +
                         6.0 * expected_fraction_within(ErrorDistribution::kStudentT, k, 4.0)) /
                        9.0;
    EXPECT_NEAR(rows[static_cast<size_t>(k - 1)].expected, want, 1e-15) << k;
    // The single-law table keeps its law's value exactly.
    EXPECT_EQ(single[static_cast<size_t>(k - 1)].expected,
              expected_fraction_within(ErrorDistribution::kMaxwell, k));
  }
  EXPECT_DOUBLE_EQ(rows[0].realized, 4.0 / 9.0);  // 0.5 once + three 0.5
  EXPECT_DOUBLE_EQ(rows[1].realized, 7.0 / 9.0);  // + three 1.5
  EXPECT_DOUBLE_EQ(rows[2].realized, 8.0 / 9.0);  // + 2.5
  EXPECT_DOUBLE_EQ(rows[3].realized, 1.0);
  // Merging a table of the same law adds to its component: the value stays that law's.
  CalibrationTable twice = maxwell;
  twice.merge(maxwell);
  EXPECT_EQ(twice.rows()[0].expected, single[0].expected);
  EXPECT_EQ(twice.num_pairs(), 6);
}

TEST(CalibrationTargetTest, OneAndTwoSigmaWithinToleranceThreeSigmaAtLeastTheRatio) {
  const CalibrationTarget target;
  const double e1 = expected_fraction_within(ErrorDistribution::kMaxwell, 1);
  // 100 pairs (one 2 x 2 graph each) of sigma 1: below1 of them within 1 sigma, below2
  // within 2, below3 within 3.
  auto table_with = [](int below1, int below2, int below3) {
    CalibrationTable t(ErrorDistribution::kMaxwell);
    for (int q = 0; q < 100; ++q) {
      const double v = q < below1 ? 0.5 : q < below2 ? 1.5 : q < below3 ? 2.5 : 10.0;
      Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2, 2);
      m(0, 1) = m(1, 0) = v;
      t.add(m, Eigen::MatrixXd::Constant(2, 2, 1.0));
    }
    return t;
  };
  EXPECT_TRUE(target.met_by(table_with(20, 74, 97)));   // Maxwell: 0.199 0.739 0.971
  EXPECT_TRUE(target.met_by(table_with(24, 69, 96)));   // 0.96 >= 0.98 * 0.971 = 0.9514
  EXPECT_FALSE(target.met_by(table_with(26, 74, 97)));  // 1 sigma off by 0.061
  EXPECT_FALSE(target.met_by(table_with(20, 80, 97)));  // 2 sigma off by 0.061
  EXPECT_FALSE(target.met_by(table_with(20, 74, 95)));  // 0.95 < 0.9514
  EXPECT_FALSE(target.met_by(CalibrationTable(ErrorDistribution::kMaxwell)));  // no pair
  EXPECT_GT(e1, 0.19);
}

std::vector<NamedSample> named_graphs(const std::string& mission, int count, std::uint64_t seed) {
  SyntheticGraphConfig config;
  config.min_keyframes = 10;
  config.max_keyframes = 16;
  std::vector<NamedSample> out;
  int k = 0;
  for (const SyntheticGraph& g : make_synthetic_dataset(config, count, seed)) {
    out.push_back({mission + "_run" + std::to_string(k++) + "_snapshot_000", mission, g.sample});
  }
  return out;
}

TEST(SplitTest, SelectsMissionsAndSplitsWholeRuns) {
  std::vector<NamedSample> data = named_graphs("a", 4, 1);
  for (NamedSample& s : named_graphs("b", 2, 2)) data.push_back(s);
  // Two snapshots of one run of "b" go to the same side.
  data.push_back({"b_run1_snapshot_001", "b", data.back().sample});
  EXPECT_EQ(missions_of(data), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(select_mission(data, "a", true).size(), 4u);
  EXPECT_EQ(select_mission(data, "a", false).size(), 3u);
  EXPECT_EQ(select_mission(data, "", true).size(), 7u);
  EXPECT_THROW(select_mission(data, "zz", true), std::invalid_argument);
  EXPECT_EQ(run_of("b_run1_snapshot_001"), "b_run1");
  EXPECT_EQ(run_of("plain"), "plain");
  std::vector<GraphSample> train, validation;
  split_by_run(data, 0.5, &train, &validation);  // 6 runs: every second aside
  EXPECT_EQ(train.size() + validation.size(), 7u);
  EXPECT_EQ(validation.size(), 4u);  // runs a1, a3, b1 (two snapshots)
  std::vector<GraphSample> t2, v2;
  EXPECT_THROW(split_by_run(select_mission(data, "a", true), 1.0, &t2, &v2), std::invalid_argument);
}

TEST(CrossValidationTest, EachAreaIsScoredByTheModelThatNeverSawIt) {
  std::vector<NamedSample> data = named_graphs("a", 6, 11);
  for (NamedSample& s : named_graphs("b", 6, 12)) data.push_back(s);
  for (NamedSample& s : named_graphs("c", 5, 13)) data.push_back(s);
  CrossValidationOptions options;
  options.model.f_hidden = {8};
  options.model.distribution = ErrorDistribution::kStudentT;
  options.trainer.epochs = 3;
  options.trainer.batch_size = 4;
  options.validation_fraction = 0.25;
  std::vector<std::string> seen;
  const CrossValidation cv = cross_validate_by_area(
      data, options, [&seen](const HeldOutArea& a) { seen.push_back(a.mission); });
  ASSERT_EQ(cv.areas.size(), 3u);
  EXPECT_EQ(seen, (std::vector<std::string>{"a", "b", "c"}));
  long long pairs = 0;
  for (const HeldOutArea& area : cv.areas) {
    // The same model as training directly without the area.
    std::vector<GraphSample> train, validation;
    split_by_run(select_mission(data, area.mission, false), 0.25, &train, &validation);
    ErrorModel direct(options.model);
    Trainer(options.trainer).train(train, &direct, validation);
    EXPECT_EQ(direct.parameters(), area.trained.model.parameters()) << area.mission;
    EXPECT_EQ(direct.config().dof, area.trained.model.config().dof) << area.mission;
    EXPECT_EQ(area.trained.training_graphs, static_cast<long long>(train.size()));
    EXPECT_EQ(area.trained.validation_graphs, static_cast<long long>(validation.size()));
    // Scored on its own area's graphs only, by its own (refitted) law.
    CalibrationTable own(ErrorDistribution::kStudentT, area.trained.model.config().dof);
    for (const NamedSample& s : select_mission(data, area.mission, true)) own.add(direct, s.sample);
    EXPECT_EQ(area.score.model().num_pairs(), own.num_pairs());
    for (size_t k = 0; k < own.rows().size(); ++k) {
      EXPECT_EQ(area.score.model().rows()[k].realized, own.rows()[k].realized);
      EXPECT_EQ(area.score.model().rows()[k].expected, own.rows()[k].expected);
    }
    // Run by run: one per graph here, their pairs the area's.
    long long run_pairs = 0;
    for (const HeldOutRun& r : area.runs) run_pairs += r.table.num_pairs();
    EXPECT_EQ(area.runs.size(), select_mission(data, area.mission, true).size());
    EXPECT_EQ(run_pairs, own.num_pairs());
    const std::vector<double> se = area.realized_standard_error();
    ASSERT_EQ(se.size(), 6u);
    // sd / sqrt(n) of the runs' fractions within 2 sigma, computed here directly.
    double mean = 0.0, var = 0.0;
    for (const HeldOutRun& r : area.runs) mean += r.table.rows()[1].realized / area.runs.size();
    for (const HeldOutRun& r : area.runs) {
      var += std::pow(r.table.rows()[1].realized - mean, 2) / (area.runs.size() - 1.0);
    }
    EXPECT_NEAR(se[1], std::sqrt(var / area.runs.size()), 1e-12);
    EXPECT_GT(se[1], 0.0);
    EXPECT_FALSE(area.score.has_baseline());
    EXPECT_TRUE(std::isfinite(area.score.mean_nll()));
    pairs += own.num_pairs();
  }
  EXPECT_EQ(cv.pooled.model().num_pairs(), pairs);
  EXPECT_EQ(cv.pooled.graphs(), 17);
  // Over all 17 runs: smaller than any area's, which has a third of them.
  const std::vector<double> pooled_se = cv.realized_standard_error();
  EXPECT_GT(pooled_se[1], 0.0);
  EXPECT_LT(pooled_se[1], std::max({cv.areas[0].realized_standard_error()[1],
                                    cv.areas[1].realized_standard_error()[1],
                                    cv.areas[2].realized_standard_error()[1]}));
  // Deterministic.
  const CrossValidation again = cross_validate_by_area(data, options);
  EXPECT_EQ(again.pooled.model().rows()[1].realized, cv.pooled.model().rows()[1].realized);
  EXPECT_EQ(again.pooled.mean_nll(), cv.pooled.mean_nll());
  // One mission: nothing to hold out against.
  EXPECT_THROW(cross_validate_by_area(select_mission(data, "a", true), options),
               std::invalid_argument);
}

TEST(ScoreboardTest, BaselineCountsOnlyWhenEveryGraphCarriesIt) {
  std::vector<NamedSample> data = named_graphs("a", 2, 21);
  Scoreboard board(ErrorDistribution::kMaxwell, 0.0);
  GraphSample with = data[0].sample;
  const int n = with.num_keyframes();
  with.baseline_sigma = Eigen::MatrixXd::Constant(n, n, 0.01);
  board.add(with, relative_errors(with), Eigen::MatrixXd::Constant(n, n, 1.0));
  EXPECT_TRUE(board.has_baseline());
  EXPECT_TRUE(std::isfinite(board.baseline_mean_nll()));
  const GraphSample& without = data[1].sample;
  const int m = without.num_keyframes();
  board.add(without, relative_errors(without), Eigen::MatrixXd::Constant(m, m, 1.0));
  EXPECT_FALSE(board.has_baseline());
  EXPECT_EQ(board.graphs_with_baseline(), 1);
  EXPECT_TRUE(std::isnan(board.baseline_mean_nll()));
  EXPECT_EQ(board.model().num_pairs(), n * (n - 1) / 2 + m * (m - 1) / 2);
}

// Three areas of small graphs, with small models trained briefly: what the law tests share.
struct OutOfAreaFixture : ::testing::Test {
  void SetUp() override {
    data = named_graphs("a", 5, 31);
    for (NamedSample& s : named_graphs("b", 5, 32)) data.push_back(s);
    for (NamedSample& s : named_graphs("c", 4, 33)) data.push_back(s);
    options.model.f_hidden = {8};
    options.model.distribution = ErrorDistribution::kStudentT;
    options.trainer.epochs = 3;
    options.trainer.batch_size = 4;
    options.validation_fraction = 0.25;
  }
  std::vector<NamedSample> data;
  CrossValidationOptions options;
};

TEST_F(OutOfAreaFixture, LawIsFittedOnEachAreaPredictedByAModelThatNeverSawIt) {
  const OutOfAreaLaw law = fit_law_out_of_area(data, options);
  EXPECT_EQ(law.areas, (std::vector<std::string>{"a", "b", "c"}));
  // By hand: each area's pairs under train_model without it, one fit over all of them.
  PairErrors pairs;
  for (const char* area : {"a", "b", "c"}) {
    const TrainedModel inner = train_model(select_mission(data, area, false), options);
    EXPECT_TRUE(inner.out_of_area.areas.empty());  // one level of nesting only
    for (const NamedSample& s : select_mission(data, area, true)) pairs.add(inner.model, s.sample);
  }
  const StudentTLawFit want = fit_student_t_law(pairs);
  ASSERT_EQ(options.trainer.law_fit, TrainerConfig::LawFit::kMaximumLikelihood);
  EXPECT_EQ(law.law.pairs, static_cast<long long>(pairs.size()));
  EXPECT_EQ(law.law.dof, want.dof);
  EXPECT_EQ(law.law.scale, want.scale);
  EXPECT_GT(law.law.dof, 0.0);
  // The calibration fit, when asked for (the inner models' own fits too).
  CrossValidationOptions by_calibration = options;
  by_calibration.trainer.law_fit = TrainerConfig::LawFit::kCalibration;
  PairErrors calibrated_pairs;
  for (const char* area : {"a", "b", "c"}) {
    const TrainedModel inner = train_model(select_mission(data, area, false), by_calibration);
    for (const NamedSample& s : select_mission(data, area, true)) {
      calibrated_pairs.add(inner.model, s.sample);
    }
  }
  const StudentTLawFit calibrated = fit_law_out_of_area(data, by_calibration).law;
  EXPECT_EQ(calibrated.calibration_sse,
            fit_student_t_law_to_calibration(calibrated_pairs).calibration_sse);
  EXPECT_EQ(calibrated.scale, fit_student_t_law_to_calibration(calibrated_pairs).scale);

  // train_model with the out-of-area source: the validation-fitted model, then that law.
  CrossValidationOptions nested = options;
  nested.law_source = LawSource::kOutOfArea;
  const TrainedModel with = train_model(data, nested);
  const TrainedModel without = train_model(data, options);
  EXPECT_EQ(with.out_of_area.areas, law.areas);
  EXPECT_EQ(with.out_of_area.law.scale, law.law.scale);
  EXPECT_EQ(with.model.config().dof, law.law.dof);
  ErrorModel expected = without.model;
  apply_student_t_law(law.law, &expected);
  EXPECT_EQ(with.model.parameters(), expected.parameters());
  EXPECT_EQ(with.training.law.dof, without.training.law.dof);  // the first fit is kept
  const int bias = without.model.g_output_bias_index();
  EXPECT_NEAR(with.model.parameters()(bias) - without.model.parameters()(bias),
              std::log(law.law.scale), 1e-12);
  // Deterministic.
  EXPECT_EQ(train_model(data, nested).model.parameters(), with.model.parameters());
  // Cross-validation shares the inner models between its folds: the same models as training
  // each fold alone.
  const CrossValidation cv = cross_validate_by_area(data, nested);
  ASSERT_EQ(cv.areas.size(), 3u);
  for (const HeldOutArea& area : cv.areas) {
    const TrainedModel alone = train_model(select_mission(data, area.mission, false), nested);
    EXPECT_EQ(area.trained.model.parameters(), alone.model.parameters()) << area.mission;
    EXPECT_EQ(area.trained.out_of_area.law.dof, alone.out_of_area.law.dof) << area.mission;
    EXPECT_EQ(area.trained.out_of_area.areas.size(), 2u);
  }
  // A shared cache gives the same law as none.
  InnerModelCache cache;
  EXPECT_EQ(fit_law_out_of_area(data, options, &cache).law.scale, law.law.scale);
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_EQ(fit_law_out_of_area(data, options, &cache).law.scale, law.law.scale);
  EXPECT_EQ(cache.size(), 3u);  // reused, not trained again
}

TEST_F(OutOfAreaFixture, NeedsTwoAreasAndTheStudentTLaw) {
  EXPECT_THROW(fit_law_out_of_area(select_mission(data, "a", true), options),
               std::invalid_argument);
  CrossValidationOptions maxwell = options;
  maxwell.model.distribution = ErrorDistribution::kMaxwell;
  EXPECT_THROW(fit_law_out_of_area(data, maxwell), std::invalid_argument);
  maxwell.law_source = LawSource::kOutOfArea;
  EXPECT_THROW(train_model(data, maxwell), std::invalid_argument);
  EXPECT_EQ(law_source_from_string("out_of_area"), LawSource::kOutOfArea);
  EXPECT_EQ(to_string(LawSource::kValidation), "validation");
  EXPECT_THROW(law_source_from_string("areas"), std::invalid_argument);
  ErrorModel model(options.model);
  StudentTLawFit bad;
  bad.dof = 4.0;
  bad.scale = 0.0;
  EXPECT_THROW(apply_student_t_law(bad, &model), std::invalid_argument);
  PairErrors mismatched;
  mismatched.e = {1.0, 2.0};
  mismatched.sigma = {1.0};
  EXPECT_THROW(fit_student_t_law(mismatched), std::invalid_argument);
  EXPECT_THROW(fit_student_t_law(PairErrors{}), std::invalid_argument);
}

// kAuto: out of area where that can be done, else the validation runs, with the reason.
TEST_F(OutOfAreaFixture, AutoLawSourceFallsBackToValidationWithAReason) {
  CrossValidationOptions automatic = options;
  automatic.law_source = LawSource::kAuto;
  std::string why = "stale";
  EXPECT_EQ(resolve_law_source(data, automatic, &why), LawSource::kOutOfArea);
  EXPECT_EQ(why, "");
  const std::vector<NamedSample> only_a = select_mission(data, "a", true);
  EXPECT_EQ(resolve_law_source(only_a, automatic, &why), LawSource::kValidation);
  EXPECT_NE(why.find("1 area"), std::string::npos) << why;
  CrossValidationOptions maxwell = automatic;
  maxwell.model.distribution = ErrorDistribution::kMaxwell;
  EXPECT_EQ(resolve_law_source(data, maxwell, &why), LawSource::kValidation);
  EXPECT_NE(why.find("maxwell"), std::string::npos) << why;
  // Explicit sources are kept as they are (kOutOfArea's checks are train_model's).
  EXPECT_EQ(resolve_law_source(only_a, options, &why), LawSource::kValidation);
  maxwell.law_source = LawSource::kOutOfArea;
  EXPECT_EQ(resolve_law_source(only_a, maxwell, nullptr), LawSource::kOutOfArea);
  EXPECT_EQ(to_string(LawSource::kAuto), "auto");
  EXPECT_EQ(law_source_from_string("auto"), LawSource::kAuto);
  // Trained on one area, kAuto is the validation source and says why.
  const TrainedModel alone = train_model(only_a, automatic);
  EXPECT_EQ(alone.law_source, LawSource::kValidation);
  EXPECT_TRUE(alone.out_of_area.areas.empty());
  EXPECT_NE(alone.law_source_note.find("1 area"), std::string::npos);
  EXPECT_EQ(alone.model.parameters(), train_model(only_a, options).model.parameters());
}

}  // namespace
}  // namespace skyobs::error_model
