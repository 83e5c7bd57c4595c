// SPDX-License-Identifier: MIT
// The thesis-sized model (f: 700-100-100-10, g: 10-10) trained with early stopping on
// synthetic graphs: held-out calibration against the issue 13 targets. ~20 s: label slow.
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

TEST(ThesisArchitectureTest, EarlyStoppedModelIsCalibratedOnHeldOutGraphs) {
  const SyntheticGraphConfig cfg;
  const auto train = samples_of(make_synthetic_dataset(cfg, 100, 11));
  const auto validation = samples_of(make_synthetic_dataset(cfg, 25, 12));
  const auto test = samples_of(make_synthetic_dataset(cfg, 40, 13));
  ErrorModel model{ErrorModelConfig{}};
  TrainerConfig tc;
  tc.batch_size = 10;
  tc.epochs = 15;
  tc.seed = 3;
  const TrainingSummary s = Trainer(tc).train(train, &model, validation);
  ASSERT_TRUE(s.converged) << s.message;
  const double test_loss = Trainer::mean_loss(model, test);
  std::printf("thesis-sized: baseline %.4f, initial %.4f, best epoch %d, held out %.4f\n",
              s.baseline_loss, s.initial_loss, s.best_epoch, test_loss);
  EXPECT_LT(test_loss, s.baseline_loss - 0.1);
  CalibrationTable t(ErrorDistribution::kMaxwell);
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
