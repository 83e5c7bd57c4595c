// SPDX-License-Identifier: MIT
// `skyobs gp fit` end to end (runs the built skyobs-gp).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

// Runs a command, returns its standard output and exit status.
std::string run_command(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  *status = pclose(pipe);
  return out;
}

const std::string kSamples = SKYOBS_GP_TEST_DATA_DIR "/sklearn_reference_samples.csv";

TEST(GpCommandTest, FitPrintsJson) {
  int status = -1;
  const std::string out =
      run_command(std::string(SKYOBS_GP_COMMAND) + " fit --samples " + kSamples +
                      " --restarts 2 --seed 3 --init 30,40,20,15,1.5,0.3",
                  &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["samples"], 24);
  EXPECT_EQ(j["local_runs"], 3);
  EXPECT_EQ(j["status"], "CONVERGED");
  EXPECT_GT(j["evaluations"].get<int>(), 3);
  EXPECT_GE(j["seconds"].get<double>(), 0.0);
  EXPECT_EQ(j["hyperparameters"]["length_scales"].size(), 4u);
  // sklearn reaches -7.59998 from the same start (data/sklearn_reference.json).
  EXPECT_GT(j["log_marginal_likelihood"].get<double>(), -7.6);
  // Same seed, same answer.
  const nlohmann::json again = nlohmann::json::parse(
      run_command(std::string(SKYOBS_GP_COMMAND) + " fit --samples " + kSamples +
                      " --restarts 2 --seed 3 --init 30,40,20,15,1.5,0.3",
                  &status));
  EXPECT_EQ(again["hyperparameters"], j["hyperparameters"]);
}

TEST(GpCommandTest, OnlinePresetAndExplicitOptions) {
  int status = -1;
  const std::string fit = std::string(SKYOBS_GP_COMMAND) + " fit --samples " + kSamples +
                          " --init 30,40,20,15,1.5,0.3 --online";
  const nlohmann::json online = nlohmann::json::parse(run_command(fit, &status));
  ASSERT_EQ(status, 0);
  EXPECT_EQ(online["local_runs"], 2);  // warm start + one restart
  EXPECT_EQ(online["tolerances"]["ftol_abs"], 1e-4);
  EXPECT_EQ(online["tolerances"]["gtol"], 1e-2);
  EXPECT_EQ(online["restart_subsample_stride"], 2);
  const nlohmann::json zero =
      nlohmann::json::parse(run_command(fit + " --restarts 0 --gtol 1e-3", &status));
  ASSERT_EQ(status, 0);
  EXPECT_EQ(zero["local_runs"], 1);
  EXPECT_EQ(zero["tolerances"]["gtol"], 1e-3);
  EXPECT_EQ(zero["tolerances"]["ftol_abs"], 1e-4);
  const nlohmann::json stride =
      nlohmann::json::parse(run_command(fit + " --subsample-stride 1", &status));
  ASSERT_EQ(status, 0);
  EXPECT_EQ(stride["restart_subsample_stride"], 1);
  EXPECT_EQ(stride["subsample_evaluations"], 0);
  // sklearn's optimum is -7.59998 (data/sklearn_reference.json).
  EXPECT_GT(online["log_marginal_likelihood"].get<double>(), -7.61);
}

TEST(GpCommandTest, BenchPrintsTheOnlineFigures) {
  int status = -1;
  const std::string out = run_command(
      std::string(SKYOBS_GP_COMMAND) + " bench --sizes 45 --repeats 1 --restarts 1", &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("n = 45"), std::string::npos) << out;
  EXPECT_NE(out.find("online, warm start + 1 restart"), std::string::npos) << out;
  EXPECT_NE(out.find("s per GP (median"), std::string::npos) << out;
  EXPECT_NE(out.find("one evaluation"), std::string::npos) << out;
}

TEST(GpCommandTest, BadInputFailsWithAMessage) {
  int status = -1;
  run_command(std::string(SKYOBS_GP_COMMAND) + " fit --samples /nonexistent.csv 2>/dev/null",
              &status);
  EXPECT_NE(status, 0);
  run_command(std::string(SKYOBS_GP_COMMAND) + " fit --samples " + kSamples +
                  " --init 1,2,3,4,5,-1 2>/dev/null",
              &status);
  EXPECT_NE(status, 0);
}

}  // namespace
