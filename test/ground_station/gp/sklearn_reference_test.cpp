// SPDX-License-Identifier: MIT
// Values computed once by scikit-learn (ground_station/gp/bench/make_sklearn_reference.py)
// and committed in data/: the likelihood, its gradient, predictions and an optimum.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/gp/hyperparameter_optimizer.hpp"
#include "skyobs/gp/log_marginal_likelihood.hpp"
#include "skyobs/gp/samples_csv.hpp"

namespace skyobs::gp {
namespace {

constexpr double kReference = 1e-8;  // sklearn and skyobs, same formulas, other code

class SklearnReferenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ifstream in(SKYOBS_GP_TEST_DATA_DIR "/sklearn_reference.json");
    ASSERT_TRUE(in) << "missing " SKYOBS_GP_TEST_DATA_DIR "/sklearn_reference.json";
    ref_ = nlohmann::json::parse(in);
    samples_ = read_samples_csv_file(std::string(SKYOBS_GP_TEST_DATA_DIR "/") +
                                     ref_["samples_csv"].get<std::string>());
    const auto& h = ref_["hyperparameters"];
    for (int d = 0; d < kInputDim; ++d) hyper_.length_scales[d] = h["length_scales"][d];
    hyper_.sigma_f = h["sigma_f"];
    hyper_.sigma_n = h["sigma_n"];
  }
  nlohmann::json ref_;
  Samples samples_;
  Hyperparameters hyper_;
};

TEST_F(SklearnReferenceTest, LikelihoodAndGradient) {
  ASSERT_EQ(samples_.y.size(), 24);
  LogMarginalLikelihood lml(samples_.X, samples_.y);
  LogHyperparameters g;
  const double expected = ref_["log_marginal_likelihood"];
  EXPECT_NEAR(lml.evaluate(hyper_.to_log(), &g), expected, kReference * std::abs(expected));
  for (int i = 0; i < kNumHyperparameters; ++i) {
    const double e = ref_["log_marginal_likelihood_gradient"][i];
    EXPECT_NEAR(g[i], e, kReference * std::max(1.0, std::abs(e))) << "component " << i;
  }
}

TEST_F(SklearnReferenceTest, Predictions) {
  GaussianProcess gp(hyper_);
  for (Eigen::Index i = 0; i < samples_.X.rows(); ++i) {
    gp.add_sample(samples_.X.row(i).transpose(), samples_.y[i]);
  }
  const auto& inputs = ref_["test_inputs"];
  ASSERT_EQ(inputs.size(), 4u);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Input x(inputs[i][0], inputs[i][1], inputs[i][2], inputs[i][3]);
    const GaussianProcess::Prediction p = gp.predict(x);
    EXPECT_NEAR(p.mean, ref_["predictive_mean"][i].get<double>(), kReference);
    // sklearn's std includes the WhiteKernel noise, ours is of the latent f.
    const double std_with_noise = std::sqrt(p.variance + hyper_.sigma_n * hyper_.sigma_n);
    EXPECT_NEAR(std_with_noise, ref_["predictive_std_with_noise"][i].get<double>(), kReference);
  }
}

TEST_F(SklearnReferenceTest, OptimumAtLeastAsGoodAsSklearnFromTheSameStart) {
  LogMarginalLikelihood lml(samples_.X, samples_.y);
  OptimizerOptions options;
  options.restarts = 0;
  const OptimizerSummary s = HyperparameterOptimizer(options).optimize(lml, hyper_);
  ASSERT_TRUE(s.is_solution_usable()) << s.brief_report();
  const double sklearn_value = ref_["fitted_log_marginal_likelihood"];
  EXPECT_GE(s.log_marginal_likelihood, sklearn_value - 1e-6) << s.brief_report();
  // And the likelihood at sklearn's optimum is what sklearn says it is.
  LogHyperparameters sklearn_theta;
  for (int i = 0; i < kNumHyperparameters; ++i) {
    sklearn_theta[i] = ref_["fitted_log_hyperparameters"][i];
  }
  EXPECT_NEAR(lml.evaluate(sklearn_theta), sklearn_value, kReference * std::abs(sklearn_value));
}

}  // namespace
}  // namespace skyobs::gp
