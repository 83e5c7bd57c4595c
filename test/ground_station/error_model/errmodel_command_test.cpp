// SPDX-License-Identifier: MIT
// `skyobs errmodel synth | train | eval` end to end, on a small architecture.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

int run(const std::string& args) {
  const std::string cmd = std::string(SKYOBS_ERRMODEL_COMMAND) + " " + args + " > /dev/null";
  return std::system(cmd.c_str());
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ErrmodelCommandTest, TrainThenEvalWritesTheCalibrationTable) {
  const auto dir = std::filesystem::temp_directory_path() / "skyobs_errmodel_command_test";
  std::filesystem::remove_all(dir);
  const std::string d = dir.string();
  ASSERT_EQ(
      run("synth --count 20 --seed 1 --min-keyframes 10 --max-keyframes 20 --out " + d + "/train"),
      0);
  ASSERT_EQ(run("synth --count 5 --seed 2 --out " + d + "/test"), 0);
  // The thesis' training: the Maxwell law, no validation runs (not the defaults).
  const std::string train = "train --data " + d + "/train --epochs 3 --batch-size 5 " +
                            "--f-hidden 16,8 --seed 3 --distribution maxwell " +
                            "--validation-fraction 0 --out ";
  ASSERT_EQ(run(train + d + "/a.json"), 0);
  ASSERT_EQ(run(train + d + "/b.json"), 0);
  // Same seed, same model, byte for byte.
  EXPECT_EQ(slurp(d + "/a.json"), slurp(d + "/b.json"));
  ASSERT_EQ(run("eval --no-figures --model " + d + "/a.json --data " + d + "/test --out " + d +
                "/report"),
            0);
  const nlohmann::json report = nlohmann::json::parse(slurp(d + "/report/report.json"));
  // No graph carries a baseline: said so, not left out silently; no figure asked, none made.
  EXPECT_TRUE(report.at("baseline_calibration").is_null());
  EXPECT_NE(report.at("baseline_reason").get<std::string>().find("0 of the 5"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(d + "/report/calibration.png"));
  ASSERT_EQ(report.at("calibration").size(), 6u);
  for (int k = 0; k < 6; ++k) {
    const nlohmann::json& row = report["calibration"][static_cast<size_t>(k)];
    EXPECT_EQ(row.at("sigma").get<int>(), k + 1);
    EXPECT_GE(row.at("realized").get<double>(), 0.0);
    EXPECT_LE(row.at("realized").get<double>(), 1.0);
  }
  EXPECT_NEAR(report["calibration"][0]["expected"].get<double>(), 0.1987, 1e-4);  // Maxwell
  EXPECT_EQ(report.at("distribution"), "maxwell");
  // Held out by mission: train without mission "b", evaluate on "b" only.
  ASSERT_EQ(run("synth --count 3 --seed 4 --mission b --out " + d + "/train"), 0);
  ASSERT_EQ(run(train + d + "/c.json --holdout b"), 0);
  EXPECT_EQ(slurp(d + "/a.json"), slurp(d + "/c.json"));  // the "b" graphs were left out
  ASSERT_EQ(run("eval --no-figures --model " + d + "/c.json --data " + d +
                "/train --mission b --out " + d + "/report_b"),
            0);
  const nlohmann::json report_b = nlohmann::json::parse(slurp(d + "/report_b/report.json"));
  EXPECT_EQ(report_b.at("graphs").get<int>(), 3);
  EXPECT_EQ(report_b.at("mission"), "b");
  EXPECT_NE(run("eval --model " + d + "/c.json --data " + d + "/train --mission zz --out " + d +
                "/report_zz 2>/dev/null"),
            0);
  // A missing dataset and a bad model file fail with a non-zero status.
  EXPECT_NE(run("train --data " + d + "/nowhere --out " + d + "/c.json 2>/dev/null"), 0);
  std::ofstream(d + "/bad.json") << "{\"format\": \"skyobs.error_model.model\", \"version\": 9}";
  EXPECT_NE(
      run("eval --model " + d + "/bad.json --data " + d + "/test --out " + d + "/r2 2>/dev/null"),
      0);
}

// The Student t law (heavier tails than Maxwell over runs): trained with a
// validation split of whole runs, its nu refitted there, written to the model and used for
// the expected fractions of the report.
TEST(ErrmodelCommandTest, StudentTModelCarriesItsDofIntoTheReport) {
  const auto dir = std::filesystem::temp_directory_path() / "skyobs_errmodel_command_t_test";
  std::filesystem::remove_all(dir);
  const std::string d = dir.string();
  ASSERT_EQ(
      run("synth --count 16 --seed 5 --min-keyframes 10 --max-keyframes 14 --out " + d + "/train"),
      0);
  const std::string cmd = std::string(SKYOBS_ERRMODEL_COMMAND) + " train --data " + d +
                          "/train --epochs 2 --batch-size 4 --f-hidden 8 --distribution student_t" +
                          " --validation-fraction 0.25 --out " + d + "/t.json > " + d +
                          "/train.json";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const nlohmann::json summary = nlohmann::json::parse(slurp(d + "/train.json"));
  // 16 graphs, each its own run: every 4th run aside.
  EXPECT_EQ(summary.at("validation_graphs").get<int>(), 4);
  EXPECT_EQ(summary.at("graphs").get<int>(), 12);
  EXPECT_EQ(summary.at("law_fit").at("on"), "validation");
  const nlohmann::json model = nlohmann::json::parse(slurp(d + "/t.json"));
  const double dof = model.at("config").at("dof").get<double>();
  EXPECT_EQ(dof, summary["law_fit"]["dof"].get<double>());
  ASSERT_EQ(run("eval --no-figures --model " + d + "/t.json --data " + d + "/train --out " + d +
                "/report"),
            0);
  const nlohmann::json report = nlohmann::json::parse(slurp(d + "/report/report.json"));
  EXPECT_EQ(report.at("distribution"), "student_t");
  EXPECT_EQ(report.at("dof").get<double>(), dof);
  // Below Maxwell's 0.1987 at 1 sigma for any finite nu.
  EXPECT_LT(report["calibration"][0]["expected"].get<double>(), 0.1987);
  EXPECT_NE(run("train --data " + d + "/train --validation-fraction 0.95 --out " + d +
                "/x.json 2>/dev/null"),
            0);
  // The law fitted to the fractions within 1-3 sigma instead: named in the summary, at least
  // as close to them on the validation runs as the likelihood's fit.
  EXPECT_EQ(summary["law_fit"]["method"], "mle");
  const std::string calibrated =
      std::string(SKYOBS_ERRMODEL_COMMAND) + " train --data " + d +
      "/train --epochs 2 --batch-size 4 --f-hidden 8 --distribution student_t" +
      " --validation-fraction 0.25 --law-fit calibration --out " + d + "/tc.json > " + d +
      "/train_c.json";
  ASSERT_EQ(std::system(calibrated.c_str()), 0);
  const nlohmann::json by_calibration = nlohmann::json::parse(slurp(d + "/train_c.json"));
  EXPECT_EQ(by_calibration["law_fit"]["method"], "calibration");
  EXPECT_LE(by_calibration["law_fit"]["calibration_sse"].get<double>(),
            summary["law_fit"]["calibration_sse"].get<double>());
  EXPECT_EQ(nlohmann::json::parse(slurp(d + "/tc.json")).at("config").at("dof").get<double>(),
            by_calibration["law_fit"]["dof"].get<double>());
  EXPECT_NE(run("train --data " + d + "/train --distribution student_t --law-fit median --out " +
                d + "/x.json 2>/dev/null"),
            0);
}

// Graphs that carry the Hessian baseline's sigma: eval scores it beside the model, by the
// same law, and draws the figures of thesis figs. 3.7-3.8 and 3.18-3.22.
TEST(ErrmodelCommandTest, EvalScoresTheBaselineAndDrawsTheFigures) {
  const auto dir = std::filesystem::temp_directory_path() / "skyobs_errmodel_baseline_test";
  std::filesystem::remove_all(dir);
  const std::string d = dir.string();
  ASSERT_EQ(
      run("synth --count 6 --seed 1 --min-keyframes 10 --max-keyframes 20 --out " + d + "/train"),
      0);
  ASSERT_EQ(
      run("synth --count 3 --seed 2 --min-keyframes 10 --max-keyframes 20 --out " + d + "/test"),
      0);
  ASSERT_EQ(run("train --data " + d + "/train --epochs 2 --batch-size 3 --f-hidden 8 --out " + d +
                "/m.json"),
            0);
  // A baseline far too confident (0.01 m): it must show as under-covering.
  for (const auto& entry : std::filesystem::directory_iterator(d + "/test")) {
    nlohmann::json g = nlohmann::json::parse(slurp(entry.path().string()));
    const size_t n = g.at("p_WK_truth").size();
    g["baseline_sigma"] = std::vector<double>(n * (n - 1) / 2, 0.01);
    std::ofstream(entry.path()) << g.dump();
  }
  ASSERT_EQ(run("eval --model " + d + "/m.json --data " + d + "/test --out " + d + "/report"), 0);
  const nlohmann::json report = nlohmann::json::parse(slurp(d + "/report/report.json"));
  const nlohmann::json& base = report.at("baseline_calibration");
  ASSERT_EQ(base.size(), 6u);
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(base[k].at("sigma").get<int>(), static_cast<int>(k) + 1);
    EXPECT_EQ(base[k].at("expected"), report["calibration"][k].at("expected"));
  }
  EXPECT_LT(base[2].at("realized").get<double>(), 0.5);  // 3 sigma = 3 cm: few pairs inside
  EXPECT_FALSE(report.contains("baseline_reason"));
  for (const char* png :
       {"calibration.png", "hist_error.png", "hist_sigma.png", "hist_ratio.png",
        "hist_ratio_distance.png", "example_errors.png", "example_matrices.png"}) {
    const std::string path = d + "/report/" + png;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(std::filesystem::file_size(path), 1000u) << path;
    EXPECT_EQ(slurp(path).substr(1, 3), "PNG") << path;
  }
  // Half the graphs with a baseline: not scored, and the report says why.
  std::filesystem::remove(d + "/test/synthetic_00000.json");
  ASSERT_EQ(run("synth --count 1 --seed 3 --mission synthetic --out " + d + "/test"), 0);
  ASSERT_EQ(run("eval --no-figures --model " + d + "/m.json --data " + d + "/test --out " + d +
                "/report2"),
            0);
  const nlohmann::json report2 = nlohmann::json::parse(slurp(d + "/report2/report.json"));
  EXPECT_TRUE(report2.at("baseline_calibration").is_null());
  EXPECT_NE(report2.at("baseline_reason").get<std::string>().find("2 of the 3"), std::string::npos);
}

