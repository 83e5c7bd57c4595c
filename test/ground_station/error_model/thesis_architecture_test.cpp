// SPDX-License-Identifier: MIT
// The thesis-sized model (f: 700-100-100-10, g: 10-10) trained with early stopping on
// synthetic graphs: held-out calibration against its target (calibration.hpp). ~20 s:
// label slow.
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "skyobs/error_model/calibration.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"
#include "skyobs/error_model/trainer.hpp"

namespace skyobs::error_model {
namespace {

std::vector<GraphSample> samples_of(const std::vector<SyntheticGraph>& graphs) {
  std::vector<GraphSample> out;
  for (const SyntheticGraph& g : graphs) out.push_back(g.sample);
  return out;
}

// Trained with the Student t law and its refit on the validation graphs, as skyobs trains
// on crop data (the synthetic graphs' true law is Maxwell, which the refit can reach). With
// the Maxwell law itself the held-out fraction within 3 sigma sits at 0.94-0.96 over training
// seeds 1-6 against a threshold of 0.951 (the error in the learned sigma fattens the tail),
// with or without the two attitude features; the refit's scale factor corrects it:
// 0.990-1.001 of the expected over seeds 1, 2, 4, 5 and 6. (Seed 3 with this law ends in a
// bad optimum, its held-out loss above the constant baseline's, which the first check below
// would report.)
TEST(ThesisArchitectureTest, EarlyStoppedModelIsCalibratedOnHeldOutGraphs) {
  const SyntheticGraphConfig cfg;
  const auto train = samples_of(make_synthetic_dataset(cfg, 100, 11));
  const auto validation = samples_of(make_synthetic_dataset(cfg, 25, 12));
  const auto test = samples_of(make_synthetic_dataset(cfg, 40, 13));
  ErrorModelConfig mc;  // 700, 100, 100, 10 and 10, 10
  mc.distribution = ErrorDistribution::kStudentT;
  ErrorModel model{mc};
  TrainerConfig tc;
  tc.batch_size = 10;
  tc.epochs = 15;
  tc.seed = 1;
  const TrainingSummary s = Trainer(tc).train(train, &model, validation);
  ASSERT_TRUE(s.converged) << s.message;
  const double test_loss = Trainer::mean_loss(model, test);
  std::printf("thesis-sized: baseline %.4f, initial %.4f, best epoch %d, held out %.4f\n",
              s.baseline_loss, s.initial_loss, s.best_epoch, test_loss);
  EXPECT_LT(test_loss, s.baseline_loss - 0.1);
  CalibrationTable t(model.config().distribution, model.config().dof);
  for (const GraphSample& g : test) t.add(model, g);
  for (const CalibrationRow& r : t.rows()) {
    std::printf("  %d  %.4f  %.4f\n", r.k, r.realized, r.expected);
  }
  const auto rows = t.rows();
  EXPECT_NEAR(rows[0].realized, rows[0].expected, 0.05);
  EXPECT_NEAR(rows[1].realized, rows[1].expected, 0.05);
  EXPECT_GE(rows[2].realized, 0.98 * rows[2].expected);
}

}  // namespace
}  // namespace skyobs::error_model
