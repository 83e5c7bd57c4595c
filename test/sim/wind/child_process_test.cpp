// SPDX-License-Identifier: MIT
// The child process that reads NetCDF: its answer, its errors, its crashes and its limits,
// each an answer or a runtime_error that says how the child ended; never a hang or a crash
// here. And the NetCDF-4 file (a mutant of an exported field) on which libhdf5 loops.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>

#include <stdexcept>
#include <string>

#include "../../../sim/wind/src/child_process.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"

namespace skyobs::sim {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<std::string()>& produce, double cpu_s = 5,
                     double wall_s = 10, std::size_t max = 1 << 20) {
  try {
    run_in_child(produce, "reading", cpu_s, wall_s, max);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ChildProcessTest, ReturnsTheChildsBytes) {
  const std::string big(3 << 20, 'x');  // more than a pipe holds at once
  EXPECT_EQ(
      run_in_child([&] { return big + std::string(1, '\0') + "end"; }, "reading", 5, 10, 4 << 20),
      big + std::string(1, '\0') + "end");
  EXPECT_EQ(run_in_child([] { return std::string(); }, "reading", 5, 10, 16), "");
}

TEST(ChildProcessTest, TheChildsErrorIsThrownAsItIs) {
  EXPECT_EQ(error_of([]() -> std::string { throw std::invalid_argument("f.nc: missing 'u'"); }),
            "f.nc: missing 'u'");
}

TEST(ChildProcessTest, ACrashIsNamed) {
  const std::string error = error_of([]() -> std::string {
    raise(SIGSEGV);
    return "";
  });
  // A sanitizer's own handler reports the signal on stderr and exits with its exit code.
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_EQ(error, "reading: ended without an answer (exit status 1)");
#elif defined(__SANITIZE_THREAD__)
  EXPECT_EQ(error, "reading: ended without an answer (exit status 66)");
#else
  EXPECT_EQ(error, "reading: crashed (Segmentation fault)");
#endif
}

TEST(ChildProcessTest, TheCpuLimitStopsALoop) {
  EXPECT_EQ(error_of(
                []() -> std::string {
                  for (volatile unsigned i = 0;; i = i + 1) {
                  }
                },
                1, 30),
            "reading: more than the CPU limit of 1 s (stopped)");
}

TEST(ChildProcessTest, TheWallLimitStopsAChildThatWaits) {
  EXPECT_EQ(error_of(
                []() -> std::string {
                  pause();
                  return "";
                },
                5, 0.5),
            "reading: no answer within 0.5 s (stopped)");
}

TEST(ChildProcessTest, MoreThanTheChildMaySendIsRefused) {
  EXPECT_EQ(error_of([] { return std::string(1000, 'x'); }, 5, 10, 100),
            "reading: answered more than the 100 bytes it may (stopped)");
}

// libhdf5 1.10 loops in H5HG_read on this file (a few bytes of an exported field's global
// heap zeroed); in the child it is an error naming the file.
TEST(ChildProcessTest, TheNetcdf4FileOnWhichHdf5LoopsIsAnError) {
  const std::string path = SKYOBS_WIND_TEST_DATA "/hdf5_loops.nc";
  try {
    load_netcdf_wind_field(path, std::size_t{1} << 30, 1.0);
    FAIL() << "read";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": cannot read as NetCDF: the NetCDF library, reading "
                                           "it,"));
  }
}

}  // namespace
}  // namespace skyobs::sim
