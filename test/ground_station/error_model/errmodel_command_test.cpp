// SPDX-License-Identifier: MIT
// `skyobs errmodel synth | train | eval` end to end, on a small architecture.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
  const std::string train =
      "train --data " + d + "/train --epochs 3 --batch-size 5 " + "--f-hidden 16,8 --seed 3 --out ";
  ASSERT_EQ(run(train + d + "/a.json"), 0);
  ASSERT_EQ(run(train + d + "/b.json"), 0);
  // Same seed, same model, byte for byte.
  EXPECT_EQ(slurp(d + "/a.json"), slurp(d + "/b.json"));
  ASSERT_EQ(run("eval --model " + d + "/a.json --data " + d + "/test --out " + d + "/report"), 0);
  const nlohmann::json report = nlohmann::json::parse(slurp(d + "/report/report.json"));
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
  ASSERT_EQ(run("eval --model " + d + "/c.json --data " + d + "/train --mission b --out " + d +
                "/report_b"),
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

}  // namespace