// `crossval`: every area held out in turn, each model the one `train --holdout` writes,
// areas and pooled table in report.json beside the held-out calibration target.
// A model takes the feature set of the data it is trained on: a dataset flown before the
// attitude features (30 per edge, the thesis' set) still trains, and its model refuses
// graphs of the full set with a clear error instead of reading them wrongly.
TEST(ErrmodelCommandTest, ModelsTakeTheFeatureSetOfTheirData) {
  const auto dir = std::filesystem::temp_directory_path() / "skyobs_errmodel_features_test";
  std::filesystem::remove_all(dir);
  const std::string d = dir.string();
  ASSERT_EQ(
      run("synth --count 6 --seed 1 --min-keyframes 10 --max-keyframes 14 --out " + d + "/full"),
      0);
  std::filesystem::create_directories(d + "/thesis");
  for (const auto& entry : std::filesystem::directory_iterator(d + "/full")) {
    nlohmann::json g = nlohmann::json::parse(slurp(entry.path().string()));
    ASSERT_EQ(g.at("num_features").get<int>(), 32);
    for (nlohmann::json& e : g.at("edges")) {
      std::vector<double> x = e.at("x").get<std::vector<double>>();
      x.resize(30);
      e["x"] = x;
    }
    g["num_features"] = 30;
    std::ofstream(d + "/thesis/" + entry.path().filename().string()) << g.dump();
  }
  const std::string options = " --epochs 2 --batch-size 3 --f-hidden 8 --seed 3";
  ASSERT_EQ(run("train --data " + d + "/thesis --out " + d + "/thesis.json" + options), 0);
  EXPECT_EQ(
      nlohmann::json::parse(slurp(d + "/thesis.json")).at("config").at("num_features").get<int>(),
      30);
  EXPECT_EQ(run("eval --no-figures --model " + d + "/thesis.json --data " + d + "/thesis --out " +
                d + "/r1"),
            0);
  const std::string eval_full = std::string(SKYOBS_ERRMODEL_COMMAND) +
                                " eval --no-figures --model " + d + "/thesis.json --data " + d +
                                "/full --out " + d + "/r2 > /dev/null 2> " + d + "/eval_full.err";
  EXPECT_NE(std::system(eval_full.c_str()), 0);
  EXPECT_NE(slurp(d + "/eval_full.err").find("takes 30 features per edge"), std::string::npos)
      << slurp(d + "/eval_full.err");
  EXPECT_FALSE(std::filesystem::exists(d + "/r2/report.json"));
  // One graph of the other set among them: the training names it.
  std::filesystem::copy_file(d + "/full/synthetic_00000.json", d + "/thesis/zz_full.json");
  const std::string mixed = std::string(SKYOBS_ERRMODEL_COMMAND) + " train --data " + d +
                            "/thesis --out " + d + "/mixed.json" + options + " > /dev/null 2> " +
                            d + "/mixed.err";
  EXPECT_NE(std::system(mixed.c_str()), 0);
  EXPECT_NE(slurp(d + "/mixed.err").find("graph 'zz_full' has edges of 32 features"),
            std::string::npos)
      << slurp(d + "/mixed.err");
  EXPECT_FALSE(std::filesystem::exists(d + "/mixed.json"));
}

