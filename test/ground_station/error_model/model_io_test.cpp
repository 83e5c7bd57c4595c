// SPDX-License-Identifier: MIT
#include "skyobs/error_model/model_io.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "skyobs/error_model/synthetic_graphs.hpp"

namespace skyobs::error_model {
namespace {

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "skyobs_error_model_io_test" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(ModelIoTest, GraphsRoundTripBitForBit) {
  const std::string dir = scratch("graphs");
  SyntheticGraphConfig cfg;
  const auto graphs = make_synthetic_dataset(cfg, 3, 9);
  for (size_t k = 0; k < graphs.size(); ++k) {
    write_graph(dir + "/g" + std::to_string(k) + ".json", graphs[k].sample,
                "area-" + std::to_string(k));
  }
  const auto back = read_dataset(dir);
  ASSERT_EQ(back.size(), 3u);
  for (size_t k = 0; k < graphs.size(); ++k) {
    EXPECT_EQ(back[k].name, "g" + std::to_string(k));
    EXPECT_EQ(back[k].mission, "area-" + std::to_string(k));
    const GraphSample& a = graphs[k].sample;
    const GraphSample& b = back[k].sample;
    ASSERT_EQ(a.num_keyframes(), b.num_keyframes());
    for (int i = 0; i < a.num_keyframes(); ++i) {
      EXPECT_EQ(a.p_WK_estimate[static_cast<size_t>(i)], b.p_WK_estimate[static_cast<size_t>(i)]);
      EXPECT_EQ(a.p_WK_truth[static_cast<size_t>(i)], b.p_WK_truth[static_cast<size_t>(i)]);
    }
    ASSERT_EQ(a.edges.size(), b.edges.size());
    for (size_t e = 0; e < a.edges.size(); ++e) {
      EXPECT_EQ(a.edges[e].i, b.edges[e].i);
      EXPECT_EQ(a.edges[e].x, b.edges[e].x);
    }
  }
}

TEST(ModelIoTest, ModelRoundTripsAndPredictsTheSame) {
  const std::string dir = scratch("model");
  ErrorModelConfig c;
  c.f_hidden = {8, 4};
  c.distribution = ErrorDistribution::kHalfNormal;
  ErrorModel model(c);
  const SyntheticGraph g = make_synthetic_graph(SyntheticGraphConfig{}, 5);
  model.fit_feature_scaling({g.sample});
  model.initialize(5);
  write_model(dir + "/m.json", model);
  const ErrorModel back = read_model(dir + "/m.json");
  EXPECT_EQ(back.parameters(), model.parameters());
  EXPECT_EQ(back.feature_mean(), model.feature_mean());
  EXPECT_EQ(back.config().distribution, ErrorDistribution::kHalfNormal);
  EXPECT_EQ(back.predict(g.sample).sigma, model.predict(g.sample).sigma);
}

TEST(ModelIoTest, StudentTModelKeepsItsDof) {
  const std::string dir = scratch("model_t");
  ErrorModelConfig c;
  c.f_hidden = {8, 4};
  c.distribution = ErrorDistribution::kStudentT;
  c.dof = 4.76837158203125;  // 1.25^7
  ErrorModel model(c);
  model.initialize(3);
  write_model(dir + "/m.json", model);
  const ErrorModel back = read_model(dir + "/m.json");
  EXPECT_EQ(back.config().distribution, ErrorDistribution::kStudentT);
  EXPECT_EQ(back.config().dof, c.dof);
  // A student_t model without its dof is an error naming the file.
  nlohmann::json j;
  std::ifstream(dir + "/m.json") >> j;
  j["config"].erase("dof");
  std::ofstream(dir + "/no_dof.json") << j.dump();
  try {
    read_model(dir + "/no_dof.json");
    ADD_FAILURE() << "no error for a student_t model without dof";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_dof.json"), std::string::npos) << e.what();
  }
  c.dof = 0.0;
  EXPECT_THROW(ErrorModel{c}, std::invalid_argument);
}

// The optional baseline_sigma of a graph: round trip bit for bit, old files without it
// still read (version 1), a wrong length or value is an error naming the field.
TEST(ModelIoTest, GraphBaselineSigmaIsOptional) {
  const std::string dir = scratch("baseline");
  GraphSample sample = make_synthetic_graph(SyntheticGraphConfig{}, 4).sample;
  write_graph(dir + "/old.json", sample, "a");
  const NamedSample old = read_graph(dir + "/old.json");
  EXPECT_FALSE(old.sample.has_baseline());
  const int n = sample.num_keyframes();
  sample.baseline_sigma = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    for (int l = k + 1; l < n; ++l) {
      sample.baseline_sigma(k, l) = sample.baseline_sigma(l, k) = 0.1 + 1.0 / (1 + k + 3 * l);
    }
  }
  write_graph(dir + "/new.json", sample, "a");
  const NamedSample back = read_graph(dir + "/new.json");
  ASSERT_TRUE(back.sample.has_baseline());
  EXPECT_EQ(back.sample.baseline_sigma, sample.baseline_sigma);
  nlohmann::json j;
  {
    std::ifstream in(dir + "/new.json");
    j = nlohmann::json::parse(in);
  }
  EXPECT_EQ(j.at("version").get<int>(), 1);
  EXPECT_EQ(j.at("baseline_sigma").size(), static_cast<size_t>(n * (n - 1) / 2));
  const auto expect_error = [&](const nlohmann::json& bad, const std::string& needle) {
    std::ofstream(dir + "/bad.json") << bad.dump();
    try {
      read_graph(dir + "/bad.json");
      FAIL() << "accepted: " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  nlohmann::json shorter = j;
  shorter["baseline_sigma"].erase(shorter["baseline_sigma"].begin());
  expect_error(shorter, "baseline_sigma: " + std::to_string(n * (n - 1) / 2 - 1) + " values");
  nlohmann::json negative = j;
  negative["baseline_sigma"][3] = -1.0;
  expect_error(negative, "baseline_sigma(0, 4)");
}

TEST(ModelIoTest, WrongVersionOrShapeIsAClearError) {
  const std::string dir = scratch("bad");
  ErrorModelConfig c;
  c.f_hidden = {8};
  ErrorModel model(c);
  model.initialize(1);
  write_model(dir + "/m.json", model);
  nlohmann::json original;
  {
    std::ifstream in(dir + "/m.json");
    original = nlohmann::json::parse(in);
  }
  const auto rewrite = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = original;
    edit(j);
    std::ofstream(dir + "/bad.json") << j.dump();
  };
  rewrite([](nlohmann::json& j) { j["version"] = 2; });
  try {
    read_model(dir + "/bad.json");
    FAIL() << "version 2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos) << e.what();
  }
  rewrite([](nlohmann::json& j) { j["config"]["f_hidden"] = {9}; });
  try {
    read_model(dir + "/bad.json");
    FAIL() << "a shape mismatch was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("architecture needs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_model(dir + "/missing.json"), std::runtime_error);
  EXPECT_THROW(read_dataset(scratch("empty")), std::runtime_error);
}

}  // namespace
}  // namespace skyobs::error_model
