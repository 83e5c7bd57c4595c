// SPDX-License-Identifier: MIT
#include "skyobs/error_model/error_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "gradient_check.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"

namespace skyobs::error_model {
namespace {

ErrorModelConfig small_config(ErrorDistribution d) {
  ErrorModelConfig c;
  c.f_hidden = {6, 5};
  c.g_hidden = {4, 4};
  c.distribution = d;
  return c;
}

SyntheticGraph small_graph(std::uint64_t seed) {
  SyntheticGraphConfig c;
  c.min_keyframes = 7;
  c.max_keyframes = 9;
  c.keyframes_per_leg = 4;
  return make_synthetic_graph(c, seed);
}

// Random parameters around the initialisation, biases included, so that no ReLU sits at a
// kink and no derivative is trivially zero.
void perturb(ErrorModel* model, std::uint64_t seed, double scale) {
  NormalSampler rng(seed);
  Eigen::VectorXd theta = model->parameters();
  for (Eigen::Index k = 0; k < theta.size(); ++k) theta(k) += scale * rng();
  model->set_parameters(theta);
}

TEST(ErrorModelTest, SoftplusAndSigmoid) {
  EXPECT_NEAR(softplus(0.0), std::log(2.0), 1e-15);
  EXPECT_EQ(softplus(800.0), 800.0);  // no overflow
  EXPECT_GT(softplus(-800.0), -1e-300);
  EXPECT_NEAR(sigmoid(0.0), 0.5, 1e-15);
  const double h = 1e-6;
  EXPECT_NEAR((softplus(0.3 + h) - softplus(0.3 - h)) / (2 * h), sigmoid(0.3), 1e-9);
}

TEST(ErrorModelTest, FullGradientMatchesCentralDifferences) {
  for (ErrorDistribution d : {ErrorDistribution::kMaxwell, ErrorDistribution::kHalfNormal}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const SyntheticGraph graph = small_graph(seed);
      ErrorModel model(small_config(d));
      model.fit_feature_scaling({graph.sample});
      model.initialize(seed);
      perturb(&model, 100 + seed, 0.3);
      Eigen::VectorXd grad = Eigen::VectorXd::Zero(model.num_parameters());
      model.loss(graph.sample, &grad);
      const auto loss = [&](const Eigen::VectorXd& theta) {
        ErrorModel m = model;
        m.set_parameters(theta);
        return m.loss(graph.sample, nullptr);
      };
      EXPECT_LT(testing_support::max_relative_error(loss, model.parameters(), grad),
                kGradientTolerance)
          << to_string(d) << " seed " << seed;
    }
  }
}

TEST(ErrorModelTest, ThesisSizedGradientMatchesCentralDifferencesOnASubset) {
  const SyntheticGraph graph = small_graph(4);
  ErrorModel model{ErrorModelConfig{}};  // 700, 100, 100, 10 and 10, 10
  model.fit_feature_scaling({graph.sample});
  model.initialize(4);
  perturb(&model, 44, 0.01);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(model.num_parameters());
  model.loss(graph.sample, &grad);
  // 60 parameters spread over f, g and rho.
  NormalSampler rng(45);
  std::vector<Eigen::Index> picked;
  for (int k = 0; k < 50; ++k) {
    picked.push_back(static_cast<Eigen::Index>(rng.uniform() * model.rho_offset()));
  }
  for (int k = 0; k < 10; ++k) {
    picked.push_back(model.num_parameters() - 1 - k);  // rho and the end of g
  }
  Eigen::VectorXd sub(static_cast<Eigen::Index>(picked.size()));
  Eigen::VectorXd sub_grad(sub.size());
  for (size_t k = 0; k < picked.size(); ++k) {
    sub(static_cast<Eigen::Index>(k)) = model.parameters()(picked[k]);
    sub_grad(static_cast<Eigen::Index>(k)) = grad(picked[k]);
  }
  const auto loss = [&](const Eigen::VectorXd& s) {
    ErrorModel m = model;
    Eigen::VectorXd theta = model.parameters();
    for (size_t k = 0; k < picked.size(); ++k) theta(picked[k]) = s(static_cast<Eigen::Index>(k));
    m.set_parameters(theta);
    return m.loss(graph.sample, nullptr);
  };
  EXPECT_LT(testing_support::max_relative_error(loss, sub, sub_grad), kGradientTolerance);
}

TEST(ErrorModelTest, MeanLossGradientIsTheMeanPerPair) {
  const SyntheticGraph a = small_graph(5);
  const SyntheticGraph b = small_graph(6);
  ErrorModel model(small_config(ErrorDistribution::kMaxwell));
  model.fit_feature_scaling({a.sample, b.sample});
  model.initialize(5);
  Eigen::VectorXd ga = Eigen::VectorXd::Zero(model.num_parameters());
  Eigen::VectorXd gb = ga;
  Eigen::VectorXd gm;
  const double la = model.loss(a.sample, &ga);
  const double lb = model.loss(b.sample, &gb);
  const double pairs = ErrorModel::num_pairs(a.sample) + ErrorModel::num_pairs(b.sample);
  const double lm = model.mean_loss({&a.sample, &b.sample}, &gm);
  EXPECT_NEAR(lm, (la + lb) / pairs, 1e-12);
  EXPECT_LT((gm - (ga + gb) / pairs).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ErrorModelTest, PredictionIsSymmetricAboveTheFloors) {
  const SyntheticGraph graph = small_graph(7);
  ErrorModel model(small_config(ErrorDistribution::kMaxwell));
  model.fit_feature_scaling({graph.sample});
  model.initialize(7);
  const ErrorModel::Prediction p = model.predict(graph.sample);
  const int n = graph.sample.num_keyframes();
  ASSERT_EQ(p.sigma.rows(), n);
  EXPECT_EQ((p.sigma - p.sigma.transpose()).cwiseAbs().maxCoeff(), 0.0);
  for (int k = 0; k < n; ++k) {
    for (int l = 0; l < n; ++l) {
      if (k != l) {
        EXPECT_GT(p.sigma(k, l), model.config().sigma_floor);
      }
    }
  }
  ASSERT_EQ(p.conductances.size(), 3u);
  for (const Eigen::VectorXd& a : p.conductances) {
    EXPECT_GT(a.minCoeff(), ErrorModel::kInitialMinConductance);
  }
}

// predict() runs g a chunk of pairs at a time without a cache, loss() all at once: on a graph
// of more pairs than a chunk (2048) they must agree, so the NLL of predict()'s sigma is
// loss() up to rounding.
TEST(ErrorModelTest, ChunkedPredictionAgreesWithTheLossPath) {
  SyntheticGraphConfig c;
  c.min_keyframes = c.max_keyframes = 90;  // 4005 pairs
  c.keyframes_per_leg = 15;
  const SyntheticGraph graph = make_synthetic_graph(c, 3);
  ErrorModel model(small_config(ErrorDistribution::kMaxwell));
  model.fit_feature_scaling({graph.sample});
  model.initialize(3);
  perturb(&model, 4, 0.05);
  const Eigen::MatrixXd sigma = model.predict(graph.sample).sigma;
  const Eigen::MatrixXd e = relative_errors(graph.sample);
  double nll = 0.0;
  for (int k = 0; k < 90; ++k) {
    for (int l = k + 1; l < 90; ++l) {
      nll += negative_log_likelihood(ErrorDistribution::kMaxwell, e(k, l), sigma(k, l));
    }
  }
  const double loss = model.loss(graph.sample, nullptr);
  EXPECT_NEAR(nll, loss, 1e-12 * std::abs(loss));
}

TEST(ErrorModelTest, BadInputsAreClearErrors) {
  SyntheticGraph graph = small_graph(8);
  ErrorModel model(small_config(ErrorDistribution::kMaxwell));
  model.initialize(8);
  GraphSample disconnected = graph.sample;
  disconnected.p_WK_truth.emplace_back(0.0, 0.0, 0.0);
  disconnected.p_WK_estimate.emplace_back(0.0, 0.0, 0.0);
  try {
    model.predict(disconnected);
    FAIL() << "a disconnected sample was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disconnected"), std::string::npos) << e.what();
  }
  GraphSample short_features = graph.sample;
  short_features.edges[0].x.resize(3);
  EXPECT_THROW(model.predict(short_features), std::invalid_argument);
  GraphSample missing = graph.sample;
  missing.p_WK_estimate.pop_back();
  EXPECT_THROW(model.predict(missing), std::invalid_argument);
  EXPECT_THROW(model.set_parameters(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  ErrorModelConfig bad = small_config(ErrorDistribution::kMaxwell);
  bad.sigma_floor = 0.0;
  EXPECT_THROW(ErrorModel{bad}, std::invalid_argument);
}

// A crop snapshot whose failed edge features split its graph (a distorted map drops many
// edges) keeps its largest part instead of being skipped.
TEST(GraphSampleTest, KeepsTheLargestComponent) {
  GraphSample s;
  for (int k = 0; k < 6; ++k) {
    s.p_WK_estimate.emplace_back(static_cast<double>(k), 0.0, 0.0);
    s.p_WK_truth.emplace_back(static_cast<double>(k), 1.0, 0.0);
  }
  auto edge = [](int i, int j) {
    return CovisibilityEdge{i, j, Eigen::VectorXd::Constant(2, 10.0 * i + j)};
  };
  s.edges = {edge(0, 1), edge(2, 4), edge(4, 5), edge(2, 5)};  // {0, 1}, {2, 4, 5}, {3}
  s.baseline_sigma.resize(6, 6);
  for (int a = 0; a < 6; ++a) {
    for (int b = 0; b < 6; ++b)
      s.baseline_sigma(a, b) = a == b ? 0.0 : 10.0 * std::min(a, b) + std::max(a, b);
  }
  GraphSample whole = s;
  EXPECT_EQ(keep_largest_component(&s), (std::vector<int>{-1, -1, 0, -1, 1, 2}));
  ASSERT_EQ(s.num_keyframes(), 3);
  EXPECT_EQ(s.p_WK_estimate[1], whole.p_WK_estimate[4]);
  EXPECT_EQ(s.p_WK_truth[2], whole.p_WK_truth[5]);
  ASSERT_EQ(s.edges.size(), 3u);
  EXPECT_EQ(s.edges[0].i, 0);
  EXPECT_EQ(s.edges[0].j, 1);
  EXPECT_EQ(s.edges[0].x, whole.edges[1].x);
  EXPECT_EQ(s.edges[2].i, 0);
  EXPECT_EQ(s.edges[2].j, 2);
  EXPECT_EQ(s.baseline_sigma(1, 2), 45.0);
  EXPECT_EQ(s.baseline_sigma(2, 0), 25.0);
  EXPECT_EQ(s.baseline_sigma(1, 1), 0.0);
  EXPECT_NO_THROW(validate(s, 2));
  // A connected sample is left as it is; a tie goes to the part of the lowest index.
  EXPECT_EQ(keep_largest_component(&s), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(s.num_keyframes(), 3);
  GraphSample tie = whole;
  tie.edges = {edge(0, 1), edge(2, 3)};
  tie.baseline_sigma.resize(0, 0);
  EXPECT_EQ(keep_largest_component(&tie), (std::vector<int>{0, 1, -1, -1, -1, -1}));
  // Edge ends out of range: nothing is dropped, validate names the edge.
  GraphSample bad = whole;
  bad.edges.push_back(edge(0, 9));
  EXPECT_EQ(keep_largest_component(&bad).size(), 6u);
  EXPECT_THROW(validate(bad, 2), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::error_model