TEST(ErrmodelCommandTest, CrossvalHoldsOutEveryAreaInTurn) {
  const auto dir = std::filesystem::temp_directory_path() / "skyobs_errmodel_crossval_test";
  std::filesystem::remove_all(dir);
  const std::string d = dir.string();
  ASSERT_EQ(
      run("synth --count 8 --seed 1 --min-keyframes 10 --max-keyframes 14 --mission a --out " + d +
          "/data"),
      0);
  ASSERT_EQ(
      run("synth --count 6 --seed 2 --min-keyframes 10 --max-keyframes 14 --mission b --out " + d +
          "/data"),
      0);
  const std::string options = " --epochs 2 --batch-size 4 --f-hidden 8 --seed 3";
  ASSERT_EQ(run("crossval --data " + d + "/data --out " + d + "/cv" + options), 0);
  ASSERT_EQ(run("train --data " + d + "/data --holdout a --out " + d + "/not_a.json" + options), 0);
  EXPECT_EQ(slurp(d + "/cv/model_a.json"), slurp(d + "/not_a.json"));
  const nlohmann::json report = nlohmann::json::parse(slurp(d + "/cv/report.json"));
  ASSERT_EQ(report.at("areas").size(), 2u);
  long long pairs = 0;
  double within_2 = 0.0;
  for (const nlohmann::json& area : report["areas"]) {
    EXPECT_TRUE(area.at("meets_target").is_boolean());
    EXPECT_TRUE(area.at("baseline_calibration").is_null());
    ASSERT_EQ(area.at("calibration").size(), 6u);
    pairs += area.at("pairs").get<long long>();
    EXPECT_EQ(area.at("realized_standard_error").size(), 6u);
    EXPECT_EQ(area.at("runs").size(), area.at("graphs").get<size_t>());  // a run per graph here
    within_2 += area.at("pairs").get<double>() * area["calibration"][1]["realized"].get<double>();
  }
  EXPECT_EQ(report["areas"][0]["mission"], "a");
  EXPECT_EQ(report["areas"][0]["graphs"].get<int>(), 8);
  // Trained on b's 6 runs, half of them aside (the default); b alone gives no out-of-area
  // law, and the report says so.
  const nlohmann::json& trained_on_b = report["areas"][0]["training"];
  EXPECT_EQ(trained_on_b["graphs"].get<int>(), 3);
  EXPECT_EQ(trained_on_b["validation_graphs"].get<int>(), 3);
  EXPECT_EQ(trained_on_b["distribution"], "student_t");
  EXPECT_EQ(trained_on_b["law_source"], "validation");
  EXPECT_NE(trained_on_b["law_source_note"].get<std::string>().find("1 area"), std::string::npos);
  EXPECT_EQ(report.at("law_source"), "auto");
  const nlohmann::json& pooled = report.at("pooled");
  EXPECT_EQ(pooled.at("pairs").get<long long>(), pairs);
  EXPECT_NEAR(pooled["calibration"][1]["realized"].get<double>(), within_2 / pairs, 1e-12);
  EXPECT_EQ(report.at("target").at("tolerance").get<double>(), 0.05);
  EXPECT_EQ(report.at("target").at("three_sigma_ratio").get<double>(), 0.98);
  // The law fitted out of area as well: each area predicted by a model trained on the other.
  const std::string nested = options + " --distribution student_t --law-source out_of_area";
  const std::string train_nested = std::string(SKYOBS_ERRMODEL_COMMAND) + " train --data " + d +
                                   "/data --out " + d + "/nested.json" + nested + " > " + d +
                                   "/nested_summary.json";
  ASSERT_EQ(std::system(train_nested.c_str()), 0);
  const nlohmann::json summary = nlohmann::json::parse(slurp(d + "/nested_summary.json"));
  EXPECT_EQ(summary.at("law_source"), "out_of_area");
  EXPECT_EQ(summary.at("law_out_of_area").at("areas"), (nlohmann::json{"a", "b"}));
  EXPECT_EQ(summary["law_out_of_area"]["pairs"].get<long long>(), pairs);  // every pair, once
  EXPECT_EQ(nlohmann::json::parse(slurp(d + "/nested.json")).at("config").at("dof").get<double>(),
            summary["law_out_of_area"]["dof"].get<double>());
  EXPECT_FALSE(summary.contains("law_source_note"));
  // The default law source on two areas is this one.
  ASSERT_EQ(run("train --data " + d + "/data --out " + d + "/auto.json" + options), 0);
  EXPECT_EQ(slurp(d + "/auto.json"), slurp(d + "/nested.json"));
  // Out of area needs two areas to train on, and the Student t law.
  EXPECT_NE(run("train --data " + d + "/data --holdout a --out " + d + "/x.json" + nested +
                " 2>/dev/null"),
            0);
  EXPECT_NE(run("train --data " + d + "/data --law-source out_of_area --distribution maxwell " +
                "--out " + d + "/x.json" + options + " 2>/dev/null"),
            0);
  // One area only: nothing to hold out against, a clear failure.
  ASSERT_EQ(run("synth --count 2 --seed 4 --mission a --out " + d + "/one"), 0);
  EXPECT_NE(run("crossval --data " + d + "/one --out " + d + "/cv1 2>/dev/null"), 0);
}

}  // namespace
