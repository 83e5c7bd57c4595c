// SPDX-License-Identifier: MIT
#include "skyobs/gp/samples_csv.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

namespace skyobs::gp {
namespace {

TEST(SamplesCsvTest, ReadsRowsAfterAnOptionalHeader) {
  std::istringstream in("x,y,z,t,value\n1,2,3,4,0.5\n\n-1.5e2, 0, 800 ,10,-2\r\n");
  const Samples s = read_samples_csv(in, "mem");
  ASSERT_EQ(s.y.size(), 2);
  EXPECT_EQ(s.X.row(1), Eigen::RowVector4d(-150, 0, 800, 10));
  EXPECT_EQ(s.y[0], 0.5);
  std::istringstream no_header("1,2,3,4,5\n");
  EXPECT_EQ(read_samples_csv(no_header, "mem").y.size(), 1);
}

TEST(SamplesCsvTest, BadRowNamesSourceAndLine) {
  std::istringstream in("x,y,z,t,value\n1,2,3,4,0.5\n1,2,3,4\n");
  try {
    read_samples_csv(in, "samples.csv");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("samples.csv:3"), std::string::npos) << e.what();
  }
  std::istringstream nan_row("1,2,3,4,5\n1,2,3,4,nan\n");
  EXPECT_THROW(read_samples_csv(nan_row, "mem"), std::runtime_error);
  EXPECT_THROW(read_samples_csv_file("/nonexistent/samples.csv"), std::runtime_error);
}

}  // namespace
}  // namespace skyobs::gp
