// SPDX-License-Identifier: MIT
#include <cstdio>
#include <regex>
#include <string>

#include <gtest/gtest.h>

namespace {

// Runs `command`, returns its standard output and sets *status to its exit status.
std::string run_command(const std::string& command, int* status) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("popen failed: " + command);
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  *status = pclose(pipe);
  return out;
}

TEST(PlanCommandTest, BenchPrintsSecondsPerPlanLast) {
  int status = -1;
  const std::string out =
      run_command(std::string(SKYOBS_PLAN_COMMAND) + " bench --repeats 1", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("plan 0: [0-9.]+ s, 1010 evaluations, U_tot")))
      << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("seconds/plan: [0-9]+\\.[0-9]+\n$"))) << out;
}

TEST(PlanCommandTest, BadArgumentsFail) {
  int status = 0;
  run_command(std::string(SKYOBS_PLAN_COMMAND) + " bench --repeats 0 2>/dev/null", &status);
  EXPECT_NE(status, 0);
  run_command(std::string(SKYOBS_PLAN_COMMAND) + " 2>/dev/null", &status);
  EXPECT_NE(status, 0);
}

}  // namespace
