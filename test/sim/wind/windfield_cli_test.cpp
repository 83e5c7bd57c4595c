// SPDX-License-Identifier: MIT
// `skyobs windfield export` and `sample`, run as a user would.
#include <sys/wait.h>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_files.hpp"

namespace skyobs::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
};

CommandResult run(const std::string& args) {
  const std::string err_path = test::scratch_path("stderr.txt");
  const std::string cmd = std::string(SKYOBS_WINDFIELD_BIN) + " " + args + " 2>" + err_path;
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

TEST(WindfieldCliTest, ExportThenSampleGivesTheAnalyticValuesOnGridPoints) {
  const std::string config = test::scratch_path("cloud.yaml");
  test::write_text(config, "wind_field:\n  seed: 31\n  mean_wind: [2, -1]\n");
  const std::string nc = test::scratch_path("cloud.nc");
  const CommandResult exported = run("export --config " + config + " --out " + nc +
                                     " --grid -200:200:100,-200:200:100,700:1100:200,0:30:15");
  ASSERT_EQ(exported.status, 0) << exported.err;

  const std::string points = test::scratch_path("points.csv");
  test::write_text(points, "x,y,z,t\n0,0,900,15\n-200,100,700,0\n\n# comment\n200,200,1100,30\n");
  const CommandResult from_field = run("sample --field " + nc + " --points " + points);
  const CommandResult from_config = run("sample --config " + config + " --points " + points);
  ASSERT_EQ(from_field.status, 0) << from_field.err;
  ASSERT_EQ(from_config.status, 0) << from_config.err;
  const std::vector<std::string> a = lines(from_field.out);
  ASSERT_EQ(a.size(), 4u) << from_field.out;
  EXPECT_EQ(a[0], "x,y,z,t,u,v,w");
  EXPECT_THAT(a[1], ::testing::StartsWith("0,0,900,15,"));
  // On grid points the gridded field is the analytic one, digit for digit.
  EXPECT_EQ(from_field.out, from_config.out);

  // Between grid points they differ (interpolation), but the gridded one still answers.
  test::write_text(points, "50,50,800,7.5\n");
  const CommandResult between = run("sample --field " + nc + " --points " + points);
  ASSERT_EQ(between.status, 0) << between.err;
  EXPECT_EQ(lines(between.out).size(), 2u);
}

TEST(WindfieldCliTest, ErrorsExitNonZeroWithAMessage) {
  const std::string config = test::scratch_path("cloud.yaml");
  test::write_text(config, "wind_field: {seed: 1}\n");
  const std::string nc = test::scratch_path("cloud.nc");
  ASSERT_EQ(
      run("export --config " + config + " --out " + nc + " --grid 0:10:10,0:10:10,800:810:10,0:1:1")
          .status,
      0);
  const std::string points = test::scratch_path("points.csv");
  test::write_text(points, "5,5,805,0.5\n5,5,2000,0.5\n");
  const CommandResult out = run("sample --field " + nc + " --points " + points);
  EXPECT_EQ(out.status, 1);
  EXPECT_THAT(out.err, AllOf(HasSubstr(nc), HasSubstr("outside the field"), HasSubstr("z = 2000")));

  test::write_text(points, "1,2,3\n");
  EXPECT_THAT(run("sample --config " + config + " --points " + points).err,
              AllOf(HasSubstr(points + ":1"), HasSubstr("expected 4 values")));
  test::write_text(points, "1,2,3,zz\n");
  EXPECT_THAT(run("sample --config " + config + " --points " + points).err,
              AllOf(HasSubstr(points + ":1"), HasSubstr("'zz' is not a number")));

  const CommandResult bad_grid =
      run("export --config " + config + " --out " + nc + " --grid 0:10:10");
  EXPECT_EQ(bad_grid.status, 1);
  EXPECT_THAT(bad_grid.err, HasSubstr("expected 4 axes"));

  test::write_text(config, "wind_field: {seed: 1, ring_exponent: 9}\n");
  const CommandResult bad_config = run("sample --config " + config + " --points " + points);
  EXPECT_EQ(bad_config.status, 1);
  EXPECT_THAT(bad_config.err, AllOf(HasSubstr(config), HasSubstr("wind_field.ring_exponent")));

  EXPECT_NE(run("sample --points " + points).status, 0);
  EXPECT_NE(run("sample --field a.nc --config b.yaml --points " + points).status, 0);
}

}  // namespace
}  // namespace skyobs::sim
