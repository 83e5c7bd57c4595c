// SPDX-License-Identifier: MIT
// `skyobs aircraft` from outside: the executable's CSV against the library.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::firmware {
namespace {

struct CommandRun {
  int status = -1;
  std::vector<std::string> lines;
};

CommandRun run_command(const std::string& args) {
  CommandRun run;
  const std::string cmd = std::string(SKYOBS_AIRCRAFT_EXE) + " " + args + " 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return run;
  char buf[512];
  std::string line;
  while (std::fgets(buf, sizeof buf, pipe)) {
    line += buf;
    if (!line.empty() && line.back() == '\n') {
      line.pop_back();
      run.lines.push_back(line);
      line.clear();
    }
  }
  run.status = pclose(pipe);
  return run;
}

std::vector<double> fields(const std::string& line) {
  std::vector<double> v;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) v.push_back(std::stod(f));
  return v;
}

TEST(AircraftCommandTest, PrintsHeaderAndClosedFormRows) {
  const CommandRun run = run_command(
      "--power 60 --radius 40 --duration 10 --dt 0.5 --gamma0 0.05 "
      "--psi0 1.0 --wind 2,-1,0.5");
  ASSERT_EQ(run.status, 0);
  ASSERT_EQ(run.lines.size(), 22u);  // header + t = 0, 0.5, ..., 10
  EXPECT_EQ(run.lines[0], "t,x,y,z,psi,gamma,energy_j");
  const AircraftModel model(AircraftParams::mako());
  AircraftState x0;
  x0.psi = 1.0;
  x0.gamma = 0.05;
  x0.energy_j = AircraftParams::mako().battery_energy;
  for (std::size_t i = 1; i < run.lines.size(); ++i) {
    const std::vector<double> row = fields(run.lines[i]);
    ASSERT_EQ(row.size(), 7u);
    const double t = 0.5 * static_cast<double>(i - 1);
    EXPECT_NEAR(row[0], t, 1e-9);
    const AircraftState x =
        model.propagate(x0, AircraftCommand{40.0, 60.0, 15.0}, t, Eigen::Vector3d(2, -1, 0.5));
    EXPECT_NEAR(row[1], x.p_WB.x(), 1e-6);
    EXPECT_NEAR(row[2], x.p_WB.y(), 1e-6);
    EXPECT_NEAR(row[3], x.p_WB.z(), 1e-6);
    EXPECT_NEAR(row[4], x.psi, 1e-8);
    EXPECT_NEAR(row[5], x.gamma, 1e-8);
    EXPECT_NEAR(row[6], x.energy_j, 1e-3);
  }
}

TEST(AircraftCommandTest, InfRadiusIsStraightAndDurationEndsTheTable) {
  const CommandRun run = run_command("--power 32.7919568353002 --radius inf --duration 1 --dt 0.3");
  ASSERT_EQ(run.status, 0);
  ASSERT_EQ(run.lines.size(), 6u);  // 0, 0.3, 0.6, 0.9, then 1.0
  const std::vector<double> last = fields(run.lines.back());
  EXPECT_NEAR(last[0], 1.0, 1e-9);
  EXPECT_NEAR(last[1], 15.0, 1e-6);  // level cruise east
  EXPECT_NEAR(last[2], 0.0, 1e-6);
  EXPECT_NEAR(last[3], 0.0, 1e-6);
}

TEST(AircraftCommandTest, RejectsBadArguments) {
  EXPECT_NE(run_command("--power 30 --radius 0 --duration 1 --dt 0.1").status, 0);
  EXPECT_NE(run_command("--power 30 --radius 50 --duration 1 --dt 0.1 --wind 1,2").status, 0);
  EXPECT_NE(run_command("--power 30 --radius 50 --duration 1 --dt 0").status, 0);
  EXPECT_NE(run_command("--radius 50 --duration 1 --dt 0.1").status, 0);
}

}  // namespace
}  // namespace skyobs::firmware
